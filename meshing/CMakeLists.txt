# iw_meshing: Gmsh-generated wall and beam meshes, .msh v4 reading and writing, and rock packing
# (discs in a polygon; CGAL's Apollonius graph, used in packing.cpp only).
find_package(CGAL REQUIRED)

add_library(iw_meshing STATIC
  wall_mesher.cpp
  gmsh_session.cpp
  gmsh_extract.cpp
  msh_reader.cpp
  packing.cpp
)
target_link_libraries(iw_meshing PUBLIC iw_core PRIVATE iw_gmsh CGAL::CGAL)
iw_warnings(iw_meshing)
# GCC 12's middle end reports a false -Wmaybe-uninitialized inside CGAL's Apollonius_site_2 when
# packing.cpp is built with the sanitizers (RelWithDebInfo + ASan/UBSan); the report points into
# CGAL's header, not at project code, so that one warning is off for this one file.
set_source_files_properties(packing.cpp PROPERTIES COMPILE_OPTIONS "-Wno-maybe-uninitialized")
