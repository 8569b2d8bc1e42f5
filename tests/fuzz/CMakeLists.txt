# Fuzz targets (libFuzzer) for the scene loader and the Gmsh .msh reader. A standalone CMake
# project, never part of the normal build: libFuzzer needs clang. scripts/fuzz configures it as
#   cmake -S tests/fuzz -B build-fuzz -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_C_COMPILER=clang
# and runs the targets (docs/fuzzing.md). Everything is built with
# -fsanitize=fuzzer-no-link,address,undefined; the two executables link the libFuzzer driver.
cmake_minimum_required(VERSION 3.25)
project(impactwall_fuzz LANGUAGES C CXX)

if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "tests/fuzz needs clang (libFuzzer): configure with "
                      "-DCMAKE_CXX_COMPILER=clang++ -DCMAKE_C_COMPILER=clang")
endif()

get_filename_component(IW_ROOT "${CMAKE_CURRENT_SOURCE_DIR}/../.." ABSOLUTE)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  # Optimized, with line tables for the sanitizer reports.
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()
find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
endif()

# Coverage feedback and the sanitizers on every object; a UB report aborts the run.
add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                    -fno-sanitize-recover=all)
add_link_options(-fsanitize=address,undefined)

# The project's own code is compiled here by clang, whose warnings differ from g++'s: they are
# shown but do not stop the fuzz build (the normal g++ build keeps -Werror on that code). The
# fuzz harnesses themselves are held to -Werror below.
function(iw_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic)
endfunction()

# The same third-party packages as the top-level CMakeLists.txt, as far as core/ needs them.
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(nlohmann_json 3 REQUIRED)
find_path(SPECTRA_INCLUDE_DIR Spectra/SymGEigsShiftSolver.h REQUIRED)
find_path(GMSH_INCLUDE_DIR gmsh.h REQUIRED)
find_library(GMSH_LIBRARY gmsh REQUIRED)
add_library(iw_gmsh INTERFACE)
target_include_directories(iw_gmsh SYSTEM INTERFACE ${GMSH_INCLUDE_DIR})
target_link_libraries(iw_gmsh INTERFACE ${GMSH_LIBRARY})

# toml++ header-only here (the system package is a shared library built without coverage), so
# that the fuzzer sees inside the TOML parser and ASan checks it. core/ links the target under
# the name pkg-config would give it.
find_path(TOMLPP_INCLUDE_DIR toml++/toml.h REQUIRED)
add_library(PkgConfig::TOMLPP INTERFACE IMPORTED)
target_include_directories(PkgConfig::TOMLPP SYSTEM INTERFACE ${TOMLPP_INCLUDE_DIR})
target_compile_definitions(PkgConfig::TOMLPP INTERFACE TOML_HEADER_ONLY=1)

# iw_core from the repository's own list of sources.
add_subdirectory(${IW_ROOT}/core ${CMAKE_BINARY_DIR}/core)
target_include_directories(iw_core PUBLIC ${IW_ROOT})

# The .msh reader: the part of iw_meshing that mesh_body needs (packing.cpp and CGAL stay out).
add_library(iw_fuzz_meshing STATIC
  ${IW_ROOT}/meshing/wall_mesher.cpp
  ${IW_ROOT}/meshing/gmsh_session.cpp
  ${IW_ROOT}/meshing/gmsh_extract.cpp
  ${IW_ROOT}/meshing/msh_reader.cpp
)
target_link_libraries(iw_fuzz_meshing PUBLIC iw_core PRIVATE iw_gmsh)
iw_warnings(iw_fuzz_meshing)

function(iw_fuzz_target name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE ${ARGN})
  target_compile_options(${name} PRIVATE -Wall -Wextra -Wpedantic -Werror)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
endfunction()

iw_fuzz_target(fuzz_scene_loader iw_core)
iw_fuzz_target(fuzz_msh_reader iw_fuzz_meshing)
