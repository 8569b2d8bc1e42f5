# impactwall-gui: the Qt 6 Widgets design wizard. Built only where Qt 6 Widgets is found (and the
# PDF report library with it). iw_gui holds everything but main(), so that the tests drive the
# same wizard.
find_package(Qt6 COMPONENTS Widgets QUIET)
if(NOT Qt6Widgets_FOUND OR NOT TARGET iw_reports)
  message(STATUS "impactwall: Qt 6 Widgets not found, no design wizard (impactwall-gui)")
  return()
endif()
message(STATUS "impactwall: Qt 6 Widgets found, the design wizard impactwall-gui is built")

add_library(iw_gui STATIC
  scene_form.cpp scene_form.h
  views.cpp views.h
  run_worker.cpp run_worker.h
  wizard.cpp wizard.h
  pages_input.cpp
  pages_run.cpp
  screenshots.cpp screenshots.h
)
set_target_properties(iw_gui PROPERTIES AUTOMOC ON)
target_include_directories(iw_gui PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(iw_gui PUBLIC iw_workflows iw_reports Qt6::Widgets)
target_compile_definitions(iw_gui PRIVATE IW_SOURCE_SAMPLES="${PROJECT_SOURCE_DIR}/samples")
iw_warnings(iw_gui)

add_executable(impactwall-gui main.cpp)
target_link_libraries(impactwall-gui PRIVATE iw_gui)
iw_warnings(impactwall-gui)
