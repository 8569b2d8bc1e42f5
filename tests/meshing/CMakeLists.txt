# tests/meshing: mesh_body (rectangle, trapezoid wall, .msh files) and write_msh.
# iw_gmsh only so that one test can re-save a mesh as binary .msh with Gmsh itself.
iw_add_test(test_wall_mesher LABEL unit SOURCES test_wall_mesher.cpp LIBS iw_meshing iw_gmsh)
