# DEM half: discs, NBS contact search, contact laws, and the physics outcomes of the laws
# (restitution, contact duration, critical step, oblique impact: docs/validation.md, "Rocks (DEM)").
iw_add_test(test_dem_grid LABEL unit SOURCES test_dem_grid.cpp)
iw_add_test(test_contact_laws LABEL unit SOURCES test_contact_laws.cpp)
iw_add_test(test_contact_validation LABEL validation SOURCES test_contact_validation.cpp)
iw_add_test(test_dem_system LABEL validation SOURCES test_dem_system.cpp LIBS iw_workflows)
iw_add_test(test_tangential_restitution LABEL validation SOURCES test_tangential_restitution.cpp LIBS iw_workflows)
iw_add_test(test_dem_analysis LABEL validation SOURCES test_dem_analysis.cpp)
iw_add_test(test_coupling LABEL validation SOURCES test_coupling.cpp LIBS iw_test_meshes)
iw_add_test(test_body_contact LABEL validation SOURCES test_body_contact.cpp LIBS iw_test_meshes)
# Threads give the same bits as one thread: only where the build has OpenMP.
if(OpenMP_CXX_FOUND)
  iw_add_test(test_threads LABEL unit SOURCES test_threads.cpp)
endif()
# Sleeping discs; its 1-versus-2-threads case is compiled in only where the build has OpenMP.
iw_add_test(test_sleep LABEL validation SOURCES test_sleep.cpp)
if(OpenMP_CXX_FOUND)
  target_compile_definitions(test_sleep PRIVATE IW_TEST_SLEEP_THREADS=1)
endif()
