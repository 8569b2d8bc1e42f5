# tests/fem
