# The pipeline and the command-line tool end to end, and the validation suite.
iw_add_test(test_validation LABEL validation SOURCES test_validation.cpp LIBS iw_workflows)
iw_add_test(test_ensemble LABEL unit SOURCES test_ensemble.cpp LIBS iw_workflows)
iw_add_test(test_sensitivity LABEL unit SOURCES test_sensitivity.cpp LIBS iw_workflows)
iw_add_test(test_check_explanation LABEL unit SOURCES test_check_explanation.cpp LIBS iw_workflows)
iw_add_test(test_design_corners LABEL unit SOURCES test_design_corners.cpp
  LIBS iw_workflows iw_test_meshes)
# The CalculiX deck writer of `impactwall export` on hand-made runs.
iw_add_test(test_export_calculix LABEL unit SOURCES test_export_calculix.cpp
  LIBS iw_workflows iw_test_meshes)

add_test(NAME cli_run_beam_sample
  COMMAND ${SYSTEM_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/check_run.py $<TARGET_FILE:impactwall>
          ${PROJECT_SOURCE_DIR}/samples/beam_modes.toml ${CMAKE_CURRENT_BINARY_DIR}/out_beam
          --set analysis.transient.duration=0.02 --set "output.snapshots=[0.0, 0.01, 0.02]")
set_tests_properties(cli_run_beam_sample PROPERTIES LABELS regression FIXTURES_SETUP beam_results)

add_test(NAME cli_results_readers
  COMMAND ${SYSTEM_PYTHON3} ${PROJECT_SOURCE_DIR}/tests/io/check_results.py
          ${CMAKE_CURRENT_BINARY_DIR}/out_beam/results.h5 --expect-snapshots 3
          --expect-probes quarter_span,mid_span_bottom --expect-modes 4)
set_tests_properties(cli_results_readers PROPERTIES LABELS regression FIXTURES_REQUIRED beam_results)

add_test(NAME cli_bad_inputs_exit_2
  COMMAND ${SYSTEM_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/check_cli_errors.py
          $<TARGET_FILE:impactwall> ${PROJECT_SOURCE_DIR}/tests/bad_inputs
          ${CMAKE_CURRENT_BINARY_DIR}/out_bad)
set_tests_properties(cli_bad_inputs_exit_2 PROPERTIES LABELS regression)

add_test(NAME cli_help_and_version COMMAND $<TARGET_FILE:impactwall> --version)
set_tests_properties(cli_help_and_version PROPERTIES LABELS unit PASS_REGULAR_EXPRESSION "impactwall [0-9]+\\.[0-9]+\\.[0-9]+")

# DEM samples end to end, and their results read by h5py and meshio.
foreach(case disc_drop incline_roll pile)
  add_test(NAME cli_run_${case}
    COMMAND ${SYSTEM_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/check_dem_run.py $<TARGET_FILE:impactwall>
            ${PROJECT_SOURCE_DIR}/samples/${case}.toml ${CMAKE_CURRENT_BINARY_DIR}/out_${case} ${case})
  set_tests_properties(cli_run_${case} PROPERTIES LABELS regression FIXTURES_SETUP dem_${case})
endforeach()
add_test(NAME cli_dem_results_readers
  COMMAND ${SYSTEM_PYTHON3} ${PROJECT_SOURCE_DIR}/tests/io/check_results.py
          ${CMAKE_CURRENT_BINARY_DIR}/out_disc_drop/results.h5 --expect-snapshots 0
          --expect-probes "" --expect-sections "" --expect-disc-snapshots 5)
set_tests_properties(cli_dem_results_readers PROPERTIES LABELS regression FIXTURES_REQUIRED dem_disc_drop)

# A DEM step above the critical one is refused with the critical step in the message (exit 2).
add_test(NAME cli_dem_dt_above_critical
  COMMAND $<TARGET_FILE:impactwall> run ${PROJECT_SOURCE_DIR}/samples/incline_roll.toml
          -o ${CMAKE_CURRENT_BINARY_DIR}/out_unstable --set dem.dt=0.01)
set_tests_properties(cli_dem_dt_above_critical PROPERTIES LABELS regression
  PASS_REGULAR_EXPRESSION "above the critical step [0-9.e-]+ s")
# The paper's impact wall (5.2), FE-DEM coupled, shortened to 0.8 s (the rocks reach the wall),
# through `impactwall design`: checks, probes.csv, and the PDF report where Qt is found.
add_test(NAME cli_run_impact_wall
  COMMAND ${SYSTEM_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/check_coupled_run.py $<TARGET_FILE:impactwall>
          ${PROJECT_SOURCE_DIR}/samples/impact_wall.toml ${CMAKE_CURRENT_BINARY_DIR}/out_impact_wall 0.8
          $<$<BOOL:${IW_HAVE_REPORTS}>:--expect-report>)
set_tests_properties(cli_run_impact_wall PROPERTIES LABELS regression
  FIXTURES_SETUP impact_wall_design)
# dem.stiffness = "materials": each contact kind's k_n, overlap and duration in summary.json
# against the Hertz line contact computed in the check itself.
add_test(NAME cli_materials_stiffness
  COMMAND ${SYSTEM_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/check_materials_stiffness.py
          $<TARGET_FILE:impactwall> ${CMAKE_CURRENT_BINARY_DIR}/out_materials_stiffness)
set_tests_properties(cli_materials_stiffness PROPERTIES LABELS validation)
# dem.rocks = "blocks": a sphere rolls at 5/7 g sin, a block's mass spread over the width.
add_test(NAME cli_rock_blocks
  COMMAND ${SYSTEM_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/check_rock_blocks.py
          $<TARGET_FILE:impactwall> ${PROJECT_SOURCE_DIR}/samples
          ${CMAKE_CURRENT_BINARY_DIR}/out_rock_blocks)
set_tests_properties(cli_rock_blocks PROPERTIES LABELS validation)
# The wall under the run's own rock loads on one rock: the replay against the full reruns.
add_test(NAME cli_wall_replay
  COMMAND ${SYSTEM_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/check_wall_replay.py
          $<TARGET_FILE:impactwall> ${PROJECT_SOURCE_DIR}/samples
          ${CMAKE_CURRENT_BINARY_DIR}/out_wall_replay)
set_tests_properties(cli_wall_replay PROPERTIES LABELS validation)
# `impactwall design --ensemble 2` with its sensitivity: each rerun an ensemble of the same
# rock paths, its table against the ensembles' own records.
add_test(NAME cli_ensemble_sensitivity
  COMMAND ${SYSTEM_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/check_ensemble_sensitivity.py
          $<TARGET_FILE:impactwall> ${PROJECT_SOURCE_DIR}/samples/impact_wall.toml
          ${CMAKE_CURRENT_BINARY_DIR}/out_ensemble_sensitivity)
set_tests_properties(cli_ensemble_sensitivity PROPERTIES LABELS regression)
# The sample's wall on a frictional base: the base's weight, Coulomb's bound on its shear, and
# the impact checks reading the run's own slide and tilt.
add_test(NAME cli_frictional_design
  COMMAND ${SYSTEM_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/check_frictional_design.py
          $<TARGET_FILE:impactwall> ${PROJECT_SOURCE_DIR}/samples
          ${CMAKE_CURRENT_BINARY_DIR}/out_frictional_design)
set_tests_properties(cli_frictional_design PROPERTIES LABELS validation)
# `impactwall design --ensemble 5` on the sample shortened to 0.75 s: the 95th-percentile checks
# and their order-statistics interval against the samples' own records.
add_test(NAME cli_design_ensemble
  COMMAND ${SYSTEM_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/check_design_ensemble.py $<TARGET_FILE:impactwall>
          ${PROJECT_SOURCE_DIR}/samples/impact_wall.toml ${CMAKE_CURRENT_BINARY_DIR}/out_design_ensemble
          $<$<BOOL:${IW_HAVE_REPORTS}>:--expect-report>)
set_tests_properties(cli_design_ensemble PROPERTIES LABELS regression)

# A rock hitting a near-rigid FE block head on: the peak contact force and the contact duration
# against the closed form of the clipped spring-dashpot (2 %), at a face node (where the dented
# node once made two face contacts in the edge mode) and between nodes; in the smooth edge mode
# and on the pinballs' polyline, the default (one contact on a face).
function(iw_contact_force_test name offset setting)
  add_test(NAME cli_contact_force_${name}
    COMMAND ${SYSTEM_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/check_contact_force.py
            $<TARGET_FILE:impactwall> ${PROJECT_SOURCE_DIR}/samples
            ${CMAKE_CURRENT_BINARY_DIR}/out_contact_force_${name} ${offset} --set "${setting}")
  set_tests_properties(cli_contact_force_${name} PROPERTIES LABELS validation)
endfunction()
iw_contact_force_test(edges_node 0.0 "coupling.mode=\"edges\"")
iw_contact_force_test(edges_between 0.013 "coupling.mode=\"edges\"")
iw_contact_force_test(pinballs_node 0.0 "coupling.pinball_surface=\"polyline\"")
iw_contact_force_test(pinballs_between 0.013 "coupling.pinball_surface=\"polyline\"")
iw_contact_force_test(pinballs8_node 0.0 "coupling.pinballs_per_edge=8")

# An accuracy preset on the same scene (its own DT and safety taken out): summary.json and the
# report state the preset, the DT it resolved to and the preset's measured figures.
add_test(NAME cli_design_accuracy_preset
  COMMAND ${SYSTEM_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/check_accuracy_preset.py $<TARGET_FILE:impactwall>
          ${PROJECT_SOURCE_DIR}/samples/impact_wall.toml ${CMAKE_CURRENT_BINARY_DIR}/out_accuracy_preset
          fast 0.2 0.25 $<$<BOOL:${IW_HAVE_REPORTS}>:--expect-report>)
set_tests_properties(cli_design_accuracy_preset PROPERTIES LABELS regression)

# `impactwall report` on that output: the same report text without rerunning, and bad folders
# (missing, damaged results.h5, no summary.json, an older summary.json, the FE-only beam run)
# refused with exit 2 and nothing overwritten.
add_test(NAME cli_report_rebuild
  COMMAND ${SYSTEM_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/check_report_rebuild.py $<TARGET_FILE:impactwall>
          ${CMAKE_CURRENT_BINARY_DIR}/out_impact_wall ${CMAKE_CURRENT_BINARY_DIR}/out_beam
          ${CMAKE_CURRENT_BINARY_DIR}/out_report_rebuild ${PROJECT_SOURCE_DIR}/samples
          $<$<BOOL:${IW_HAVE_REPORTS}>:--expect-report>)
set_tests_properties(cli_report_rebuild PROPERTIES LABELS regression
  FIXTURES_REQUIRED "impact_wall_design;beam_results")

# Ctrl-C (SIGINT) and SIGTERM during a run: exit 128 + signal, valid results up to the time
# reached (issue 7).
add_test(NAME cli_interrupt_keeps_valid_results
  COMMAND ${SYSTEM_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/check_interrupt.py $<TARGET_FILE:impactwall>
          ${PROJECT_SOURCE_DIR}/samples/pile.toml ${CMAKE_CURRENT_BINARY_DIR}/out_interrupt)
set_tests_properties(cli_interrupt_keeps_valid_results PROPERTIES LABELS regression TIMEOUT 900)

# Stop and resume (issue 7): SIGINT part way through an FE-only, a DEM-only, a coupled run and
# a design run (design --resume, probes.csv compared too),
# refusals of a missing, truncated, damaged and foreign checkpoint (exit 2, folder unchanged),
# then `run --resume`: every dataset of results.h5 and summary.json equal the uninterrupted
# run's exactly.
add_test(NAME cli_resume_equals_uninterrupted
  COMMAND ${SYSTEM_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/check_resume.py $<TARGET_FILE:impactwall>
          ${PROJECT_SOURCE_DIR}/samples ${CMAKE_CURRENT_BINARY_DIR}/out_resume)
set_tests_properties(cli_resume_equals_uninterrupted PROPERTIES LABELS regression TIMEOUT 900)

# `impactwall study` (issue 7, what accuracy costs in time): a 2 x 2 study on the beam, the
# reference, the T3/T6 ordering, study.png where Qt is found, and bad keys (exit 2).
add_test(NAME cli_study_beam
  COMMAND ${SYSTEM_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/check_study.py $<TARGET_FILE:impactwall>
          ${PROJECT_SOURCE_DIR}/samples/beam_modes.toml ${CMAKE_CURRENT_BINARY_DIR}/out_study
          $<$<BOOL:${IW_HAVE_REPORTS}>:--expect-png>)
set_tests_properties(cli_study_beam PROPERTIES LABELS regression)

# `impactwall ensemble` (issue 8): 4 samples of a short impact wall on 1 and 2 threads give
# identical ensemble.csv and ensemble.json; percentiles, design block, report; bad input exit 2.
add_test(NAME cli_ensemble_threads
  COMMAND ${SYSTEM_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/check_ensemble.py $<TARGET_FILE:impactwall>
          ${PROJECT_SOURCE_DIR}/samples/impact_wall.toml ${CMAKE_CURRENT_BINARY_DIR}/out_ensemble
          $<$<BOOL:${IW_HAVE_REPORTS}>:--expect-report>)
set_tests_properties(cli_ensemble_threads PROPERTIES LABELS regression
  FIXTURES_SETUP ensemble_threads)
# The same ensemble on 2 MPI ranks equals the threaded run (only where MPI is built; CI runs as
# root, hence --allow-run-as-root). Not under the sanitizers: OpenMPI's own allocations at
# MPI_Init are reported as leaks there.
if(IW_HAVE_MPI AND NOT IW_SANITIZE)
  add_test(NAME cli_ensemble_mpi
    COMMAND ${SYSTEM_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/check_ensemble.py $<TARGET_FILE:impactwall>
            ${PROJECT_SOURCE_DIR}/samples/impact_wall.toml ${CMAKE_CURRENT_BINARY_DIR}/out_ensemble
            --mpirun ${IW_MPIEXEC} --reference ${CMAKE_CURRENT_BINARY_DIR}/out_ensemble/t2)
  set_tests_properties(cli_ensemble_mpi PROPERTIES LABELS regression
    FIXTURES_REQUIRED ensemble_threads)
endif()

# The sample wall's stresses under its own rocks against CalculiX on the same interface load:
# samples/impact_wall.toml to 0.70 s (the rocks reach the wall at 0.674 s) with a row per FE
# step and theta 1/2 (ccx's rule), the critical nodes' histories within 2 % of their peaks
# (measured 0.6 %). About 3 minutes, most of it ccx's. Skipped (exit 77) without ccx.
add_test(NAME cli_sample_calculix
  COMMAND ${SYSTEM_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/check_sample_calculix.py
          $<TARGET_FILE:impactwall> ${PROJECT_SOURCE_DIR}/samples ${CMAKE_CURRENT_BINARY_DIR}/out_sample_calculix 0.70)
set_tests_properties(cli_sample_calculix PROPERTIES LABELS validation SKIP_RETURN_CODE 77
  TIMEOUT 900)

# `impactwall export --format calculix` against CalculiX (ccx) on samples/one_rock.toml: the
# refusals, a static load case to 1e-5, and the impact's stress history at two elements over the
# contact window (docs/calculix.md). Without ccx on PATH it is skipped (exit 77) after the
# refusals.
add_test(NAME cli_export_calculix
  COMMAND ${SYSTEM_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/check_calculix_export.py
          $<TARGET_FILE:impactwall> ${PROJECT_SOURCE_DIR}/samples ${CMAKE_CURRENT_BINARY_DIR}/out_calculix)
set_tests_properties(cli_export_calculix PROPERTIES LABELS regression SKIP_RETURN_CODE 77
  TIMEOUT 600)
