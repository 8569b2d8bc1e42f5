# FE core: elements, assembly, patch and convergence tests, SS22, modal analysis.
add_library(iw_test_meshes STATIC test_meshes.cpp)
target_link_libraries(iw_test_meshes PUBLIC iw_core)
iw_warnings(iw_test_meshes)

iw_add_test(test_elements LABEL unit SOURCES test_elements.cpp)
iw_add_test(test_fe_model LABEL validation SOURCES test_fe_model.cpp LIBS iw_test_meshes)
iw_add_test(test_ss22 LABEL validation SOURCES test_ss22.cpp)
iw_add_test(test_modal LABEL unit SOURCES test_modal.cpp LIBS iw_test_meshes)
# The run's repeated stress recovery against recover_stress(), bit for bit.
iw_add_test(test_stress_recovery LABEL unit SOURCES test_stress_recovery.cpp LIBS iw_test_meshes)
# Assembly and stress recovery on threads give the bits of one thread: only with OpenMP.
if(OpenMP_CXX_FOUND)
  iw_add_test(test_fe_threads LABEL unit SOURCES test_fe_threads.cpp LIBS iw_test_meshes)
endif()
