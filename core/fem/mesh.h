// The finite-element mesh of one 2D body: node coordinates, T3 or T6 connectivity and named
// node and edge sets (supports, loads, probes and section cuts refer to them by name).
#pragma once

#include <Eigen/Core>

#include <map>
#include <string>
#include <vector>

namespace iw {

/// Node numbering inside an element: corners 0, 1, 2 counter-clockwise; for T6 the mid-edge
/// nodes follow as 3 on edge (0,1), 4 on edge (1,2), 5 on edge (2,0) (the Gmsh convention).
/// An edge is stored as (end a, end b) for T3 and (end a, end b, mid) for T6.
struct FeMesh {
  Eigen::MatrixX2d nodes;                              ///< #nodes by 2, [m]
  Eigen::MatrixXi elements;                            ///< #elements by 3 (T3) or 6 (T6)
  int order = 1;                                       ///< 1 = T3, 2 = T6
  std::map<std::string, std::vector<int>> node_sets;   ///< name -> sorted unique node indices
  std::map<std::string, Eigen::MatrixXi> edge_sets;    ///< name -> #edges by 2 (T3) or 3 (T6)

  int n_nodes() const { return static_cast<int>(nodes.rows()); }
  int n_elements() const { return static_cast<int>(elements.rows()); }
  int nodes_per_element() const { return order == 1 ? 3 : 6; }
};

/// Area of element e (straight-sided), [m^2]; negative when its corners run clockwise.
double element_signed_area(const FeMesh& mesh, int e);

/// Edges that belong to exactly one element, oriented so that the body lies on their left.
/// #edges by 2 (T3) or 3 (T6).
Eigen::MatrixXi boundary_edges(const FeMesh& mesh);

/// Checks shape and consistency: node indices in range, orders match, no inverted or degenerate
/// element (|area| below 1e-12 of the bounding-box area). Throws InputError naming the first
/// offending element, its nodes and its area; `source` names the mesh in the message.
void check_mesh(const FeMesh& mesh, const std::string& source);

/// Total area of the mesh, [m^2].
double mesh_area(const FeMesh& mesh);

/// The connected parts of the mesh (elements joined through shared nodes), numbered 0, 1, ...
/// in the order of their lowest element: one entry per element. Each part is an FE body of its
/// own for contact: the pinballs of two parts touch each other, those of one part never do.
std::vector<int> mesh_parts(const FeMesh& mesh);

}  // namespace iw
