# Design codes: hand-computed checks.
iw_add_test(test_design_codes LABEL unit SOURCES test_design_codes.cpp LIBS iw_standards iw_test_meshes)
