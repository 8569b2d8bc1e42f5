# iw_meshing: Gmsh-generated wall and beam meshes, .msh v4 reading and writing.
add_library(iw_meshing STATIC
  wall_mesher.cpp
  gmsh_session.cpp
  gmsh_extract.cpp
)
target_link_libraries(iw_meshing PUBLIC iw_core PRIVATE iw_gmsh)
iw_warnings(iw_meshing)
