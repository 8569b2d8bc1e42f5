# tests/io: the results writer (HDF5 + XDMF) and reader.
#   test_results_writer            unit: writes files and re-reads them with the HDF5 C API.
#   test_results_reader            unit: read_results on files the writer wrote, and on
#                                  missing, foreign, damaged and incomplete ones.
#   results_readers_h5py_meshio*   regression: a sample file written by write_sample_results is
#                                  opened by h5py and meshio (the readers users have) through
#                                  check_results.py, run with the system python (FE samples,
#                                  a DEM-only one with discs, a coupled one).

# The test re-reads files with the HDF5 C API directly (iw_core links HDF5 privately).
iw_add_test(test_results_writer LABEL unit SOURCES test_results_writer.cpp
  LIBS iw_test_meshes ${HDF5_C_LIBRARIES})
target_include_directories(test_results_writer SYSTEM PRIVATE ${HDF5_C_INCLUDE_DIRS})

# The HDF5 C API here only removes objects, to make incomplete files.
iw_add_test(test_results_reader LABEL unit SOURCES test_results_reader.cpp
  LIBS iw_test_meshes ${HDF5_C_LIBRARIES})
target_include_directories(test_results_reader SYSTEM PRIVATE ${HDF5_C_INCLUDE_DIRS})

# /interface_loads: the coupling load's record, written, read back and resumed.
iw_add_test(test_interface_loads LABEL unit SOURCES test_interface_loads.cpp LIBS iw_test_meshes)

add_executable(write_sample_results write_sample_results.cpp)
target_link_libraries(write_sample_results PRIVATE iw_core iw_test_meshes)
iw_warnings(write_sample_results)

set(IW_RESULTS_SAMPLE_DIR ${PROJECT_BINARY_DIR}/tests/io/sample_results)

# The writer runs once as a fixture; each reader check requires it, so
# `ctest -R results_readers_h5py_meshio` alone still writes the samples first.
add_test(NAME results_write_sample
  COMMAND write_sample_results ${IW_RESULTS_SAMPLE_DIR})
set_tests_properties(results_write_sample PROPERTIES
  LABELS regression FIXTURES_SETUP results_sample)

if(SYSTEM_PYTHON3)
  set(_check ${CMAKE_CURRENT_SOURCE_DIR}/check_results.py)
  # T3 mesh, 4 snapshots, probes, a section, energy and modes.
  add_test(NAME results_readers_h5py_meshio
    COMMAND ${SYSTEM_PYTHON3} ${_check} ${IW_RESULTS_SAMPLE_DIR}/sample_t3.h5
      --expect-snapshots 4 --expect-probes crest,toe --expect-sections base
      --expect-modes 3)
  # T6 mesh (Triangle_6 in the XDMF).
  add_test(NAME results_readers_h5py_meshio_t6
    COMMAND ${SYSTEM_PYTHON3} ${_check} ${IW_RESULTS_SAMPLE_DIR}/sample_t6.h5
      --expect-snapshots 2 --expect-probes crest --expect-sections base
      --expect-modes 0)
  # No snapshot: the XDMF is a single mesh grid.
  add_test(NAME results_readers_h5py_meshio_mesh_only
    COMMAND ${SYSTEM_PYTHON3} ${_check} ${IW_RESULTS_SAMPLE_DIR}/sample_mesh_only.h5
      --expect-snapshots 0 --expect-probes "" --expect-sections "")
  # DEM-only (no FE mesh): 6 discs, 4 disc snapshots as discs leave, DEM energy; the discs
  # XDMF is read with meshio's TimeSeriesReader.
  add_test(NAME results_readers_h5py_meshio_discs
    COMMAND ${SYSTEM_PYTHON3} ${_check} ${IW_RESULTS_SAMPLE_DIR}/sample_discs.h5
      --expect-snapshots 0 --expect-probes "" --expect-sections "" --expect-modes 0
      --expect-disc-snapshots 4)
  # Coupled: T3 mesh with 3 snapshots and 5 discs with 3 disc snapshots, two XDMF files.
  add_test(NAME results_readers_h5py_meshio_coupled
    COMMAND ${SYSTEM_PYTHON3} ${_check} ${IW_RESULTS_SAMPLE_DIR}/sample_coupled.h5
      --expect-snapshots 3 --expect-probes crest --expect-sections base --expect-modes 0
      --expect-disc-snapshots 3)
  # The FE-only samples have no discs.
  add_test(NAME results_readers_h5py_meshio_no_discs
    COMMAND ${SYSTEM_PYTHON3} ${_check} ${IW_RESULTS_SAMPLE_DIR}/sample_t3.h5
      --expect-disc-snapshots 0)
  set_tests_properties(results_readers_h5py_meshio results_readers_h5py_meshio_t6
    results_readers_h5py_meshio_mesh_only results_readers_h5py_meshio_discs
    results_readers_h5py_meshio_coupled results_readers_h5py_meshio_no_discs PROPERTIES
    LABELS regression FIXTURES_REQUIRED results_sample)
else()
  message(WARNING "tests/io: /usr/bin/python3 not found; results_readers_h5py_meshio skipped")
endif()
