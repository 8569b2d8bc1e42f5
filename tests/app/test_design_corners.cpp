// singular_corners and nodes_one_element_away (workflows/design.h) on hand-made meshes: the ends of a
// supported edge and a re-entrant corner are singular, free convex corners and nodes inside a
// supported edge are not; the nodes one element away are the nearest corner nodes of the
// elements around the node.
#include "workflows/design.h"

#include "tests/fem/test_meshes.h"

#include <gtest/gtest.h>

#include <algorithm>

namespace iw {
namespace {

int node_at(const FeMesh& mesh, double x, double y) {
  for (int n = 0; n < mesh.n_nodes(); ++n)
    if (std::abs(mesh.nodes(n, 0) - x) < 1e-12 && std::abs(mesh.nodes(n, 1) - y) < 1e-12) return n;
  ADD_FAILURE() << "no node at (" << x << ", " << y << ")";
  return -1;
}

std::vector<int> corner_nodes(const Scene& scene, const FeMesh& mesh) {
  std::vector<int> nodes;
  for (const SingularCorner& c : singular_corners(scene, mesh)) nodes.push_back(c.node);
  std::sort(nodes.begin(), nodes.end());
  return nodes;
}

Scene fixed_on(const std::string& set) {
  Scene scene;
  scene.supports.push_back({"", set, true, true});
  return scene;
}

TEST(SingularCorners, EndsOfTheSupportedBaseOnly) {
  for (int order : {1, 2}) {
    const FeMesh mesh = test::structured_rectangle(2.0, 1.0, 4, 2, order);
    const Scene scene = fixed_on("bottom");
    std::vector<int> want = {node_at(mesh, 0.0, 0.0), node_at(mesh, 2.0, 0.0)};
    std::sort(want.begin(), want.end());
    EXPECT_EQ(corner_nodes(scene, mesh), want) << "order " << order;
    const auto corners = singular_corners(scene, mesh);
    EXPECT_NE(corners.front().where.find("an end of the support on 'bottom'"), std::string::npos);
  }
}

TEST(SingularCorners, NoSupportNoCornerOnARectangle) {
  const FeMesh mesh = test::structured_rectangle(2.0, 1.0, 4, 2, 1);
  EXPECT_TRUE(singular_corners(Scene{}, mesh).empty());
}

TEST(SingularCorners, ReEntrantCornerOfAnLShape) {
  // 2 x 2 unit cells without the top-right one: the inner corner (1, 1) turns inward.
  FeMesh full = test::structured_rectangle(2.0, 2.0, 2, 2, 1);
  FeMesh mesh = full;
  std::vector<int> keep;
  for (int e = 0; e < full.n_elements(); ++e) {
    double cx = 0.0, cy = 0.0;
    for (int c = 0; c < 3; ++c) {
      cx += full.nodes(full.elements(e, c), 0) / 3.0;
      cy += full.nodes(full.elements(e, c), 1) / 3.0;
    }
    if (!(cx > 1.0 && cy > 1.0)) keep.push_back(e);
  }
  mesh.elements.resize(static_cast<Eigen::Index>(keep.size()), 3);
  for (std::size_t k = 0; k < keep.size(); ++k)
    mesh.elements.row(static_cast<Eigen::Index>(k)) = full.elements.row(keep[k]);
  mesh.node_sets.clear();
  mesh.edge_sets.clear();
  const std::vector<SingularCorner> corners = singular_corners(Scene{}, mesh);
  ASSERT_EQ(corners.size(), 1u);
  EXPECT_EQ(corners.front().node, node_at(mesh, 1.0, 1.0));
  EXPECT_EQ(corners.front().where, "a re-entrant corner");
}

TEST(SingularCorners, NodesOneElementAwayNearestFirst) {
  const FeMesh mesh = test::structured_rectangle(2.0, 1.0, 4, 2, 2);
  const Scene scene = fixed_on("bottom");
  const int corner = node_at(mesh, 0.0, 0.0);
  const std::vector<int> near = nodes_one_element_away(scene, mesh, corner);
  ASSERT_FALSE(near.empty());
  // Corner nodes of the elements around (0, 0), T6 mid-side nodes left out: (0.5, 0) and
  // (0, 0.5) at 0.5 m, then the diagonal (0.5, 0.5).
  EXPECT_EQ(near.front(), node_at(mesh, 0.5, 0.0));
  EXPECT_NE(std::find(near.begin(), near.end(), node_at(mesh, 0.0, 0.5)), near.end());
  for (int v : near) {
    EXPECT_NE(v, corner);
    EXPECT_NE(v, node_at(mesh, 0.25, 0.0)) << "a mid-side node is half an element away";
  }
}

}  // namespace
}  // namespace iw
