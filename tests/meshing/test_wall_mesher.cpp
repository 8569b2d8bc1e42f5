// Unit tests of meshing/wall_mesher: generated rectangles and trapezoidal walls (area,
// orientation, named sets, sizing, T6 mid nodes), .msh reading (hand-written files, order
// conversion, round trip through write_msh) and the InputErrors for bad input.
#include "meshing/wall_mesher.h"

#include "core/error.h"

#include <gmsh.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <set>
#include <string>
#include <thread>
#include <vector>

namespace iw {
namespace {

namespace fs = std::filesystem;

// Local geometry helpers, so that these tests do not depend on core/fem/mesh.cpp.
double signed_area(const FeMesh& m, int e) {
  const Eigen::Vector2d a = m.nodes.row(m.elements(e, 0)).transpose();
  const Eigen::Vector2d b = m.nodes.row(m.elements(e, 1)).transpose();
  const Eigen::Vector2d c = m.nodes.row(m.elements(e, 2)).transpose();
  return 0.5 * ((b.x() - a.x()) * (c.y() - a.y()) - (c.x() - a.x()) * (b.y() - a.y()));
}

double total_area(const FeMesh& m) {
  double sum = 0.0;
  for (int e = 0; e < m.n_elements(); ++e) sum += signed_area(m, e);
  return sum;
}

Eigen::Vector2d node(const FeMesh& m, int n) {
  return m.nodes.row(n).transpose();
}

fs::path temp_dir() {
  const fs::path dir = fs::path(IW_BINARY_DIR) / "test_tmp" / "meshing";
  fs::create_directories(dir);
  return dir;
}

std::string write_text(const std::string& name, const std::string& text) {
  const fs::path p = temp_dir() / name;
  std::ofstream(p) << text;
  return p.string();
}

GeometrySpec rectangle(double width, double height, double size, bool structured = false) {
  GeometrySpec g;
  g.type = GeometryType::rectangle;
  g.origin = Eigen::Vector2d(-1.5, 0.25);
  g.width = width;
  g.height = height;
  g.element_size = size;
  g.structured = structured;
  return g;
}

GeometrySpec trapezoid(VerticalFace vertical, double size) {
  GeometrySpec g;
  g.type = GeometryType::trapezoid;
  g.origin = Eigen::Vector2d(2.0, -0.5);
  g.height = 4.0;
  g.base_width = 2.0;
  g.top_width = 0.8;
  g.vertical = vertical;
  g.element_size = size;
  return g;
}

GeometrySpec msh_file(const std::string& file) {
  GeometrySpec g;
  g.type = GeometryType::msh_file;
  g.file = file;
  return g;
}

// Corners of the trapezoid variants of trapezoid(): bottom_left, bottom_right, top_right,
// top_left.
std::vector<Eigen::Vector2d> trapezoid_corners(VerticalFace v) {
  const double x0 = 2.0, y0 = -0.5, y1 = 3.5;
  double tl = x0;
  if (v == VerticalFace::back) tl = x0 + 2.0 - 0.8;
  if (v == VerticalFace::none) tl = x0 + 0.6;
  return {{x0, y0}, {x0 + 2.0, y0}, {tl + 0.8, y1}, {tl, y1}};
}

void expect_all_ccw(const FeMesh& m) {
  for (int e = 0; e < m.n_elements(); ++e) {
    ASSERT_GT(signed_area(m, e), 0.0) << "element " << e;
  }
}

void expect_mid_nodes_at_midpoints(const FeMesh& m) {
  ASSERT_EQ(m.order, 2);
  ASSERT_EQ(m.elements.cols(), 6);
  const int ends[3][2] = {{0, 1}, {1, 2}, {2, 0}};
  for (int e = 0; e < m.n_elements(); ++e) {
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector2d mid =
          0.5 * (node(m, m.elements(e, ends[k][0])) + node(m, m.elements(e, ends[k][1])));
      ASSERT_LT((node(m, m.elements(e, 3 + k)) - mid).norm(), 1e-12) << "element " << e;
    }
  }
}

void expect_single_node_at(const FeMesh& m, const std::string& set, const Eigen::Vector2d& p) {
  ASSERT_TRUE(m.node_sets.count(set)) << set;
  const auto& nodes = m.node_sets.at(set);
  ASSERT_EQ(nodes.size(), 1u) << set;
  EXPECT_LT((node(m, nodes[0]) - p).norm(), 1e-12) << set;
}

// Every node of edge set `set` lies on segment a-b, its edges cover the segment's length, each
// edge runs from a towards b (body on the left for a counter-clockwise outline), and the node
// set of the same name holds exactly the edges' nodes.
void expect_edge_set_on(const FeMesh& m, const std::string& set, const Eigen::Vector2d& a,
                        const Eigen::Vector2d& b) {
  ASSERT_TRUE(m.edge_sets.count(set)) << set;
  const Eigen::MatrixXi& edges = m.edge_sets.at(set);
  ASSERT_EQ(edges.cols(), m.order == 1 ? 2 : 3) << set;
  ASSERT_GT(edges.rows(), 0) << set;
  const Eigen::Vector2d dir = (b - a).normalized();
  double length = 0.0;
  std::set<int> nodes;
  for (Eigen::Index r = 0; r < edges.rows(); ++r) {
    for (Eigen::Index c = 0; c < edges.cols(); ++c) {
      const Eigen::Vector2d d = node(m, edges(r, c)) - a;
      EXPECT_LT(std::abs(d.x() * dir.y() - d.y() * dir.x()), 1e-12) << set << " edge " << r;
      EXPECT_GE(d.dot(dir), -1e-12) << set;
      EXPECT_LE(d.dot(dir), (b - a).norm() + 1e-12) << set;
      nodes.insert(edges(r, c));
    }
    const Eigen::Vector2d step = node(m, edges(r, 1)) - node(m, edges(r, 0));
    EXPECT_GT(step.dot(dir), 0.0) << set << " edge " << r << " runs backwards";
    length += step.norm();
  }
  EXPECT_NEAR(length, (b - a).norm(), 1e-12 * (b - a).norm()) << set;
  ASSERT_TRUE(m.node_sets.count(set)) << set;
  EXPECT_EQ(m.node_sets.at(set), std::vector<int>(nodes.begin(), nodes.end())) << set;
}

void expect_error_mentions(const std::function<void()>& f, const std::vector<std::string>& words) {
  try {
    f();
    ADD_FAILURE() << "no InputError";
  } catch (const InputError& e) {
    const std::string what = e.what();
    for (const auto& w : words) EXPECT_NE(what.find(w), std::string::npos) << what;
  } catch (const std::exception& e) {
    ADD_FAILURE() << "wrong exception type: " << e.what();
  }
}

// ---------------------------------------------------------------------------------------------
// Rectangle

TEST(RectangleMesh, AreaAndOrientationForBothOrdersAndArrangements) {
  for (const bool structured : {false, true}) {
    for (const int order : {1, 2}) {
      const FeMesh m = mesh_body(rectangle(3.0, 0.7, 0.1, structured), order, "");
      SCOPED_TRACE("structured " + std::to_string(structured) + " order " + std::to_string(order));
      EXPECT_EQ(m.order, order);
      EXPECT_EQ(m.elements.cols(), order == 1 ? 3 : 6);
      EXPECT_NEAR(total_area(m), 3.0 * 0.7, 1e-12 * 2.1);
      expect_all_ccw(m);
      // Compact numbering: every node is used by an element.
      std::vector<char> used(static_cast<std::size_t>(m.n_nodes()), 0);
      for (Eigen::Index i = 0; i < m.elements.size(); ++i) {
        used[static_cast<std::size_t>(m.elements.data()[i])] = 1;
      }
      EXPECT_EQ(std::count(used.begin(), used.end(), 0), 0);
    }
  }
}

TEST(RectangleMesh, NamedNodesSitAtCornersAndMidpoints) {
  for (const bool structured : {false, true}) {
    const FeMesh m = mesh_body(rectangle(3.0, 0.7, 0.2, structured), 1, "");
    const double x0 = -1.5, y0 = 0.25, x1 = 1.5, y1 = 0.95;
    expect_single_node_at(m, "bottom_left", {x0, y0});
    expect_single_node_at(m, "bottom_right", {x1, y0});
    expect_single_node_at(m, "top_left", {x0, y1});
    expect_single_node_at(m, "top_right", {x1, y1});
    expect_single_node_at(m, "bottom_mid", {0.0, y0});
    expect_single_node_at(m, "top_mid", {0.0, y1});
    expect_single_node_at(m, "left_mid", {x0, 0.5 * (y0 + y1)});
    expect_single_node_at(m, "right_mid", {x1, 0.5 * (y0 + y1)});
  }
}

TEST(RectangleMesh, EdgeSetsLieOnTheirSidesBodyOnTheLeft) {
  for (const int order : {1, 2}) {
    const FeMesh m = mesh_body(rectangle(3.0, 0.7, 0.15), order, "");
    const Eigen::Vector2d bl(-1.5, 0.25), br(1.5, 0.25), tr(1.5, 0.95), tl(-1.5, 0.95);
    expect_edge_set_on(m, "bottom", bl, br);
    expect_edge_set_on(m, "right", br, tr);
    expect_edge_set_on(m, "top", tr, tl);
    expect_edge_set_on(m, "left", tl, bl);
    EXPECT_EQ(m.edge_sets.size(), 4u);
    EXPECT_EQ(m.node_sets.size(), 12u);
  }
}

TEST(RectangleMesh, StructuredHasTwoTrianglesPerGridCell) {
  // 2.0 / 0.25 = 8 and 1.0 / 0.25 = 4 divisions.
  const FeMesh m = mesh_body(rectangle(2.0, 1.0, 0.25, true), 1, "");
  EXPECT_EQ(m.n_elements(), 2 * 8 * 4);
  EXPECT_EQ(m.n_nodes(), 9 * 5);
  // Nodes on the regular grid.
  for (int n = 0; n < m.n_nodes(); ++n) {
    const double i = (m.nodes(n, 0) + 1.5) / 0.25, j = (m.nodes(n, 1) - 0.25) / 0.25;
    EXPECT_NEAR(i, std::round(i), 1e-9);
    EXPECT_NEAR(j, std::round(j), 1e-9);
  }
  // Every triangle is half a grid cell.
  for (int e = 0; e < m.n_elements(); ++e) EXPECT_NEAR(signed_area(m, e), 0.5 * 0.0625, 1e-12);
}

TEST(RectangleMesh, StructuredDivisionsRoundUpToEven) {
  // 1.5 / 0.5 = 3 -> 4; 0.5 / 0.5 = 1 -> 2: the middle nodes must exist.
  const FeMesh m = mesh_body(rectangle(1.5, 0.5, 0.5, true), 2, "");
  EXPECT_EQ(m.n_elements(), 2 * 4 * 2);
  expect_single_node_at(m, "right_mid", {0.0, 0.5});
  expect_mid_nodes_at_midpoints(m);
}

TEST(RectangleMesh, ElementCountWithinTenPercent) {
  for (const bool structured : {false, true}) {
    for (const int target : {30, 120, 500, 2000}) {
      GeometrySpec g = rectangle(3.0, 0.7, 0.0, structured);
      g.element_count = target;
      const FeMesh m = mesh_body(g, 1, "");
      EXPECT_LE(std::abs(m.n_elements() - target), 0.1 * target)
          << "structured " << structured << " target " << target << " got " << m.n_elements();
      EXPECT_NEAR(total_area(m), 2.1, 1e-12 * 2.1);
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Trapezoid wall

TEST(TrapezoidMesh, AreaOrientationAndCornersForEachVariant) {
  for (const VerticalFace v : {VerticalFace::back, VerticalFace::impact, VerticalFace::none}) {
    for (const int order : {1, 2}) {
      SCOPED_TRACE("variant " + std::to_string(static_cast<int>(v)) + " order " +
                   std::to_string(order));
      const FeMesh m = mesh_body(trapezoid(v, 0.2), order, "");
      const double area = 0.5 * (2.0 + 0.8) * 4.0;
      EXPECT_NEAR(total_area(m), area, 1e-12 * area);
      expect_all_ccw(m);
      const auto c = trapezoid_corners(v);
      expect_single_node_at(m, "bottom_left", c[0]);
      expect_single_node_at(m, "bottom_right", c[1]);
      expect_single_node_at(m, "top_right", c[2]);
      expect_single_node_at(m, "top_left", c[3]);
      expect_edge_set_on(m, "base", c[0], c[1]);
      expect_edge_set_on(m, "back_face", c[1], c[2]);
      expect_edge_set_on(m, "top", c[2], c[3]);
      expect_edge_set_on(m, "impact_face", c[3], c[0]);
      if (order == 2) expect_mid_nodes_at_midpoints(m);
    }
  }
}

TEST(TrapezoidMesh, VerticalFaceIsVertical) {
  const FeMesh back = mesh_body(trapezoid(VerticalFace::back, 0.5), 1, "");
  for (const int n : back.node_sets.at("back_face")) EXPECT_NEAR(back.nodes(n, 0), 4.0, 1e-12);
  const FeMesh impact = mesh_body(trapezoid(VerticalFace::impact, 0.5), 1, "");
  for (const int n : impact.node_sets.at("impact_face")) {
    EXPECT_NEAR(impact.nodes(n, 0), 2.0, 1e-12);
  }
}

TEST(TrapezoidMesh, ElementCount240WithinTenPercent) {
  for (const VerticalFace v : {VerticalFace::back, VerticalFace::impact, VerticalFace::none}) {
    GeometrySpec g = trapezoid(v, 0.0);
    g.element_count = 240;
    for (const int order : {1, 2}) {
      const FeMesh m = mesh_body(g, order, "");
      EXPECT_LE(std::abs(m.n_elements() - 240), 24) << "got " << m.n_elements();
    }
  }
}

TEST(TrapezoidMesh, TopAsWideAsBaseIsARectangle) {
  GeometrySpec g = trapezoid(VerticalFace::none, 0.25);
  g.top_width = g.base_width;
  const FeMesh m = mesh_body(g, 1, "");
  EXPECT_NEAR(total_area(m), 8.0, 1e-12 * 8.0);
}

// ---------------------------------------------------------------------------------------------
// .msh files

// Two triangles on the unit square with sparse node tags, the second triangle clockwise, an
// unnamed physical curve (tag 7) whose line runs against the boundary's counter-clockwise sense,
// and a named physical point. With `orphan`, node 50 is used by no element.
std::string two_triangles(bool orphan) {
  return std::string(R"($MeshFormat
4.1 0 8
$EndMeshFormat
$PhysicalNames
1
0 5 "tip"
$EndPhysicalNames
$Entities
1 1 1 0
3 1 1 0 1 5
1 0 0 0 1 0 0 1 7 0
1 0 0 0 1 1 0 0 0
$EndEntities
$Nodes
)") + (orphan ? "1 5 10 50\n2 1 0 5\n" : "1 4 10 40\n2 1 0 4\n") +
         "10\n20\n30\n40\n" + (orphan ? "50\n" : "") + "0 0 0\n1 0 0\n1 1 0\n0 1 0\n" +
         (orphan ? "5 5 0\n" : "") + R"($EndNodes
$Elements
3 4 1 4
0 3 15 1
1 30
1 1 1 1
2 20 10
2 1 2 2
3 10 20 30
4 10 40 30
$EndElements
)";
}

TEST(MshFile, ReadsHandWrittenFile) {
  const std::string path = write_text("two_triangles.msh", two_triangles(true));
  const FeMesh m = mesh_body(msh_file(path), 1, "");
  ASSERT_EQ(m.n_nodes(), 4);  // node 50 is used by no element
  ASSERT_EQ(m.n_elements(), 2);
  EXPECT_EQ(node(m, 2), Eigen::Vector2d(1.0, 1.0));  // tags 10..40 -> 0..3 in order
  expect_all_ccw(m);
  EXPECT_NEAR(total_area(m), 1.0, 1e-15);
  expect_single_node_at(m, "tip", {1.0, 1.0});
  ASSERT_TRUE(m.edge_sets.count("group_7"));
  EXPECT_EQ(m.elements.row(1), Eigen::RowVector3i(0, 2, 3));  // was 10 40 30, clockwise
  ASSERT_EQ(m.edge_sets.at("group_7").rows(), 1);
  EXPECT_EQ(m.edge_sets.at("group_7").row(0), Eigen::RowVector2i(0, 1));  // body on the left
  EXPECT_EQ(m.node_sets.at("group_7"), (std::vector<int>{0, 1}));
}

TEST(MshFile, ConvertsT3FileToT6) {
  // No orphan node here: Gmsh 4.8's setOrder leaks nodes used by no element (LeakSanitizer).
  const std::string path = write_text("two_triangles_t6.msh", two_triangles(false));
  const FeMesh m = mesh_body(msh_file(path), 2, "");
  ASSERT_EQ(m.n_elements(), 2);
  EXPECT_EQ(m.n_nodes(), 9);
  expect_all_ccw(m);
  expect_mid_nodes_at_midpoints(m);
  const Eigen::MatrixXi& edge = m.edge_sets.at("group_7");
  ASSERT_EQ(edge.cols(), 3);
  EXPECT_EQ(node(m, edge(0, 2)), Eigen::Vector2d(0.5, 0.0));
  EXPECT_EQ(m.node_sets.at("group_7").size(), 3u);
  expect_single_node_at(m, "tip", {1.0, 1.0});  // setOrder renumbers, the set follows
}

TEST(MshFile, RelativePathIsResolvedAgainstBaseDir) {
  write_text("relative.msh", two_triangles(false));
  const FeMesh m = mesh_body(msh_file("relative.msh"), 1, temp_dir().string());
  EXPECT_EQ(m.n_elements(), 2);
}

void expect_same_mesh(const FeMesh& a, const FeMesh& b) {
  ASSERT_EQ(a.order, b.order);
  ASSERT_EQ(a.n_nodes(), b.n_nodes());
  ASSERT_EQ(a.n_elements(), b.n_elements());
  // Gmsh writes coordinates with 16 significant digits: equal to round-off.
  EXPECT_LE((a.nodes - b.nodes).cwiseAbs().maxCoeff(),
            1e-15 * (1.0 + a.nodes.cwiseAbs().maxCoeff()));
  EXPECT_EQ(a.elements, b.elements);
  EXPECT_EQ(a.node_sets, b.node_sets);
  ASSERT_EQ(a.edge_sets.size(), b.edge_sets.size());
  for (const auto& [name, edges] : a.edge_sets) {
    ASSERT_TRUE(b.edge_sets.count(name)) << name;
    EXPECT_EQ(edges, b.edge_sets.at(name)) << name;
  }
}

TEST(MshFile, RoundTripThroughWriteMsh) {
  for (const int order : {1, 2}) {
    for (const bool rect : {true, false}) {
      FeMesh m = rect ? mesh_body(rectangle(3.0, 0.7, 0.2), order, "")
                      : mesh_body(trapezoid(VerticalFace::none, 0.4), order, "");
      // A node set that no edge set explains, sharing a node with a corner set.
      m.node_sets["probes"] = {0, 3, m.n_nodes() - 1};
      const std::string path =
          (temp_dir() / ("round_trip_" + std::to_string(order) + (rect ? "r" : "t") + ".msh"))
              .string();
      write_msh(m, path);
      std::ifstream in(path);
      std::string first, version;
      in >> first >> version;
      EXPECT_EQ(first, "$MeshFormat");
      EXPECT_EQ(version, "4.1");
      const FeMesh back = mesh_body(msh_file(path), order, "");
      SCOPED_TRACE("order " + std::to_string(order) + (rect ? " rectangle" : " trapezoid"));
      expect_same_mesh(m, back);
    }
  }
}

TEST(MshFile, ReadsBinaryMsh) {
  const FeMesh m = mesh_body(trapezoid(VerticalFace::back, 0.4), 2, "");
  const std::string ascii = (temp_dir() / "binary_source.msh").string();
  const std::string binary = (temp_dir() / "binary.msh").string();
  write_msh(m, ascii);
  // Re-save it as binary .msh 4.1 with Gmsh itself (the test's only direct Gmsh use).
  gmsh::initialize(0, nullptr, false);
  gmsh::option::setNumber("General.Terminal", 0);
  gmsh::open(ascii);
  gmsh::option::setNumber("Mesh.MshFileVersion", 4.1);
  gmsh::option::setNumber("Mesh.Binary", 1);
  gmsh::option::setNumber("Mesh.SaveAll", 1);
  gmsh::write(binary);
  gmsh::finalize();
  std::ifstream in(binary, std::ios::binary);
  std::string first, version, binary_flag;
  in >> first >> version >> binary_flag;
  ASSERT_EQ(binary_flag, "1");
  expect_same_mesh(m, mesh_body(msh_file(binary), 2, ""));
}

TEST(MshFile, T6FileReadAsT3DropsMidNodes) {
  const FeMesh t6 = mesh_body(rectangle(1.0, 1.0, 0.25), 2, "");
  const std::string path = (temp_dir() / "t6_to_t3.msh").string();
  write_msh(t6, path);
  const FeMesh t3 = mesh_body(msh_file(path), 1, "");
  const FeMesh direct = mesh_body(rectangle(1.0, 1.0, 0.25), 1, "");
  EXPECT_EQ(t3.n_elements(), t6.n_elements());
  EXPECT_EQ(t3.n_nodes(), direct.n_nodes());
  EXPECT_NEAR(total_area(t3), 1.0, 1e-12);
  expect_edge_set_on(t3, "bottom", {-1.5, 0.25}, {-0.5, 0.25});
}

// ---------------------------------------------------------------------------------------------
// Errors

TEST(MeshErrors, MissingFileNamesTheFile) {
  expect_error_mentions([] { mesh_body(msh_file("no_such_wall.msh"), 1, "/nonexistent/dir"); },
                        {"no_such_wall.msh", "not found"});
}

TEST(MeshErrors, GarbageFileNamesTheFile) {
  const std::string path = write_text("garbage.msh", "this is not a mesh\nat all\n");
  expect_error_mentions([&] { mesh_body(msh_file(path), 1, ""); }, {"garbage.msh"});
}

TEST(MeshErrors, CorruptMshBodyNamesTheFile) {
  // A valid header, then a node section cut short and a nonsense element section.
  const std::string path = write_text("truncated.msh",
                                      "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Nodes\n1 3 1 3\n"
                                      "2 1 0 3\n1\n2\n");
  expect_error_mentions([&] { mesh_body(msh_file(path), 1, ""); }, {"truncated.msh"});
  const std::string junk = write_text("junk_body.msh",
                                      "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Elements\n"
                                      "x y z\n\x01\x02\x03\n$EndElements\n");
  expect_error_mentions([&] { mesh_body(msh_file(junk), 1, ""); }, {"junk_body.msh"});
}

TEST(MeshErrors, QuadMeshIsRejectedWithItsType) {
  const std::string path = write_text("quad.msh", R"($MeshFormat
4.1 0 8
$EndMeshFormat
$Entities
0 0 1 0
1 0 0 0 1 1 0 0 0
$EndEntities
$Nodes
1 4 1 4
2 1 0 4
1
2
3
4
0 0 0
1 0 0
1 1 0
0 1 0
$EndNodes
$Elements
1 1 1 1
2 1 3 1
1 1 2 3 4
$EndElements
)");
  expect_error_mentions([&] { mesh_body(msh_file(path), 1, ""); },
                        {"quad.msh", "element type 3", "triangles"});
}

TEST(MeshErrors, FileWithoutTrianglesIsRejected) {
  const std::string path = write_text("lines_only.msh", R"($MeshFormat
4.1 0 8
$EndMeshFormat
$Entities
0 1 0 0
1 0 0 0 1 0 0 0 0
$EndEntities
$Nodes
1 2 1 2
1 1 0 2
1
2
0 0 0
1 0 0
$EndNodes
$Elements
1 1 1 1
1 1 1 1
1 1 2
$EndElements
)");
  expect_error_mentions([&] { mesh_body(msh_file(path), 1, ""); },
                        {"lines_only.msh", "no triangles"});
}

TEST(MeshErrors, DegenerateTriangleInFileIsRejected) {
  const std::string path = write_text("degenerate.msh", R"($MeshFormat
4.1 0 8
$EndMeshFormat
$Entities
0 0 1 0
1 0 0 0 2 1 0 0 0
$EndEntities
$Nodes
1 4 1 4
2 1 0 4
1
2
3
4
0 0 0
1 0 0
2 0 0
1 1 0
$EndNodes
$Elements
1 2 1 2
2 1 2 2
1 1 2 4
2 1 2 3
$EndElements
)");
  expect_error_mentions([&] { mesh_body(msh_file(path), 1, ""); }, {"degenerate.msh"});
}

TEST(MeshErrors, TopWiderThanBaseNamesTheKey) {
  GeometrySpec g = trapezoid(VerticalFace::back, 0.2);
  g.top_width = 2.5;
  expect_error_mentions([&] { mesh_body(g, 1, ""); }, {"top_width", "base_width"});
}

TEST(MeshErrors, BadGeneratedGeometryNamesTheKey) {
  GeometrySpec g = rectangle(0.0, 1.0, 0.1);
  expect_error_mentions([&] { mesh_body(g, 1, ""); }, {"width"});
  g = trapezoid(VerticalFace::none, 0.2);
  g.height = -1.0;
  expect_error_mentions([&] { mesh_body(g, 1, ""); }, {"height"});
  g = trapezoid(VerticalFace::none, 0.2);
  g.top_width = 0.0;
  expect_error_mentions([&] { mesh_body(g, 1, ""); }, {"top_width"});
  g = rectangle(1.0, 1.0, 0.1);
  g.element_count = 10;
  expect_error_mentions([&] { mesh_body(g, 1, ""); }, {"element_size", "element_count"});
  g = rectangle(1.0, 1.0, 0.0);
  expect_error_mentions([&] { mesh_body(g, 1, ""); }, {"element_size", "element_count"});
  g = rectangle(1000.0, 10.0, 1e-3);
  expect_error_mentions([&] { mesh_body(g, 1, ""); }, {"element_size", "limit"});
  expect_error_mentions([] { mesh_body(rectangle(1.0, 1.0, 0.1), 3, ""); }, {"order"});
}

// ---------------------------------------------------------------------------------------------
// Gmsh housekeeping

TEST(GmshSession, PrintsNothing) {
  const std::string garbage = write_text("garbage_quiet.msh", "$MeshFormat\nnonsense\n");
  testing::internal::CaptureStdout();
  testing::internal::CaptureStderr();
  mesh_body(trapezoid(VerticalFace::none, 0.3), 2, "");
  EXPECT_THROW(mesh_body(msh_file(garbage), 1, ""), InputError);
  const std::string out = testing::internal::GetCapturedStdout();
  const std::string err = testing::internal::GetCapturedStderr();
  EXPECT_EQ(out, "");
  EXPECT_EQ(err, "");
}

TEST(GmshSession, ConcurrentCallsAreSerialized) {
  std::vector<int> counts(4, 0);
  std::vector<std::thread> threads;
  for (int i = 0; i < 4; ++i) {
    threads.emplace_back([&counts, i] {
      counts[static_cast<std::size_t>(i)] =
          mesh_body(rectangle(2.0, 1.0, 0.25, true), 1 + i % 2, "").n_elements();
    });
  }
  for (auto& t : threads) t.join();
  for (const int c : counts) EXPECT_EQ(c, 64);
}

TEST(GmshSession, UsableAgainAfterAnError) {
  EXPECT_THROW(mesh_body(msh_file(write_text("again.msh", "garbage\n")), 1, ""), InputError);
  EXPECT_EQ(mesh_body(rectangle(2.0, 1.0, 0.25, true), 1, "").n_elements(), 64);
}

}  // namespace
}  // namespace iw
