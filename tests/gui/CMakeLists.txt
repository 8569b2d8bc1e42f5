# The design wizard driven through QTest on the offscreen platform; only where it is built.
if(TARGET impactwall-gui)
  find_package(Qt6 COMPONENTS Test QUIET)
  if(NOT Qt6Test_FOUND)
    message(STATUS "impactwall: Qt 6 Test not found, the wizard tests are not built")
    return()
  endif()
  add_executable(test_gui_wizard test_wizard.cpp)
  set_target_properties(test_gui_wizard PROPERTIES AUTOMOC ON)
  target_link_libraries(test_gui_wizard PRIVATE iw_gui Qt6::Test ${HDF5_C_LIBRARIES})
  target_include_directories(test_gui_wizard SYSTEM PRIVATE ${HDF5_C_INCLUDE_DIRS})
  target_compile_definitions(test_gui_wizard PRIVATE IW_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  iw_warnings(test_gui_wizard)
  foreach(fn writer_reads_back_every_sample loader_messages_stop_next
             walk_through_with_the_paper_values stop_midway_keeps_valid_partial_results
             stop_then_continue_runs_to_the_end
             closing_during_a_run_asks_then_stops open_results_folder_shows_the_run
             volume_and_grading_walk_through open_scene_with_volume_and_grading
             bad_grading_shows_the_loader_message)
    add_test(NAME gui_${fn} COMMAND test_gui_wizard ${fn})
    set_tests_properties(gui_${fn} PROPERTIES LABELS regression TIMEOUT 300
      ENVIRONMENT "QT_QPA_PLATFORM=offscreen")
  endforeach()
endif()
