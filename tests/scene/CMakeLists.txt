# tests/scene
