// Conversion of the mesh held by the current Gmsh model into an iw::FeMesh. Internal to
// iw_meshing; call only inside a GmshSession (meshing/gmsh_session.h).
#pragma once

#include "core/fem/mesh.h"

#include <string>

namespace iw {

/// Builds the FeMesh of `order` (1 = T3, 2 = T6) from the current Gmsh model:
///  - elements: every 2D element of every surface; they must be 3- or 6-node triangles (any
///    other 2D type, or any 3D element, is an InputError naming `source` and the type). When the
///    model's order differs from `order`, gmsh::model::mesh::setOrder(order) converts it first.
///  - nodes: only those used by the triangles, renumbered 0..n-1 in ascending Gmsh tag order
///    (so a file written with tags 1..n reads back with the same numbering); z must be 0.
///  - every element is made counter-clockwise (corners 1, 2 and the mid nodes swapped).
///  - physical curves -> edge sets (a, b[, mid]) plus node sets of the same name; physical
///    points -> node sets. Unnamed groups are called "group_<tag>"; groups with the same name
///    are merged. A boundary edge is oriented so that the body lies on its left; an interior
///    edge keeps the orientation it has in Gmsh. Every edge must be an edge of a triangle.
/// Does not call check_mesh (the caller does, once, with its own source name).
FeMesh extract_fe_mesh(int order, const std::string& source);

}  // namespace iw
