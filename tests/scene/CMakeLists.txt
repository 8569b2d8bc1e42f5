# tests/scene: the scene loader (format, validation messages, overrides, hashing)
iw_add_test(test_scene_loader LABEL unit SOURCES test_scene_loader.cpp test_scene_errors.cpp
  test_scene_dem.cpp test_scene_fields.cpp)
