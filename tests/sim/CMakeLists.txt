# The analysis drivers as a whole: stopping a run part way (the cancel flag the GUI and the CLI's
# SIGINT set) leaves valid results that end where the run stopped. Accuracy presets: the loader
# rules and DT resolved from the staggered contact limit.
iw_add_test(test_cancel LABEL regression SOURCES test_cancel.cpp LIBS iw_workflows HDF5::HDF5)
iw_add_test(test_effects LABEL unit SOURCES test_effects.cpp LIBS iw_workflows)
# Checkpoint and resume: a stopped driver's state restored into a fresh one continues bitwise.
iw_add_test(test_resume LABEL regression SOURCES test_resume.cpp LIBS iw_workflows)
iw_add_test(test_accuracy LABEL unit SOURCES test_accuracy.cpp LIBS iw_workflows)
# The FE solve skipped while the body rests in equilibrium under unchanged loads.
iw_add_test(test_rest LABEL unit SOURCES test_rest.cpp LIBS iw_workflows)
# Multi-rate stepping against lockstep on one rock striking the impact wall.
iw_add_test(test_multirate LABEL validation SOURCES test_multirate.cpp LIBS iw_workflows)
target_compile_definitions(test_multirate PRIVATE IW_SOURCE_SAMPLES="${PROJECT_SOURCE_DIR}/samples")
# A rock rebounding off a near-rigid FE block returns the requested restitution.
iw_add_test(test_wall_rebound LABEL validation SOURCES test_wall_rebound.cpp LIBS iw_workflows)
target_compile_definitions(test_wall_rebound PRIVATE IW_SOURCE_SAMPLES="${PROJECT_SOURCE_DIR}/samples")
# The work the rocks do on the wall equals the work the wall receives (the interface solve).
iw_add_test(test_wall_ledger LABEL validation SOURCES test_wall_ledger.cpp LIBS iw_workflows)
target_compile_definitions(test_wall_ledger PRIVATE IW_SOURCE_SAMPLES="${PROJECT_SOURCE_DIR}/samples")
# A block on a frictional base against the closed forms of a Winkler-Coulomb foundation.
iw_add_test(test_frictional_base LABEL validation SOURCES test_frictional_base.cpp LIBS iw_workflows)
