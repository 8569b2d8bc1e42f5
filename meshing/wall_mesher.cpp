// mesh_body and write_msh: generated rectangles and trapezoidal walls meshed with Gmsh's
// built-in kernel, .msh files read through Gmsh, and FeMesh written back as .msh v4.1 ASCII.
#include "meshing/wall_mesher.h"

#include "core/error.h"
#include "meshing/gmsh_extract.h"
#include "meshing/gmsh_session.h"
#include "meshing/msh_reader.h"

#include <gmsh.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <stdexcept>
#include <utility>
#include <vector>

namespace iw {

namespace {

// Larger meshes are almost surely a unit mistake (mm for m) and would take minutes to hours.
constexpr double kMaxElements = 2.0e6;
// Area of an equilateral triangle of unit side: the first guess of elements per h^2.
constexpr double kEquilateralArea = 0.43301270189221932;
constexpr double kCountTolerance = 0.10;
constexpr int kMaxCountTries = 8;

std::string fmt(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

void require_positive(double value, const std::string& key) {
  if (!std::isfinite(value) || value <= 0.0) {
    throw InputError("geometry." + key + ": must be > 0 (got " + fmt(value) + ", unit m)");
  }
}

// The boundary of a generated body: points counter-clockwise, segment i joins point i to i+1
// (cyclically), named point and segment groups, and the four transfinite corners.
struct Outline {
  std::string what;  // "rectangle" or "trapezoid", for messages
  std::vector<Eigen::Vector2d> points;
  std::vector<std::pair<std::string, int>> named_points;
  std::vector<std::pair<std::string, std::vector<int>>> named_segments;
  std::vector<int> corners;
  double area = 0.0;
};

Outline rectangle_outline(const GeometrySpec& g) {
  require_positive(g.width, "width");
  require_positive(g.height, "height");
  const double x0 = g.origin.x(), y0 = g.origin.y();
  const double x1 = x0 + g.width, y1 = y0 + g.height;
  const double xm = x0 + 0.5 * g.width, ym = y0 + 0.5 * g.height;
  Outline o;
  o.what = "rectangle";
  // A point at every side's middle so that the *_mid node sets exist exactly.
  o.points = {{x0, y0}, {xm, y0}, {x1, y0}, {x1, ym}, {x1, y1}, {xm, y1}, {x0, y1}, {x0, ym}};
  o.named_points = {{"bottom_left", 0}, {"bottom_mid", 1}, {"bottom_right", 2}, {"right_mid", 3},
                    {"top_right", 4},   {"top_mid", 5},    {"top_left", 6},     {"left_mid", 7}};
  o.named_segments = {{"bottom", {0, 1}}, {"right", {2, 3}}, {"top", {4, 5}}, {"left", {6, 7}}};
  o.corners = {0, 2, 4, 6};
  o.area = g.width * g.height;
  return o;
}

Outline trapezoid_outline(const GeometrySpec& g) {
  require_positive(g.height, "height");
  require_positive(g.base_width, "base_width");
  require_positive(g.top_width, "top_width");
  if (g.top_width > g.base_width) {
    throw InputError("geometry.top_width: must be <= geometry.base_width (got " + fmt(g.top_width) +
                     " > " + fmt(g.base_width) + ", unit m)");
  }
  const double x0 = g.origin.x(), y0 = g.origin.y();
  const double y1 = y0 + g.height;
  double top_left = x0;
  switch (g.vertical) {
    case VerticalFace::back:
      top_left = x0 + g.base_width - g.top_width;
      break;
    case VerticalFace::impact:
      top_left = x0;
      break;
    case VerticalFace::none:
      top_left = x0 + 0.5 * (g.base_width - g.top_width);
      break;
  }
  Outline o;
  o.what = "trapezoid";
  o.points = {{x0, y0}, {x0 + g.base_width, y0}, {top_left + g.top_width, y1}, {top_left, y1}};
  o.named_points = {{"bottom_left", 0}, {"bottom_right", 1}, {"top_right", 2}, {"top_left", 3}};
  o.named_segments = {{"base", {0}}, {"back_face", {1}}, {"top", {2}}, {"impact_face", {3}}};
  o.corners = {0, 1, 2, 3};
  o.area = 0.5 * (g.base_width + g.top_width) * g.height;
  return o;
}

void check_sizing(const GeometrySpec& g, double area) {
  const bool by_size = g.element_size > 0.0;
  const bool by_count = g.element_count > 0;
  if (g.element_size < 0.0 || !std::isfinite(g.element_size)) {
    throw InputError("geometry.element_size: must be > 0 (got " + fmt(g.element_size) +
                     ", unit m)");
  }
  if (g.element_count < 0) {
    throw InputError("geometry.element_count: must be > 0 (got " + std::to_string(g.element_count) +
                     ")");
  }
  if (by_size == by_count) {
    throw InputError("geometry: give exactly one of element_size and element_count (both are " +
                     std::string(by_size ? "set" : "missing") + ")");
  }
  const double estimate =
      by_size ? area / (kEquilateralArea * g.element_size * g.element_size) : g.element_count;
  if (estimate > kMaxElements) {
    throw InputError(std::string(by_size ? "geometry.element_size" : "geometry.element_count") +
                     ": gives about " + fmt(estimate) + " elements, more than the limit of " +
                     fmt(kMaxElements) + " (check the units: sizes are in m)");
  }
}

// Geometry of the current model: returns the tag of the surface and of every point/segment.
struct GmshOutline {
  std::vector<int> point_tags;
  std::vector<int> curve_tags;
  int surface = 0;
};

GmshOutline build_geometry(const Outline& o) {
  GmshOutline t;
  for (const Eigen::Vector2d& p : o.points) {
    t.point_tags.push_back(gmsh::model::geo::addPoint(p.x(), p.y(), 0.0));
  }
  const std::size_t n = o.points.size();
  for (std::size_t i = 0; i < n; ++i) {
    t.curve_tags.push_back(gmsh::model::geo::addLine(t.point_tags[i], t.point_tags[(i + 1) % n]));
  }
  const int loop = gmsh::model::geo::addCurveLoop(t.curve_tags);
  t.surface = gmsh::model::geo::addPlaneSurface({loop});
  gmsh::model::geo::synchronize();
  for (const auto& [name, index] : o.named_points) {
    const int group =
        gmsh::model::addPhysicalGroup(0, {t.point_tags[static_cast<std::size_t>(index)]});
    gmsh::model::setPhysicalName(0, group, name);
  }
  for (const auto& [name, segments] : o.named_segments) {
    std::vector<int> curves;
    for (const int s : segments) curves.push_back(t.curve_tags[static_cast<std::size_t>(s)]);
    const int group = gmsh::model::addPhysicalGroup(1, curves);
    gmsh::model::setPhysicalName(1, group, name);
  }
  return t;
}

std::size_t triangle_count() {
  std::vector<std::size_t> tags, nodes;
  gmsh::model::mesh::getElementsByType(2, tags, nodes);
  return tags.size();
}

// Unstructured mesh of target edge length h; returns the number of triangles.
std::size_t generate_unstructured(double h) {
  gmsh::model::mesh::clear();
  gmsh::option::setNumber("Mesh.MeshSizeMin", h);
  gmsh::option::setNumber("Mesh.MeshSizeMax", h);
  gmsh::model::mesh::generate(2);
  return triangle_count();
}

// Even division counts (nx, ny) of a structured rectangle: each side has a middle node.
int even_divisions(double length, double h) {
  int n = std::max(1, static_cast<int>(std::lround(length / h)));
  if (n % 2 != 0) ++n;
  return n;
}

std::pair<int, int> structured_divisions(const GeometrySpec& g) {
  if (g.element_size > 0.0) {
    return {even_divisions(g.width, g.element_size), even_divisions(g.height, g.element_size)};
  }
  // 2 nx ny triangles with nx, ny even. Among the grids within the tolerance of the target take
  // the one with the squarest cells (better elements); when none is, the closest count.
  const double target = g.element_count;
  std::pair<int, int> best{2, 2};
  bool best_within = false;
  double best_score = std::numeric_limits<double>::infinity();
  for (int nx = 2; 2.0 * nx * 2 <= 2.0 * target || nx == 2; nx += 2) {
    for (int ny = 2; 2.0 * nx * ny <= 2.0 * target || ny == 2; ny += 2) {
      const double count = 2.0 * nx * ny;
      const double miss = std::abs(count - target) / target;
      // Half the tolerance leaves room to prefer square cells without ending near the limit.
      const bool within = miss <= 0.5 * kCountTolerance;
      const double aspect = std::abs(std::log((g.width / nx) / (g.height / ny)));
      const double score = within ? aspect : miss;
      if ((within && !best_within) || (within == best_within && score < best_score)) {
        best = {nx, ny};
        best_within = within;
        best_score = score;
      }
    }
  }
  return best;
}

void generate_structured(const GmshOutline& t, int nx, int ny) {
  // Segments 0, 1, 4, 5 are horizontal halves, 2, 3, 6, 7 vertical halves (rectangle_outline).
  for (std::size_t i = 0; i < t.curve_tags.size(); ++i) {
    const bool horizontal = i == 0 || i == 1 || i == 4 || i == 5;
    gmsh::model::mesh::setTransfiniteCurve(t.curve_tags[i], (horizontal ? nx : ny) / 2 + 1);
  }
  gmsh::model::mesh::setTransfiniteSurface(
      t.surface, "AlternateRight",
      {t.point_tags[0], t.point_tags[2], t.point_tags[4], t.point_tags[6]});
  gmsh::model::mesh::generate(2);
}

void generate_to_count(const Outline& o, int target) {
  double h = std::sqrt(o.area / (kEquilateralArea * target));
  double best_h = h;
  double best_error = std::numeric_limits<double>::infinity();
  double last_h = h;
  // The count is a step function of h (boundary nodes come in whole numbers), so the rescaling
  // can jump back and forth over the target: keep a bracket and bisect when it does.
  double h_too_many = 0.0;
  double h_too_few = std::numeric_limits<double>::infinity();
  for (int attempt = 0; attempt < kMaxCountTries; ++attempt) {
    const auto count = static_cast<double>(generate_unstructured(h));
    last_h = h;
    const double error = std::abs(count - target) / target;
    if (error < best_error) {
      best_error = error;
      best_h = h;
    }
    if (error <= kCountTolerance) return;
    if (count > target) {
      h_too_many = std::max(h_too_many, h);
    } else {
      h_too_few = std::min(h_too_few, h);
    }
    // count ~ area / h^2: rescale h by the square root of the miss.
    h *= std::sqrt(std::max(count, 1.0) / target);
    if (h_too_many > 0.0 && std::isfinite(h_too_few) && !(h > h_too_many && h < h_too_few)) {
      h = std::sqrt(h_too_many * h_too_few);
    }
  }
  // Not within the tolerance (a small target that falls in a step): keep the closest mesh.
  if (best_h != last_h) generate_unstructured(best_h);
}

FeMesh mesh_generated(const GeometrySpec& g, int order) {
  const Outline o = g.type == GeometryType::rectangle ? rectangle_outline(g) : trapezoid_outline(g);
  check_sizing(g, o.area);
  const std::string source = "generated " + o.what;
  FeMesh mesh = with_gmsh(source, [&] {
    gmsh::model::add("iw_body");
    const GmshOutline t = build_geometry(o);
    gmsh::option::setNumber("Mesh.Algorithm", 6);  // Frontal-Delaunay
    // Mid nodes on the straight chord: the sides are straight, and interior ones must be too.
    gmsh::option::setNumber("Mesh.SecondOrderLinear", 1);
    if (g.type == GeometryType::rectangle && g.structured) {
      const auto [nx, ny] = structured_divisions(g);
      generate_structured(t, nx, ny);
    } else if (g.element_size > 0.0) {
      generate_unstructured(g.element_size);
    } else {
      generate_to_count(o, g.element_count);
    }
    if (order == 2) gmsh::model::mesh::setOrder(2);
    return extract_fe_mesh(order, source);
  });
  check_mesh(mesh, source);
  return mesh;
}

std::filesystem::path resolve(const std::string& file, const std::string& base_dir) {
  std::filesystem::path p(file);
  if (p.is_relative() && !base_dir.empty()) p = std::filesystem::path(base_dir) / p;
  return p.lexically_normal();
}

// The whole file, for parse_msh; a mesh beyond this size is not a 2D wall.
constexpr std::uintmax_t kMaxMshBytes = std::uintmax_t{1} << 30;

std::string read_msh_bytes(const std::string& path) {
  std::error_code ec;
  const std::uintmax_t size = std::filesystem::file_size(path, ec);
  if (!ec && size > kMaxMshBytes) throw InputError(path + ": the mesh file is larger than 1 GiB");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open the mesh file for reading");
  std::ostringstream bytes;
  bytes << in.rdbuf();
  if (in.bad()) throw InputError(path + ": cannot read the mesh file");
  return bytes.str();
}

FeMesh mesh_file(const GeometrySpec& g, int order, const std::string& base_dir) {
  if (g.file.empty()) throw InputError("geometry.file: missing (the .msh file to read)");
  const std::string path = resolve(g.file, base_dir).string();
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (ec || !std::filesystem::exists(status)) {
    throw InputError(path + ": mesh file not found (geometry.file = '" + g.file + "')");
  }
  if (!std::filesystem::is_regular_file(status)) {
    throw InputError(path + ": not a regular file (geometry.file = '" + g.file + "')");
  }
  // Parsed here, not by gmsh::open: Gmsh's reader crashes on malformed files, and it would even
  // run a .geo script found in a ".msh" file.
  const MshData data = parse_msh(read_msh_bytes(path), path);
  FeMesh mesh = with_gmsh(path, [&] {
    gmsh::option::setNumber("Mesh.SecondOrderLinear", 1);
    gmsh::model::add("iw_file");
    add_to_gmsh_model(data);
    return extract_fe_mesh(order, path);
  });
  check_mesh(mesh, path);
  return mesh;
}

void check_for_writing(const FeMesh& mesh, const std::string& path) {
  const auto fail = [&](const std::string& what) {
    throw std::invalid_argument("write_msh " + path + ": " + what);
  };
  if (mesh.order != 1 && mesh.order != 2) fail("order must be 1 or 2");
  const int npe = mesh.nodes_per_element();
  const int per_edge = mesh.order == 1 ? 2 : 3;
  if (mesh.n_nodes() == 0 || mesh.n_elements() == 0) fail("the mesh is empty");
  if (mesh.elements.cols() != npe) fail("elements do not have " + std::to_string(npe) + " columns");
  const auto in_range = [&](const Eigen::MatrixXi& m) {
    return m.size() == 0 || (m.minCoeff() >= 0 && m.maxCoeff() < mesh.n_nodes());
  };
  if (!in_range(mesh.elements)) fail("an element refers to a node out of range");
  for (const auto& [name, edges] : mesh.edge_sets) {
    if (name.empty()) fail("an edge set has an empty name");
    if (edges.rows() > 0 && edges.cols() != per_edge)
      fail("edge set '" + name + "' has wrong columns");
    if (!in_range(edges)) fail("edge set '" + name + "' refers to a node out of range");
  }
  for (const auto& [name, nodes] : mesh.node_sets) {
    if (name.empty()) fail("a node set has an empty name");
    for (const int n : nodes) {
      if (n < 0 || n >= mesh.n_nodes())
        fail("node set '" + name + "' refers to a node out of range");
    }
  }
}

// Nodes of an edge set, sorted unique: the node set mesh_body derives from a physical curve.
std::vector<int> edge_set_nodes(const Eigen::MatrixXi& edges) {
  std::vector<int> nodes(edges.data(), edges.data() + edges.size());
  std::sort(nodes.begin(), nodes.end());
  nodes.erase(std::unique(nodes.begin(), nodes.end()), nodes.end());
  return nodes;
}

}  // namespace

FeMesh mesh_body(const GeometrySpec& geometry, int order, const std::string& base_dir) {
  if (order != 1 && order != 2) {
    throw InputError("order: must be 1 (T3) or 2 (T6) (got " + std::to_string(order) + ")");
  }
  if (!std::isfinite(geometry.origin.x()) || !std::isfinite(geometry.origin.y())) {
    throw InputError("geometry.origin: must be finite");
  }
  switch (geometry.type) {
    case GeometryType::rectangle:
    case GeometryType::trapezoid:
      return mesh_generated(geometry, order);
    case GeometryType::msh_file:
      return mesh_file(geometry, order, base_dir);
  }
  throw InputError("geometry.type: unknown geometry type");
}

void write_msh(const FeMesh& mesh, const std::string& path) {
  check_for_writing(mesh, path);
  const int order = mesh.order;
  // Node sets that mesh_body rebuilds from the physical curve of the same name need no group of
  // their own; the others become physical points.
  std::vector<std::pair<std::string, const std::vector<int>*>> point_sets;
  for (const auto& [name, nodes] : mesh.node_sets) {
    if (nodes.empty()) continue;
    const auto edges = mesh.edge_sets.find(name);
    if (edges != mesh.edge_sets.end() && edge_set_nodes(edges->second) == nodes) continue;
    point_sets.emplace_back(name, &nodes);
  }
  with_gmsh(path, [&] {
    gmsh::model::add("iw_mesh");
    // Node tag = index + 1 and mesh_body numbers nodes by ascending tag, so the numbering reads
    // back unchanged. A node of a physical point is classified on its own point entity (one per
    // node, shared between sets), which gives that entity the node's coordinates in the file;
    // every other node lives on the single discrete surface.
    const int surface = gmsh::model::addDiscreteEntity(2);
    std::map<int, int> point_entity;
    for (const auto& [name, nodes] : point_sets) {
      for (const int n : *nodes) {
        if (!point_entity.count(n)) point_entity.emplace(n, gmsh::model::addDiscreteEntity(0));
      }
    }
    const auto xyz = [&](int n) {
      return std::vector<double>{mesh.nodes(n, 0), mesh.nodes(n, 1), 0.0};
    };
    std::vector<std::size_t> surface_tags;
    std::vector<double> surface_coord;
    for (int n = 0; n < mesh.n_nodes(); ++n) {
      const auto tag = static_cast<std::size_t>(n) + 1;
      const auto point = point_entity.find(n);
      if (point != point_entity.end()) {
        gmsh::model::mesh::addNodes(0, point->second, {tag}, xyz(n));
        continue;
      }
      surface_tags.push_back(tag);
      const auto c = xyz(n);
      surface_coord.insert(surface_coord.end(), c.begin(), c.end());
    }
    gmsh::model::mesh::addNodes(2, surface, surface_tags, surface_coord);

    std::size_t next_element = 1;
    const auto add = [&](int entity, int type, const Eigen::MatrixXi& conn) {
      std::vector<std::size_t> tags, nodes;
      for (Eigen::Index r = 0; r < conn.rows(); ++r) {
        tags.push_back(next_element++);
        for (Eigen::Index c = 0; c < conn.cols(); ++c) {
          nodes.push_back(static_cast<std::size_t>(conn(r, c)) + 1);
        }
      }
      gmsh::model::mesh::addElementsByType(entity, type, tags, nodes);
    };
    add(surface, order == 1 ? 2 : 9, mesh.elements);
    const int body = gmsh::model::addPhysicalGroup(2, {surface});
    gmsh::model::setPhysicalName(2, body, "body");

    for (const auto& [name, edges] : mesh.edge_sets) {
      if (edges.rows() == 0) continue;
      // One curve per set, even when sets share edges: a physical group is made of entities.
      const int curve = gmsh::model::addDiscreteEntity(1);
      add(curve, order == 1 ? 1 : 8, edges);
      const int group = gmsh::model::addPhysicalGroup(1, {curve});
      gmsh::model::setPhysicalName(1, group, name);
    }
    for (const auto& [n, point] : point_entity) {
      Eigen::MatrixXi single(1, 1);
      single(0, 0) = n;
      add(point, 15, single);
    }
    for (const auto& [name, nodes] : point_sets) {
      std::vector<int> entities;
      for (const int n : *nodes) entities.push_back(point_entity.at(n));
      const int group = gmsh::model::addPhysicalGroup(0, entities);
      gmsh::model::setPhysicalName(0, group, name);
    }
    gmsh::option::setNumber("Mesh.MshFileVersion", 4.1);
    gmsh::option::setNumber("Mesh.Binary", 0);
    // Write every element, also if a later edit drops the "body" group.
    gmsh::option::setNumber("Mesh.SaveAll", 1);
    gmsh::write(path);
  });
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec) || std::filesystem::file_size(path, ec) == 0) {
    throw InputError(path + ": could not write the mesh file");
  }
}

}  // namespace iw
