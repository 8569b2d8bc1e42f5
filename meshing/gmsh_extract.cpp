// extract_fe_mesh: the current Gmsh model's triangles and physical groups as an iw::FeMesh.
#include "meshing/gmsh_extract.h"

#include "core/error.h"

#include <gmsh.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <set>
#include <sstream>
#include <unordered_map>
#include <utility>
#include <vector>

namespace iw {

namespace {

// Gmsh element type numbers (the MSH format's).
constexpr int kLine2 = 1;
constexpr int kTriangle3 = 2;
constexpr int kLine3 = 8;
constexpr int kTriangle6 = 9;
constexpr int kPoint = 15;

std::string element_type_name(int type) {
  try {
    std::string name;
    int dim = 0, order = 0, n_nodes = 0, n_primary = 0;
    std::vector<double> local;
    gmsh::model::mesh::getElementProperties(type, name, dim, order, n_nodes, local, n_primary);
    return name;
  } catch (...) {
    return "unknown";
  }
}

std::string type_text(int type) {
  return "element type " + std::to_string(type) + " (" + element_type_name(type) + ")";
}

struct Elements {
  std::vector<int> types;
  std::vector<std::vector<std::size_t>> tags;
  std::vector<std::vector<std::size_t>> nodes;
};

Elements get_elements(int dim, int tag = -1) {
  Elements e;
  gmsh::model::mesh::getElements(e.types, e.tags, e.nodes, dim, tag);
  return e;
}

// Rejects what cannot become T3/T6 and tells whether setOrder is needed to reach `order`.
bool needs_order_change(int order, const std::string& source) {
  const Elements volume = get_elements(3);
  for (std::size_t i = 0; i < volume.types.size(); ++i) {
    if (!volume.tags[i].empty()) {
      throw InputError(source + ": contains 3D elements (" + type_text(volume.types[i]) +
                       "); only 2D triangle meshes are supported");
    }
  }
  const int want_tri = order == 1 ? kTriangle3 : kTriangle6;
  const int want_line = order == 1 ? kLine2 : kLine3;
  bool any_triangle = false;
  bool change = false;
  const Elements surface = get_elements(2);
  for (std::size_t i = 0; i < surface.types.size(); ++i) {
    if (surface.tags[i].empty()) continue;
    const int type = surface.types[i];
    if (type != kTriangle3 && type != kTriangle6) {
      throw InputError(source + ": " + type_text(type) +
                       " is not supported; only 3-node and 6-node triangles are");
    }
    any_triangle = true;
    if (type != want_tri) change = true;
  }
  if (!any_triangle) throw InputError(source + ": the mesh has no triangles");
  const Elements curve = get_elements(1);
  for (std::size_t i = 0; i < curve.types.size(); ++i) {
    if (!curve.tags[i].empty() && curve.types[i] != want_line) change = true;
  }
  return change;
}

std::uint64_t edge_key(int a, int b) {
  return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(a)) << 32) |
         static_cast<std::uint32_t>(b);
}

// Where a directed corner edge a->b occurs in the (counter-clockwise) elements.
struct EdgeUse {
  int element;
  int local;  // 0: (0,1), 1: (1,2), 2: (2,0)
};

class Builder {
 public:
  Builder(int order, std::string source) : order_(order), source_(std::move(source)) {}

  FeMesh build() {
    read_triangles();
    read_nodes();
    orient_elements();
    index_edges();
    read_groups(1);
    read_groups(0);
    return std::move(mesh_);
  }

 private:
  void read_triangles() {
    const int want = order_ == 1 ? kTriangle3 : kTriangle6;
    const int npe = order_ == 1 ? 3 : 6;
    const Elements surface = get_elements(2);
    std::vector<std::size_t> connectivity;
    for (std::size_t i = 0; i < surface.types.size(); ++i) {
      if (surface.tags[i].empty()) continue;
      if (surface.types[i] != want) {
        // needs_order_change/setOrder should have made every triangle `want`.
        throw InputError(source_ + ": " + type_text(surface.types[i]) +
                         " left after converting to order " + std::to_string(order_));
      }
      connectivity.insert(connectivity.end(), surface.nodes[i].begin(), surface.nodes[i].end());
    }
    std::vector<std::size_t> used = connectivity;
    std::sort(used.begin(), used.end());
    used.erase(std::unique(used.begin(), used.end()), used.end());
    used_tags_ = used;
    index_of_.reserve(used.size());
    for (std::size_t i = 0; i < used.size(); ++i) index_of_[used[i]] = static_cast<int>(i);
    const auto n_elem = static_cast<Eigen::Index>(connectivity.size() / npe);
    mesh_.order = order_;
    mesh_.elements.resize(n_elem, npe);
    for (Eigen::Index e = 0; e < n_elem; ++e) {
      for (int k = 0; k < npe; ++k) {
        mesh_.elements(e, k) = index_of_.at(connectivity[static_cast<std::size_t>(e * npe + k)]);
      }
    }
  }

