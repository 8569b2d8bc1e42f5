# tests/meshing
