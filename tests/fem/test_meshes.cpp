// Structured test meshes (see test_meshes.h).
#include "tests/fem/test_meshes.h"

#include <cmath>
#include <map>
#include <set>
#include <utility>
#include <vector>

namespace iw::test {

FeMesh structured_rectangle(double length, double height, int nx, int ny, int order,
                            double distortion, double y0) {
  // Grid of (order * nx + 1) x (order * ny + 1) points; T3 uses every point, T6 puts corner
  // nodes on even grid indices and mid-edge nodes on the others.
  const int gx = order * nx + 1, gy = order * ny + 1;
  auto id = [&](int i, int j) { return j * gx + i; };
  FeMesh mesh;
  mesh.order = order;
  mesh.nodes.resize(gx * gy, 2);
  const double hx = length / (gx - 1), hy = height / (gy - 1);
  unsigned seed = 12345u;
  auto next = [&]() {
    seed = seed * 1103515245u + 12345u;
    return static_cast<double>((seed >> 8) & 0xffff) / 65535.0 - 0.5;
  };
  for (int j = 0; j < gy; ++j)
    for (int i = 0; i < gx; ++i) mesh.nodes.row(id(i, j)) << i * hx, y0 + j * hy;
  if (distortion > 0.0) {
    // Move corner-grid interior points only; T6 mid nodes are then put back at edge midpoints.
    for (int j = order; j < gy - 1; j += order)
      for (int i = order; i < gx - 1; i += order) {
        mesh.nodes(id(i, j), 0) += distortion * order * hx * next();
        mesh.nodes(id(i, j), 1) += distortion * order * hy * next();
      }
  }
  std::vector<std::array<int, 6>> elements;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const int i0 = order * i, j0 = order * j, s = order;
      const int a = id(i0, j0), b = id(i0 + s, j0), c = id(i0 + s, j0 + s), d = id(i0, j0 + s);
      if (order == 1) {
        elements.push_back({a, b, c, 0, 0, 0});
        elements.push_back({a, c, d, 0, 0, 0});
      } else {
        const int ab = id(i0 + 1, j0), bc = id(i0 + 2, j0 + 1), cd = id(i0 + 1, j0 + 2),
                  da = id(i0, j0 + 1), ac = id(i0 + 1, j0 + 1);
        elements.push_back({a, b, c, ab, bc, ac});
        elements.push_back({a, c, d, ac, cd, da});
      }
    }
  const int per = order == 1 ? 3 : 6;
  mesh.elements.resize(static_cast<Eigen::Index>(elements.size()), per);
  for (std::size_t e = 0; e < elements.size(); ++e)
    for (int k = 0; k < per; ++k) mesh.elements(static_cast<Eigen::Index>(e), k) = elements[e][k];
  if (order == 2) {
    for (const auto& el : elements) {
      mesh.nodes.row(el[3]) = 0.5 * (mesh.nodes.row(el[0]) + mesh.nodes.row(el[1]));
      mesh.nodes.row(el[4]) = 0.5 * (mesh.nodes.row(el[1]) + mesh.nodes.row(el[2]));
      mesh.nodes.row(el[5]) = 0.5 * (mesh.nodes.row(el[2]) + mesh.nodes.row(el[0]));
    }
  }
  // Edge sets along the four sides (a, b[, mid]) with the body on the left.
  auto side = [&](auto point, int n_cells) {
    Eigen::MatrixXi edges(n_cells, order == 1 ? 2 : 3);
    for (int k = 0; k < n_cells; ++k) {
      edges(k, 0) = point(order * k);
      edges(k, 1) = point(order * (k + 1));
      if (order == 2) edges(k, 2) = point(order * k + 1);
    }
    return edges;
  };
  mesh.edge_sets["bottom"] = side([&](int k) { return id(k, 0); }, nx);
  mesh.edge_sets["right"] = side([&](int k) { return id(gx - 1, k); }, ny);
  mesh.edge_sets["top"] = side([&](int k) { return id(gx - 1 - k, gy - 1); }, nx);
  mesh.edge_sets["left"] = side([&](int k) { return id(0, gy - 1 - k); }, ny);
  // Only nodes used by elements exist in a T6 grid? All grid points are used (corners, mids and
  // the diagonal mids), so no renumbering is needed.
  for (const auto& [name, edges] : mesh.edge_sets) {
    std::set<int> nodes(edges.data(), edges.data() + edges.size());
    mesh.node_sets[name] = std::vector<int>(nodes.begin(), nodes.end());
  }
  return mesh;
}

}  // namespace iw::test
