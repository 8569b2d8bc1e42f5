# Tests, GoogleTest, one executable per area, labelled so that a subset runs alone:
#   ctest -L unit | ctest -L validation | ctest -L regression | ctest -L hard
find_package(GTest REQUIRED)
include(GoogleTest)

find_program(SYSTEM_PYTHON3 NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)

# iw_add_test(NAME LABEL label SOURCES ... [LIBS ...])
function(iw_add_test name)
  cmake_parse_arguments(ARG "" "LABEL" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE iw_core ${ARG_LIBS} GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE IW_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    IW_BINARY_DIR="${PROJECT_BINARY_DIR}")
  iw_warnings(${name})
  gtest_discover_tests(${name} PROPERTIES LABELS ${ARG_LABEL} DISCOVERY_TIMEOUT 60)
endfunction()

add_subdirectory(fem)
add_subdirectory(scene)
add_subdirectory(meshing)
add_subdirectory(io)
add_subdirectory(app)
add_subdirectory(dem)
add_subdirectory(standards)
add_subdirectory(sim)
add_subdirectory(hard)
add_subdirectory(gui)

# Includes and CMake links point one way only, down the layers (docs/design.md, "Layers").
add_test(NAME layers COMMAND ${SYSTEM_PYTHON3} ${PROJECT_SOURCE_DIR}/scripts/check_layers.py
         ${PROJECT_SOURCE_DIR})
set_tests_properties(layers PROPERTIES LABELS unit)

# No new production function over 100 lines; the listed ones may only shrink
# (scripts/function_lengths_allowed.txt).
add_test(NAME function_lengths
         COMMAND ${SYSTEM_PYTHON3} ${PROJECT_SOURCE_DIR}/scripts/check_function_lengths.py
         ${PROJECT_SOURCE_DIR})
set_tests_properties(function_lengths PROPERTIES LABELS unit)
