# iw_reports: the PDF design report, painted headless with Qt 6 (QPdfWriter + QPainter).
# Built only where Qt 6 Gui is found; `impactwall design` then writes report.pdf.
find_package(Qt6 COMPONENTS Gui QUIET)
if(Qt6Gui_FOUND)
  add_library(iw_reports STATIC report.cpp study_plot.cpp ensemble_report.cpp qt_paint.cpp)
  target_link_libraries(iw_reports PUBLIC iw_workflows PRIVATE Qt6::Gui)
  iw_warnings(iw_reports)
  set(IW_HAVE_REPORTS ON PARENT_SCOPE)
  message(STATUS "impactwall: Qt 6 found, the PDF report is built")
else()
  set(IW_HAVE_REPORTS OFF PARENT_SCOPE)
  message(STATUS "impactwall: Qt 6 not found, no PDF report (impactwall design says so)")
endif()
