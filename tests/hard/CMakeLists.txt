# Hard cases (issue 7): each runs a scene at an extreme and asserts that it finishes with finite
# values, within its energy tolerance, with no disc centre ending inside the wall or the ground
# (no tunnelling) and no disc lost without being counted. Under the sanitizers (IW_SANITIZE) the
# long runs are shortened, since the instrumented build is about ten times slower; the checks are
# the same.
iw_add_test(test_hard_cases LABEL hard SOURCES test_hard_cases.cpp LIBS iw_workflows)
if(IW_SANITIZE)
  target_compile_definitions(test_hard_cases PRIVATE IW_SANITIZED=1)
endif()
