# impactwall: the command-line tool. One file per subcommand (commands.h); common.cpp holds what
# they share (the stop signal, the progress bar, the printed run summary).
add_executable(impactwall
  main.cpp
  common.cpp
  run.cpp
  design.cpp
  report.cpp
  modes.cpp
  mesh.cpp
  validate.cpp
  study.cpp
  export.cpp
  ensemble_command.cpp
)
target_link_libraries(impactwall PRIVATE iw_workflows CLI11::CLI11)
target_compile_definitions(impactwall PRIVATE IW_SOURCE_SAMPLES="${PROJECT_SOURCE_DIR}/samples")
iw_warnings(impactwall)

# The PDF report and study.png, where Qt 6 was found (reports/CMakeLists.txt).
if(TARGET iw_reports)
  target_link_libraries(impactwall PRIVATE iw_reports)
  target_compile_definitions(impactwall PRIVATE IW_HAVE_REPORTS=1)
endif()

# `impactwall ensemble` across ranks: only where CMake finds MPI (OpenMPI from Debian).
find_package(MPI COMPONENTS C QUIET)
if(MPI_C_FOUND)
  target_link_libraries(impactwall PRIVATE MPI::MPI_C)
  target_compile_definitions(impactwall PRIVATE IW_HAVE_MPI=1)
  set(IW_HAVE_MPI ON CACHE INTERNAL "impactwall ensemble runs across MPI ranks")
  set(IW_MPIEXEC "${MPIEXEC_EXECUTABLE}" CACHE INTERNAL "the MPI launcher")
  message(STATUS "impactwall: MPI found, ensemble runs across ranks (${MPIEXEC_EXECUTABLE})")
else()
  set(IW_HAVE_MPI OFF CACHE INTERNAL "impactwall ensemble runs across MPI ranks")
  message(STATUS "impactwall: MPI not found, ensemble runs in threads only")
endif()