  void read_nodes() {
    std::vector<std::size_t> tags;
    std::vector<double> coord, param;
    gmsh::model::mesh::getNodes(tags, coord, param, -1, -1, false, false);
    mesh_.nodes.setConstant(static_cast<Eigen::Index>(used_tags_.size()), 2,
                            std::numeric_limits<double>::quiet_NaN());
    std::vector<char> seen(used_tags_.size(), 0);
    std::vector<double> z(used_tags_.size(), 0.0);
    for (std::size_t i = 0; i < tags.size(); ++i) {
      const auto it = index_of_.find(tags[i]);
      if (it == index_of_.end()) continue;
      const int n = it->second;
      mesh_.nodes(n, 0) = coord[3 * i];
      mesh_.nodes(n, 1) = coord[3 * i + 1];
      z[static_cast<std::size_t>(n)] = coord[3 * i + 2];
      seen[static_cast<std::size_t>(n)] = 1;
    }
    for (std::size_t n = 0; n < seen.size(); ++n) {
      if (!seen[n]) {
        throw InputError(source_ + ": a triangle uses node " + std::to_string(used_tags_[n]) +
                         ", which the mesh does not define");
      }
    }
    // The body must lie in the plane z = 0 (up to round-off relative to its size).
    const Eigen::Vector2d lo = mesh_.nodes.colwise().minCoeff();
    const Eigen::Vector2d hi = mesh_.nodes.colwise().maxCoeff();
    const double size = std::max((hi - lo).norm(), 1e-300);
    for (std::size_t n = 0; n < z.size(); ++n) {
      if (!std::isfinite(mesh_.nodes(static_cast<Eigen::Index>(n), 0)) ||
          !std::isfinite(mesh_.nodes(static_cast<Eigen::Index>(n), 1)) || !std::isfinite(z[n])) {
        throw InputError(source_ + ": node " + std::to_string(used_tags_[n]) +
                         " has a non-finite coordinate");
      }
      if (std::abs(z[n]) > 1e-9 * size) {
        std::ostringstream msg;
        msg << source_ << ": node " << used_tags_[n] << " has z = " << z[n]
            << "; a 2D mesh must lie in the plane z = 0";
        throw InputError(msg.str());
      }
    }
  }

  void orient_elements() {
    for (Eigen::Index e = 0; e < mesh_.elements.rows(); ++e) {
      const Eigen::Vector2d p0 = mesh_.nodes.row(mesh_.elements(e, 0)).transpose();
      const Eigen::Vector2d p1 = mesh_.nodes.row(mesh_.elements(e, 1)).transpose();
      const Eigen::Vector2d p2 = mesh_.nodes.row(mesh_.elements(e, 2)).transpose();
      const double twice_area =
          (p1.x() - p0.x()) * (p2.y() - p0.y()) - (p2.x() - p0.x()) * (p1.y() - p0.y());
      if (twice_area >= 0.0) continue;
      // Mirror the numbering: corners (0, 2, 1); mids then sit on (0,2), (2,1), (1,0), which are
      // the old mids 5, 4, 3.
      std::swap(mesh_.elements(e, 1), mesh_.elements(e, 2));
      if (order_ == 2) std::swap(mesh_.elements(e, 3), mesh_.elements(e, 5));
    }
  }

  void index_edges() {
    for (Eigen::Index e = 0; e < mesh_.elements.rows(); ++e) {
      for (int k = 0; k < 3; ++k) {
        const int a = mesh_.elements(e, k);
        const int b = mesh_.elements(e, (k + 1) % 3);
        edges_.emplace(edge_key(a, b), EdgeUse{static_cast<int>(e), k});
      }
    }
  }

  int node_index(std::size_t tag, const std::string& group) const {
    const auto it = index_of_.find(tag);
    if (it == index_of_.end()) {
      throw InputError(source_ + ": physical group '" + group + "' uses node " +
                       std::to_string(tag) + ", which no triangle uses");
    }
    return it->second;
  }

