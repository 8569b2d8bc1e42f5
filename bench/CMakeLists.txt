# Benchmarks: each prints its figures side by side; run with `make bench`. Not tests.
add_executable(bench_beam_modes bench_beam_modes.cpp)
target_link_libraries(bench_beam_modes PRIVATE iw_workflows)
target_compile_definitions(bench_beam_modes PRIVATE IW_SOURCE_SAMPLES="${PROJECT_SOURCE_DIR}/samples")
iw_warnings(bench_beam_modes)

add_executable(bench_dem_pile bench_dem_pile.cpp)
target_link_libraries(bench_dem_pile PRIVATE iw_workflows)
iw_warnings(bench_dem_pile)

add_executable(bench_coupling bench_coupling.cpp)
target_link_libraries(bench_coupling PRIVATE iw_workflows)
target_compile_definitions(bench_coupling PRIVATE IW_SOURCE_SAMPLES="${PROJECT_SOURCE_DIR}/samples")
iw_warnings(bench_coupling)

add_executable(bench_fe_threads bench_fe_threads.cpp)
target_link_libraries(bench_fe_threads PRIVATE iw_core)
iw_warnings(bench_fe_threads)

add_executable(bench_ss22 bench_ss22.cpp)
target_link_libraries(bench_ss22 PRIVATE iw_workflows)
target_compile_definitions(bench_ss22 PRIVATE IW_SOURCE_SAMPLES="${PROJECT_SOURCE_DIR}/samples")
iw_warnings(bench_ss22)
