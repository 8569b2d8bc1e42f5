// Meshes of FE bodies with Gmsh: generated rectangles (beams) and trapezoidal walls, and any
// body read from a Gmsh .msh v4 file (its physical groups become named sets).
#pragma once

#include "core/fem/mesh.h"
#include "core/scene/scene.h"

#include <string>

namespace iw {

/// Meshes `geometry` with elements of `order` (1 = T3, 2 = T6). For generated geometry the
/// target is geometry.element_size or geometry.element_count (hit within 10 %).
/// Named sets of a rectangle: edges left, right, bottom, top; nodes bottom_left, bottom_right,
/// top_left, top_right, left_mid, right_mid, bottom_mid, top_mid (each one node), plus one node
/// set per edge set with the same name. Named sets of a trapezoid wall (impact face on the left):
/// edges base, impact_face, back_face, top; nodes bottom_left, bottom_right, top_left, top_right.
/// A .msh file: physical curves -> edge sets (and node sets of the same name), physical points ->
/// node sets; a file path is resolved against `base_dir` when relative.
/// Throws InputError for bad geometry, a missing or unreadable file, or a bad mesh.
FeMesh mesh_body(const GeometrySpec& geometry, int order, const std::string& base_dir);

/// Writes `mesh` as a Gmsh .msh v4.1 ASCII file with its named sets as physical groups, so that
/// mesh_body can read it back with the same sets.
void write_msh(const FeMesh& mesh, const std::string& path);

}  // namespace iw