  // Orients a set edge (body on the left when on the boundary) and checks it is a mesh edge.
  void add_edge(std::vector<int>& out, int a, int b, int mid, const std::string& group) const {
    const auto forward = edges_.find(edge_key(a, b));
    const auto backward = edges_.find(edge_key(b, a));
    const EdgeUse* use = nullptr;
    if (forward != edges_.end()) {
      use = &forward->second;
    } else if (backward != edges_.end()) {
      use = &backward->second;
      std::swap(a, b);
    } else {
      throw InputError(source_ + ": physical curve '" + group + "' has an edge between nodes " +
                       std::to_string(used_tags_[static_cast<std::size_t>(a)]) + " and " +
                       std::to_string(used_tags_[static_cast<std::size_t>(b)]) +
                       " that is not a side of any triangle");
    }
    out.push_back(a);
    out.push_back(b);
    if (order_ == 2) {
      if (mesh_.elements(use->element, 3 + use->local) != mid) {
        throw InputError(source_ + ": physical curve '" + group +
                         "' has a 3-node line whose middle node differs from the triangle's");
      }
      out.push_back(mid);
    }
  }

  std::string group_name(int dim, int tag) const {
    std::string name;
    gmsh::model::getPhysicalName(dim, tag, name);
    return name.empty() ? "group_" + std::to_string(tag) : name;
  }

  void read_groups(int dim) {
    gmsh::vectorpair groups;
    gmsh::model::getPhysicalGroups(groups, dim);
    const int want_line = order_ == 1 ? kLine2 : kLine3;
    const int per_edge = order_ == 1 ? 2 : 3;
    for (const auto& [gdim, gtag] : groups) {
      const std::string name = group_name(gdim, gtag);
      std::vector<int> entities;
      gmsh::model::getEntitiesForPhysicalGroup(gdim, gtag, entities);
      std::vector<int> edge_nodes;  // flattened edges, per_edge ints each
      std::set<int> nodes;
      for (const int entity : entities) {
        const Elements el = get_elements(gdim, entity);
        for (std::size_t i = 0; i < el.types.size(); ++i) {
          if (el.tags[i].empty()) continue;
          const int type = el.types[i];
          if (dim == 1) {
            if (type != want_line) {
              throw InputError(source_ + ": physical curve '" + name + "' holds " +
                               type_text(type) + "; expected lines of order " +
                               std::to_string(order_));
            }
            const auto& nt = el.nodes[i];
            for (std::size_t j = 0; j + per_edge <= nt.size(); j += per_edge) {
              const int a = node_index(nt[j], name);
              const int b = node_index(nt[j + 1], name);
              const int mid = order_ == 2 ? node_index(nt[j + 2], name) : -1;
              add_edge(edge_nodes, a, b, mid, name);
            }
          } else {
            if (type != kPoint) {
              throw InputError(source_ + ": physical point '" + name + "' holds " +
                               type_text(type));
            }
          }
          for (const std::size_t t : el.nodes[i]) nodes.insert(node_index(t, name));
        }
        if (dim == 0) {
          // A point entity may carry its node without a point element.
          std::vector<std::size_t> tags;
          std::vector<double> coord, param;
          gmsh::model::mesh::getNodes(tags, coord, param, 0, entity, false, false);
          for (const std::size_t t : tags) nodes.insert(node_index(t, name));
        }
      }
      if (nodes.empty()) {
        throw InputError(source_ + ": physical " + std::string(dim == 1 ? "curve" : "point") +
                         " '" + name + "' has no mesh nodes");
      }
      if (dim == 1) append_edges(name, edge_nodes, per_edge);
      auto& set = mesh_.node_sets[name];
      set.insert(set.end(), nodes.begin(), nodes.end());
      std::sort(set.begin(), set.end());
      set.erase(std::unique(set.begin(), set.end()), set.end());
    }
  }

  void append_edges(const std::string& name, const std::vector<int>& flat, int per_edge) {
    Eigen::MatrixXi& target = mesh_.edge_sets[name];
    const Eigen::Index old_rows = target.rows();
    const auto added = static_cast<Eigen::Index>(flat.size()) / per_edge;
    Eigen::MatrixXi merged(old_rows + added, per_edge);
    if (old_rows > 0) merged.topRows(old_rows) = target;
    for (Eigen::Index r = 0; r < added; ++r) {
      for (int c = 0; c < per_edge; ++c) {
        merged(old_rows + r, c) = flat[static_cast<std::size_t>(r * per_edge + c)];
      }
    }
    target = std::move(merged);
  }

  int order_;
  std::string source_;
  FeMesh mesh_;
  std::vector<std::size_t> used_tags_;
  std::unordered_map<std::size_t, int> index_of_;
  std::unordered_map<std::uint64_t, EdgeUse> edges_;
};

}  // namespace

FeMesh extract_fe_mesh(int order, const std::string& source) {
  if (needs_order_change(order, source)) gmsh::model::mesh::setOrder(order);
  return Builder(order, source).build();
}

}  // namespace iw
