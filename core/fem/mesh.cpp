// Geometric queries and consistency checks on FeMesh.
#include "core/fem/mesh.h"

#include "core/error.h"

#include <algorithm>
#include <cmath>
#include <array>
#include <map>
#include <sstream>
#include <utility>

namespace iw {

double element_signed_area(const FeMesh& mesh, int e) {
  const auto a = mesh.nodes.row(mesh.elements(e, 0));
  const auto b = mesh.nodes.row(mesh.elements(e, 1));
  const auto c = mesh.nodes.row(mesh.elements(e, 2));
  return 0.5 * ((b(0) - a(0)) * (c(1) - a(1)) - (c(0) - a(0)) * (b(1) - a(1)));
}

std::vector<int> mesh_parts(const FeMesh& mesh) {
  // Union-find over the nodes: every element joins its nodes; a part is a root's elements.
  std::vector<int> parent(static_cast<std::size_t>(mesh.n_nodes()));
  for (std::size_t i = 0; i < parent.size(); ++i) parent[i] = static_cast<int>(i);
  auto root = [&](int i) {
    while (parent[static_cast<std::size_t>(i)] != i) {
      int& p = parent[static_cast<std::size_t>(i)];
      p = parent[static_cast<std::size_t>(p)];   // path halving
      i = p;
    }
    return i;
  };
  for (int e = 0; e < mesh.n_elements(); ++e)
    for (Eigen::Index c = 1; c < mesh.elements.cols(); ++c) {
      const int a = root(mesh.elements(e, 0)), b = root(mesh.elements(e, c));
      if (a != b) parent[static_cast<std::size_t>(std::max(a, b))] = std::min(a, b);
    }
  std::vector<int> part(static_cast<std::size_t>(mesh.n_elements()));
  std::vector<int> label(parent.size(), -1);
  int parts = 0;
  for (int e = 0; e < mesh.n_elements(); ++e) {
    int& l = label[static_cast<std::size_t>(root(mesh.elements(e, 0)))];
    if (l < 0) l = parts++;
    part[static_cast<std::size_t>(e)] = l;
  }
  return part;
}

double mesh_area(const FeMesh& mesh) {
  double area = 0.0;
  for (int e = 0; e < mesh.n_elements(); ++e) area += element_signed_area(mesh, e);
  return area;
}

Eigen::MatrixXi boundary_edges(const FeMesh& mesh) {
  // An edge shared by two elements appears once in each direction; a boundary edge only once.
  // Key by the sorted corner pair, keep the element's own orientation (body on the left for a
  // counter-clockwise element).
  static constexpr int corner_a[3] = {0, 1, 2};
  static constexpr int corner_b[3] = {1, 2, 0};
  static constexpr int mid[3] = {3, 4, 5};
  struct Seen {
    int count = 0;
    int a = 0, b = 0, m = -1;
  };
  std::map<std::pair<int, int>, Seen> edges;
  for (int e = 0; e < mesh.n_elements(); ++e) {
    for (int k = 0; k < 3; ++k) {
      const int a = mesh.elements(e, corner_a[k]);
      const int b = mesh.elements(e, corner_b[k]);
      auto& s = edges[{std::min(a, b), std::max(a, b)}];
      ++s.count;
      s.a = a;
      s.b = b;
      s.m = mesh.order == 2 ? mesh.elements(e, mid[k]) : -1;
    }
  }
  const int cols = mesh.order == 2 ? 3 : 2;
  std::vector<std::array<int, 3>> out;
  for (const auto& [key, s] : edges)
    if (s.count == 1) out.push_back({s.a, s.b, s.m});
  Eigen::MatrixXi result(static_cast<Eigen::Index>(out.size()), cols);
  for (std::size_t i = 0; i < out.size(); ++i)
    for (int c = 0; c < cols; ++c) result(static_cast<Eigen::Index>(i), c) = out[i][c];
  return result;
}

void check_mesh(const FeMesh& mesh, const std::string& source) {
  auto fail = [&](const std::string& what) { throw InputError(source + ": " + what); };
  if (mesh.order != 1 && mesh.order != 2)
    fail("element order must be 1 (T3) or 2 (T6), got " + std::to_string(mesh.order));
  if (mesh.n_nodes() < 3) fail("mesh has fewer than 3 nodes");
  if (mesh.n_elements() < 1) fail("mesh has no triangle elements");
  if (mesh.elements.cols() != mesh.nodes_per_element())
    fail("elements have " + std::to_string(mesh.elements.cols()) + " nodes, expected " +
         std::to_string(mesh.nodes_per_element()) + " for order " + std::to_string(mesh.order));
  if (!mesh.nodes.allFinite()) fail("mesh has non-finite node coordinates");
  for (int e = 0; e < mesh.n_elements(); ++e)
    for (int k = 0; k < mesh.elements.cols(); ++k) {
      const int n = mesh.elements(e, k);
      if (n < 0 || n >= mesh.n_nodes())
        fail("element " + std::to_string(e) + " refers to node " + std::to_string(n) +
             ", outside 0.." + std::to_string(mesh.n_nodes() - 1));
    }
  const Eigen::Vector2d lo = mesh.nodes.colwise().minCoeff();
  const Eigen::Vector2d hi = mesh.nodes.colwise().maxCoeff();
  const double box_area = (hi - lo).prod();
  if (!(box_area > 0.0)) fail("mesh nodes are collinear (zero bounding-box area)");
  for (int e = 0; e < mesh.n_elements(); ++e) {
    const double area = element_signed_area(mesh, e);
    if (std::abs(area) <= 1e-12 * box_area || area < 0.0) {
      std::ostringstream msg;
      msg << "element " << e << " (nodes " << mesh.elements(e, 0) << ", " << mesh.elements(e, 1)
          << ", " << mesh.elements(e, 2) << ") is "
          << (area < 0.0 && std::abs(area) > 1e-12 * box_area ? "inverted (clockwise)"
                                                                  : "degenerate")
          << ", area " << area << " m^2";
      fail(msg.str());
    }
  }
  for (const auto& [name, set] : mesh.node_sets)
    for (int n : set)
      if (n < 0 || n >= mesh.n_nodes())
        fail("node set '" + name + "' refers to node " + std::to_string(n) + " outside the mesh");
  for (const auto& [name, set] : mesh.edge_sets)
    for (Eigen::Index i = 0; i < set.size(); ++i)
      if (set(i) < 0 || set(i) >= mesh.n_nodes())
        fail("edge set '" + name + "' refers to node " + std::to_string(set(i)) +
             " outside the mesh");
}

}  // namespace iw
