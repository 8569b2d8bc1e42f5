// Assembly of the global stiffness and mass by element loops into triplets, constraints by
// partitioning into free and fixed DOFs, and the static solve K_ff u_f = f_f - K_fp u_p.
#include "core/fem/fe_model.h"

#include "core/error.h"
#include "core/fem/elements.h"
#include "core/fem/fem_parallel.h"

#include <Eigen/SparseCholesky>

#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>

namespace iw {

namespace {

using Triplets = std::vector<Eigen::Triplet<double>>;

// The triplets of elements [first, last) of the stiffness and mass, appended in element order.
void element_triplets(const FeModel& model, const Eigen::Matrix3d& d, bool lumped, int first,
                      int last, Triplets& k_out, Triplets& m_out) {
  const Elastic2D& mat = model.material();
  const int per = model.mesh().nodes_per_element();
  for (int e = first; e < last; ++e) {
    const Eigen::MatrixXd xy = model.element_coordinates(e);
    const Eigen::MatrixXd ke = element_stiffness(xy, d, mat.thickness);
    const Eigen::MatrixXd me = element_mass(xy, mat.density, mat.thickness, lumped);
    const std::vector<int> dofs = model.element_dofs(e);
    for (int i = 0; i < 2 * per; ++i)
      for (int j = 0; j < 2 * per; ++j) {
        k_out.emplace_back(dofs[i], dofs[j], ke(i, j));
        if (me(i, j) != 0.0) m_out.emplace_back(dofs[i], dofs[j], me(i, j));
      }
  }
}

}  // namespace

FeModel::FeModel(FeMesh mesh, Elastic2D material, MassModel mass_model)
    : mesh_(std::move(mesh)), material_(material) {
  material_.check();
  const Eigen::Matrix3d d = material_.elasticity_matrix();
  const int per = mesh_.nodes_per_element();
  const int n_el = mesh_.n_elements();
  const bool lumped = mass_model == MassModel::lumped;
  Triplets k_triplets, m_triplets;
  k_triplets.reserve(static_cast<std::size_t>(n_el) * 4 * per * per);
  m_triplets.reserve(k_triplets.capacity());
  // Element matrices on threads for a large mesh: fixed chunks of elements, each filling its
  // own triplet lists, joined in chunk order, so the lists (and the matrices) are those of the
  // serial element loop, bit for bit, on any number of threads.
  constexpr int kChunk = 2048;
  const long n_chunks = (n_el + kChunk - 1) / kChunk;
  if (fem_detail::run_parallel(n_el) && n_chunks > 1) {
    std::vector<Triplets> k_parts(static_cast<std::size_t>(n_chunks)),
        m_parts(static_cast<std::size_t>(n_chunks));
    for_range(n_chunks, true, [&](long c) {
      const int first = static_cast<int>(c) * kChunk, last = std::min(n_el, first + kChunk);
      Triplets& k = k_parts[static_cast<std::size_t>(c)];
      Triplets& m = m_parts[static_cast<std::size_t>(c)];
      k.reserve(static_cast<std::size_t>(last - first) * 4 * per * per);
      m.reserve(k.capacity());
      element_triplets(*this, d, lumped, first, last, k, m);
    });
    for (long c = 0; c < n_chunks; ++c) {
      const auto& k = k_parts[static_cast<std::size_t>(c)];
      const auto& m = m_parts[static_cast<std::size_t>(c)];
      k_triplets.insert(k_triplets.end(), k.begin(), k.end());
      m_triplets.insert(m_triplets.end(), m.begin(), m.end());
    }
  } else {
    element_triplets(*this, d, lumped, 0, n_el, k_triplets, m_triplets);
  }
  stiffness_.resize(n_dofs(), n_dofs());
  stiffness_.setFromTriplets(k_triplets.begin(), k_triplets.end());
  mass_.resize(n_dofs(), n_dofs());
  mass_.setFromTriplets(m_triplets.begin(), m_triplets.end());
  prescribed_.assign(n_dofs(), 0.0);
  is_fixed_.assign(n_dofs(), 0);
  for (const auto& [name, edges] : mesh_.edge_sets) {
    std::set<int> nodes(edges.data(), edges.data() + edges.size());
    edge_set_nodes_[name] = std::vector<int>(nodes.begin(), nodes.end());
  }
  // Node -> element CSR, by counting; filled in element order, so ascending per node.
  node_element_start_.assign(static_cast<std::size_t>(mesh_.n_nodes()) + 1, 0);
  for (int e = 0; e < n_el; ++e)
    for (int k = 0; k < per; ++k) ++node_element_start_[static_cast<std::size_t>(mesh_.elements(e, k)) + 1];
  for (std::size_t i = 1; i < node_element_start_.size(); ++i)
    node_element_start_[i] += node_element_start_[i - 1];
  node_element_slots_.resize(static_cast<std::size_t>(node_element_start_.back()));
  std::vector<int> fill(node_element_start_.begin(), node_element_start_.end() - 1);
  for (int e = 0; e < n_el; ++e)
    for (int k = 0; k < per; ++k)
      node_element_slots_[static_cast<std::size_t>(fill[static_cast<std::size_t>(mesh_.elements(e, k))]++)] =
          e * per + k;
  refresh_free_dofs();
}

double FeModel::total_mass() const {
  // Sum of the x-x block of M: rigid translation u = (1, 0, 1, 0, ...) gives m = u' M u.
  Eigen::VectorXd ux = Eigen::VectorXd::Zero(n_dofs());
  for (int i = 0; i < mesh_.n_nodes(); ++i) ux(2 * i) = 1.0;
  return ux.dot(mass_ * ux);
}

Eigen::MatrixXd FeModel::element_coordinates(int e) const {
  const int per = mesh_.nodes_per_element();
  Eigen::MatrixXd xy(per, 2);
  for (int k = 0; k < per; ++k) xy.row(k) = mesh_.nodes.row(mesh_.elements(e, k));
  return xy;
}

std::vector<int> FeModel::element_dofs(int e) const {
  const int per = mesh_.nodes_per_element();
  std::vector<int> dofs(2 * per);
  for (int k = 0; k < per; ++k) {
    dofs[2 * k] = 2 * mesh_.elements(e, k);
    dofs[2 * k + 1] = 2 * mesh_.elements(e, k) + 1;
  }
  return dofs;
}

const std::vector<int>& FeModel::node_set(const std::string& name) const {
  if (auto it = mesh_.node_sets.find(name); it != mesh_.node_sets.end()) return it->second;
  if (auto it = edge_set_nodes_.find(name); it != edge_set_nodes_.end()) return it->second;
  std::ostringstream msg;
  msg << "no node or edge set named '" << name << "' in the mesh (available:";
  std::set<std::string> names;
  for (const auto& kv : mesh_.node_sets) names.insert(kv.first);
  for (const auto& kv : mesh_.edge_sets) names.insert(kv.first);
  const char* sep = " ";
  for (const auto& n : names) {
    msg << sep << n;
    sep = ", ";
  }
  msg << ")";
  throw InputError(msg.str());
}

void FeModel::fix_dof(int dof, double value) {
  is_fixed_.at(dof) = 1;
  prescribed_.at(dof) = value;
  refresh_free_dofs();
}

void FeModel::fix_nodes(const std::vector<int>& nodes, bool fix_x, bool fix_y) {
  for (int n : nodes) {
    if (fix_x) is_fixed_.at(2 * n) = 1;
    if (fix_y) is_fixed_.at(2 * n + 1) = 1;
  }
  refresh_free_dofs();
}

void FeModel::refresh_free_dofs() {
  free_index_.assign(n_dofs(), -1);
  free_dofs_.clear();
  fixed_dofs_.clear();
  for (int i = 0; i < n_dofs(); ++i) {
    if (is_fixed_[i]) {
      fixed_dofs_.push_back(i);
    } else {
      free_index_[i] = static_cast<int>(free_dofs_.size());
      free_dofs_.push_back(i);
    }
  }
}

Eigen::VectorXd FeModel::expand(const Eigen::VectorXd& free_values, bool homogeneous) const {
  Eigen::VectorXd full;
  expand_into(free_values, homogeneous, full);
  return full;
}

Eigen::VectorXd FeModel::restrict_to_free(const Eigen::VectorXd& full) const {
  Eigen::VectorXd out;
  restrict_into(full, out);
  return out;
}

void FeModel::expand_into(const Eigen::VectorXd& free_values, bool homogeneous,
                          Eigen::VectorXd& full) const {
  if (full.size() != n_dofs()) full.resize(n_dofs());
  for (int i = 0; i < n_dofs(); ++i)
    full(i) = free_index_[i] >= 0 ? free_values(free_index_[i])
                                  : (homogeneous ? 0.0 : prescribed_[i]);
}

void FeModel::restrict_into(const Eigen::VectorXd& full, Eigen::VectorXd& out) const {
  if (out.size() != n_free()) out.resize(n_free());
  for (int k = 0; k < n_free(); ++k) out(k) = full(free_dofs_[k]);
}

SparseMatrix FeModel::restrict_to_free(const SparseMatrix& full) const {
  std::vector<Eigen::Triplet<double>> triplets;
  triplets.reserve(static_cast<std::size_t>(full.nonZeros()));
  for (int col = 0; col < full.outerSize(); ++col)
    for (SparseMatrix::InnerIterator it(full, col); it; ++it) {
      const int r = free_index_[it.row()];
      const int c = free_index_[it.col()];
      if (r >= 0 && c >= 0) triplets.emplace_back(r, c, it.value());
    }
  SparseMatrix out(n_free(), n_free());
  out.setFromTriplets(triplets.begin(), triplets.end());
  return out;
}

Eigen::VectorXd FeModel::point_load_at_node(int node, const Eigen::Vector2d& force) const {
  Eigen::VectorXd f = Eigen::VectorXd::Zero(n_dofs());
  f(2 * node) = force(0);
  f(2 * node + 1) = force(1);
  return f;
}

int FeModel::locate(const Eigen::Vector2d& p, std::array<double, 2>* natural) const {
  constexpr double tol = 1e-9;
  for (int e = 0; e < mesh_.n_elements(); ++e) {
    const Eigen::MatrixXd xy = element_coordinates(e);
    const auto r = natural_coordinates(xy, p);
    if (r[0] >= -tol && r[1] >= -tol && r[0] + r[1] <= 1.0 + tol) {
      if (natural) *natural = r;
      return e;
    }
  }
  return -1;
}

Eigen::VectorXd FeModel::point_load_at(const Eigen::Vector2d& p,
                                       const Eigen::Vector2d& force) const {
  std::array<double, 2> r{};
  const int e = locate(p, &r);
  if (e < 0) {
    std::ostringstream msg;
    msg << "point (" << p(0) << ", " << p(1) << ") m is outside the body";
    throw InputError(msg.str());
  }
  Eigen::VectorXd n;
  Eigen::MatrixXd dn;
  shape_functions(mesh_.order, r[0], r[1], n, dn);
  Eigen::VectorXd f = Eigen::VectorXd::Zero(n_dofs());
  for (int k = 0; k < mesh_.nodes_per_element(); ++k) {
    f(2 * mesh_.elements(e, k)) += n(k) * force(0);
    f(2 * mesh_.elements(e, k) + 1) += n(k) * force(1);
  }
  return f;
}

Eigen::VectorXd FeModel::edge_pressure(const std::string& edge_set, double pressure) const {
  auto it = mesh_.edge_sets.find(edge_set);
  if (it == mesh_.edge_sets.end()) {
    (void)node_set(edge_set);  // throws with the list of names when it is no set at all
    throw InputError("'" + edge_set + "' is a node set, an edge pressure needs an edge set");
  }
  const Eigen::MatrixXi& edges = it->second;
  // Orient each edge so that the body lies on its left, then the outward normal is (dy, -dx).
  // An edge set from a mesher need not be oriented: test the side with the element centroid.
  Eigen::VectorXd f = Eigen::VectorXd::Zero(n_dofs());
  const Eigen::MatrixXi boundary = boundary_edges(mesh_);
  std::map<std::pair<int, int>, bool> forward;  // (a,b) as in the boundary -> true
  for (Eigen::Index i = 0; i < boundary.rows(); ++i) forward[{boundary(i, 0), boundary(i, 1)}] = true;
  for (Eigen::Index i = 0; i < edges.rows(); ++i) {
    int a = edges(i, 0), b = edges(i, 1);
    if (!forward.count({a, b})) {
      if (!forward.count({b, a}))
        throw InputError("edge set '" + edge_set + "' has an edge (" + std::to_string(a) + ", " +
                         std::to_string(b) + ") that is not on the boundary of the body");
      std::swap(a, b);
    }
    Eigen::MatrixXd xy(edges.cols(), 2);
    xy.row(0) = mesh_.nodes.row(a);
    xy.row(1) = mesh_.nodes.row(b);
    if (edges.cols() == 3) xy.row(2) = mesh_.nodes.row(edges(i, 2));
    const Eigen::Vector2d t = (xy.row(1) - xy.row(0)).transpose();
    const Eigen::Vector2d outward = Eigen::Vector2d(t(1), -t(0)).normalized();
    const Eigen::VectorXd fe = edge_traction_force(xy, -pressure * outward, material_.thickness);
    const int ids[3] = {a, b, edges.cols() == 3 ? edges(i, 2) : -1};
    for (Eigen::Index k = 0; k < edges.cols(); ++k) {
      f(2 * ids[k]) += fe(2 * k);
      f(2 * ids[k] + 1) += fe(2 * k + 1);
    }
  }
  return f;
}

Eigen::VectorXd FeModel::gravity(const Eigen::Vector2d& acceleration) const {
  Eigen::VectorXd f = Eigen::VectorXd::Zero(n_dofs());
  for (int e = 0; e < mesh_.n_elements(); ++e) {
    const Eigen::VectorXd fe = element_body_force(element_coordinates(e), material_.density,
                                                  material_.thickness, acceleration);
    const std::vector<int> dofs = element_dofs(e);
    for (std::size_t i = 0; i < dofs.size(); ++i) f(dofs[i]) += fe(static_cast<Eigen::Index>(i));
  }
  return f;
}

Eigen::VectorXd FeModel::solve_static(const Eigen::VectorXd& force) const {
  const Eigen::VectorXd u_prescribed = expand(Eigen::VectorXd::Zero(n_free()));
  const Eigen::VectorXd rhs = restrict_to_free(force - stiffness_ * u_prescribed);
  const SparseMatrix k_ff = restrict_to_free(stiffness_);
  Eigen::SimplicialLDLT<SparseMatrix> solver(k_ff);
  const bool ok = solver.info() == Eigen::Success &&
                  (solver.vectorD().array() > 1e-12 * k_ff.diagonal().cwiseAbs().maxCoeff()).all();
  if (!ok)
    throw SolverError(
        "static solve: the stiffness matrix is singular, so the supports leave the body free to "
        "move as a rigid body; fix x and y at one node set and at least one more component "
        "elsewhere");
  return expand(solver.solve(rhs));
}

Eigen::VectorXd FeModel::reactions(const Eigen::VectorXd& u, const Eigen::VectorXd& force,
                                   const Eigen::VectorXd& velocity,
                                   const Eigen::VectorXd& acceleration,
                                   const SparseMatrix* damping) const {
  Eigen::VectorXd r = stiffness_ * u - force;
  if (acceleration.size() == n_dofs()) r += mass_ * acceleration;
  if (damping && velocity.size() == n_dofs()) r += *damping * velocity;
  for (int i = 0; i < n_dofs(); ++i)
    if (!is_fixed_[i]) r(i) = 0.0;
  return r;
}

SectionResultants section_resultants(const FeMesh& mesh, const std::vector<int>& nodes,
                                     const Eigen::VectorXd& reactions) {
  SectionResultants s;
  if (nodes.empty()) return s;
  // The mean of the node positions is the section centroid only for uniform node spacing; the
  // midpoint of the extent is the centroid of a straight uniform section.
  Eigen::Vector2d lo = mesh.nodes.row(nodes[0]).transpose(), hi = lo;
  for (int n : nodes) {
    lo = lo.cwiseMin(mesh.nodes.row(n).transpose());
    hi = hi.cwiseMax(mesh.nodes.row(n).transpose());
  }
  const Eigen::Vector2d centre = 0.5 * (lo + hi);
  for (int n : nodes) {
    const double rx = reactions(2 * n), ry = reactions(2 * n + 1);
    const double dx = mesh.nodes(n, 0) - centre(0), dy = mesh.nodes(n, 1) - centre(1);
    s.normal += ry;
    s.shear += rx;
    s.moment += dx * ry - dy * rx;
  }
  return s;
}

}  // namespace iw
