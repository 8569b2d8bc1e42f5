# Design codes: hand-computed checks.
iw_add_test(test_design_codes LABEL unit SOURCES test_design_codes.cpp LIBS iw_standards iw_test_meshes)
iw_add_test(test_rigid_block LABEL validation SOURCES test_rigid_block.cpp LIBS iw_test_meshes)
