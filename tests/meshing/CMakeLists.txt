# tests/meshing: mesh_body (rectangle, trapezoid wall, .msh files) and write_msh.
# iw_gmsh only so that one test can re-save a mesh as binary .msh with Gmsh itself.
iw_add_test(test_wall_mesher LABEL unit SOURCES test_wall_mesher.cpp LIBS iw_meshing iw_gmsh)
# test_packing: pack_discs (no overlaps, inside, fractions, grading, reproducibility, errors).
iw_add_test(test_packing LABEL unit SOURCES test_packing.cpp LIBS iw_meshing)
# test_msh_reader: malformed .msh files (fuzz findings, docs/fuzzing.md) give a clear InputError.
iw_add_test(test_msh_reader LABEL unit SOURCES test_msh_reader.cpp LIBS iw_meshing)
