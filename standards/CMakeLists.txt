# iw_standards: design codes (NBR 11682, UNI 11211-4) and their checks; plain data, no FE types.
add_library(iw_standards STATIC design_code.cpp)
target_link_libraries(iw_standards PUBLIC iw_core)
iw_warnings(iw_standards)
