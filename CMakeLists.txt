cmake_minimum_required(VERSION 3.25)
project(impactwall VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
endif()

option(IW_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(IW_BUILD_TESTS "Build the test suite" ON)
option(IW_BUILD_BENCH "Build the benchmarks" ON)

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

if(IW_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# Warnings are errors on the project's own code. Third-party headers are included as SYSTEM.
function(iw_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Werror)
endfunction()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(PkgConfig REQUIRED)
pkg_check_modules(TOMLPP REQUIRED IMPORTED_TARGET tomlplusplus)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 CONFIG REQUIRED)

# Gmsh ships no CMake config on Debian: find the header and the library.
find_path(GMSH_INCLUDE_DIR gmsh.h REQUIRED)
find_library(GMSH_LIBRARY gmsh REQUIRED)
add_library(iw_gmsh INTERFACE)
target_include_directories(iw_gmsh SYSTEM INTERFACE ${GMSH_INCLUDE_DIR})
target_link_libraries(iw_gmsh INTERFACE ${GMSH_LIBRARY})

# Threads for the engine's loops (DEM contacts, integration, ledger sums). Without OpenMP the
# pragmas are ignored and everything runs on one thread.
find_package(OpenMP COMPONENTS CXX)

# Spectra is header-only.
find_path(SPECTRA_INCLUDE_DIR Spectra/SymGEigsShiftSolver.h REQUIRED)

# The layers, each linking only those before it (docs/design.md, "Layers"):
# core -> meshing, standards -> workflows -> reports -> app (the CLI and the wizard).
add_subdirectory(core)
add_subdirectory(meshing)
add_subdirectory(standards)
add_subdirectory(workflows)
add_subdirectory(reports)
add_subdirectory(app)

if(IW_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(IW_BUILD_BENCH)
  add_subdirectory(bench)
endif()
