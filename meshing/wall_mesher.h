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
///
/// Details the callers may rely on:
///  - elements are counter-clockwise; nodes are numbered 0..n-1, only nodes used by elements
///    (a file's nodes in ascending tag order, unless an order conversion renumbers them);
///  - an edge-set edge on the boundary runs with the body on its left (like boundary_edges);
///  - element_count is met within 10 % whenever a uniform size can give it; the count is a step
///    function of the size, so a small target or a thin body (a whole row of elements appears at
///    once) may get the closest achievable count instead. A structured rectangle has 2 nx ny
///    elements with nx, ny even. More than 2e6 elements (estimated) is an InputError;
///  - a .msh file (MSH 4.1 ASCII or binary, or MSH 2.2 ASCII; parsed by meshing/msh_reader.h,
///    never by Gmsh's own reader) must hold 3- or 6-node triangles in the plane z = 0; its order
///    is converted to `order` when it differs; physical surfaces are ignored.
FeMesh mesh_body(const GeometrySpec& geometry, int order, const std::string& base_dir);

/// Writes `mesh` as a Gmsh .msh v4.1 ASCII file with its named sets as physical groups, so that
/// mesh_body can read it back with the same sets. Coordinates are written with 16 significant
/// digits. A node set equal to the nodes of the edge set of the same name is not written apart
/// (the reader rebuilds it); any other node set becomes a physical point group (so a node set
/// named like an edge set but holding other nodes reads back as the union of both). The elements
/// form a physical surface "body". Throws std::invalid_argument for an inconsistent mesh and
/// InputError when the file cannot be written.
void write_msh(const FeMesh& mesh, const std::string& path);

}  // namespace iw
