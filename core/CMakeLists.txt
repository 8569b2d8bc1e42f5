# iw_core: FEM, time integration, modal analysis, DEM, contact, coupling, scenes, the drivers and
# their results. Links Eigen (and Spectra, header-only); HDF5 is used by
# core/io/hdf5.cpp and core/io/results_writer.cpp alone. Its folders are layered
# (docs/design.md, "Layers"; scripts/check_layers.py).
add_library(iw_core STATIC
  fem/mesh.cpp
  fem/material.cpp
  fem/elements.cpp
  fem/fe_model.cpp
  fem/foundation.cpp
  fem/stress.cpp
  time/time_function.cpp
  time/ss22.cpp
  modal/modal.cpp
  scene/scene.cpp
  scene/accuracy_presets.cpp
  scene/scene_fields.cpp
  io/scene_loader.cpp
  io/scene_loader_dem.cpp
  io/scene_loader_design.cpp
  io/hdf5.cpp
  io/results_writer.cpp
  io/scene_writer.cpp
  io/scene_diff.cpp
  sim/fe_analysis.cpp
  sim/dem_analysis.cpp
  sim/coupled_analysis.cpp
  sim/coupled_watch.cpp
  sim/pinball_interface.cpp
  sim/interface_record.cpp
  sim/checkpoint.cpp
  dem/dem_state.cpp
  sim/accuracy.cpp
  dem/discs.cpp
  dem/cell_grid.cpp
  contact/contact_laws.cpp
  contact/boundary_contact.cpp
  dem/dem_system.cpp
  dem/dem_forces.cpp
  dem/dem_pinballs.cpp
  dem/dem_neighbours.cpp
  dem/dem_sleep.cpp
  dem/dem_ledger.cpp
  coupling/pinballs.cpp
  stability/rigid_block.cpp
  results/results_reader.cpp
  results/summary.cpp
  parallel.cpp
  state_stream.cpp
)
target_include_directories(iw_core PUBLIC ${PROJECT_SOURCE_DIR})
target_include_directories(iw_core SYSTEM PUBLIC ${SPECTRA_INCLUDE_DIR})
target_include_directories(iw_core SYSTEM PRIVATE ${HDF5_C_INCLUDE_DIRS})
target_link_libraries(iw_core PUBLIC Eigen3::Eigen PRIVATE PkgConfig::TOMLPP ${HDF5_C_LIBRARIES}
  nlohmann_json::nlohmann_json)
target_compile_definitions(iw_core PUBLIC IW_VERSION="${PROJECT_VERSION}")
# Eigen would otherwise parallelise its own products under -fopenmp; the engine's loops are the
# ones threaded (and split so that the results do not depend on the thread count).
target_compile_definitions(iw_core PUBLIC EIGEN_DONT_PARALLELIZE)
if(OpenMP_CXX_FOUND)
  target_link_libraries(iw_core PUBLIC OpenMP::OpenMP_CXX)
  target_compile_definitions(iw_core PUBLIC IW_HAVE_OPENMP=1)
else()
  target_compile_options(iw_core PRIVATE -Wno-unknown-pragmas)
endif()
# The build a checkpoint belongs to (core/sim/checkpoint.cpp).
set(IW_BUILD_TYPE_ID "${CMAKE_BUILD_TYPE}")
if(IW_SANITIZE)
  string(APPEND IW_BUILD_TYPE_ID " sanitize")
endif()
set_source_files_properties(sim/checkpoint.cpp PROPERTIES COMPILE_DEFINITIONS
  "IW_BUILD_TYPE=\"${IW_BUILD_TYPE_ID}\"")
iw_warnings(iw_core)
