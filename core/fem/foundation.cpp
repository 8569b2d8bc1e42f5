// The frictional base (docs/design.md, "Frictional base").
#include "core/fem/foundation.h"

#include "core/error.h"
#include "core/fem/elements.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>

namespace iw {

FrictionalBase::FrictionalBase(const FeModel& model, const FrictionalBaseSpec& spec)
    : mu_(spec.friction), zeta_(spec.damping_ratio) {
  const FeMesh& mesh = model.mesh();
  const auto it = mesh.edge_sets.find(spec.set);
  if (it == mesh.edge_sets.end()) {
    (void)model.node_set(spec.set);   // throws with the list of names when it is no set at all
    throw InputError("'" + spec.set + "' is a node set; a frictional base needs an edge set (its "
                     "edges give each node's share of the base)");
  }
  const Eigen::MatrixXi& edges = it->second;
  if (edges.rows() == 0) throw InputError("edge set '" + spec.set + "' is empty");
  // Each node's weight: the integral of its shape function along the base times the thickness,
  // the consistent share of a uniform base pressure (L/2 per end on a T3 edge; L/6, L/6, 2L/3
  // on a T6 edge).
  std::map<int, double> weight;
  const double t = model.material().thickness;
  y0_ = mesh.nodes(edges(0, 0), 1);
  x_min_ = x_max_ = mesh.nodes(edges(0, 0), 0);
  double y_lo = y0_, y_hi = y0_;
  for (Eigen::Index e = 0; e < edges.rows(); ++e) {
    Eigen::MatrixXd xy(edges.cols(), 2);
    for (Eigen::Index k = 0; k < edges.cols(); ++k) {
      xy.row(k) = mesh.nodes.row(edges(e, k));
      y_lo = std::min(y_lo, xy(k, 1));
      y_hi = std::max(y_hi, xy(k, 1));
      x_min_ = std::min(x_min_, xy(k, 0));
      x_max_ = std::max(x_max_, xy(k, 0));
    }
    const Eigen::VectorXd f = edge_traction_force(xy, Eigen::Vector2d(0.0, 1.0), t);
    for (Eigen::Index k = 0; k < edges.cols(); ++k) weight[edges(e, k)] += f(2 * k + 1);
  }
  length_ = x_max_ - x_min_;
  if (!(length_ > 0.0) || (y_hi - y_lo) > 1e-9 * std::max(1.0, length_))
    throw InputError("edge set '" + spec.set + "' is not a flat horizontal base (its y runs from " +
                     std::to_string(y_lo) + " to " + std::to_string(y_hi) +
                     " m); a frictional base must be horizontal");
  y0_ = 0.5 * (y_lo + y_hi);
  const double k_h = spec.shear_subgrade_modulus > 0.0 ? spec.shear_subgrade_modulus
                                                       : spec.subgrade_modulus;
  // HRZ lumping of the mass: the diagonal, scaled to the body's mass (positive for T3 and T6,
  // where the row sums of a T6 consistent mass vanish at the corners).
  const SparseMatrix& m = model.mass();
  double diagonal = 0.0;
  for (int i = 0; i < mesh.n_nodes(); ++i) diagonal += m.coeff(2 * i, 2 * i);
  const double scale = diagonal > 0.0 ? model.total_mass() / diagonal : 0.0;
  for (const auto& [node, w] : weight) {
    nodes_.push_back(node);
    model_x_.push_back(mesh.nodes(node, 0));
    weight_.push_back(w);
    k_n_.push_back(spec.subgrade_modulus * w);
    k_t_.push_back(k_h * w);
    mass_.push_back(scale * m.coeff(2 * node, 2 * node));
    c_n_.push_back(2.0 * zeta_ * std::sqrt(k_n_.back() * mass_.back()));
  }
  anchor_.assign(nodes_.size(), 0.0);
}

SparseMatrix FrictionalBase::linear_stiffness(int n_dofs) const {
  std::vector<Eigen::Triplet<double>> t;
  for (std::size_t i = 0; i < nodes_.size(); ++i) {
    t.emplace_back(2 * nodes_[i], 2 * nodes_[i], k_t_[i]);
    t.emplace_back(2 * nodes_[i] + 1, 2 * nodes_[i] + 1, k_n_[i]);
  }
  SparseMatrix k(n_dofs, n_dofs);
  k.setFromTriplets(t.begin(), t.end());
  return k;
}

double FrictionalBase::max_omega() const {
  double omega = 0.0;
  for (std::size_t i = 0; i < nodes_.size(); ++i)
    omega = std::max(omega, std::sqrt(std::max(k_n_[i], k_t_[i]) / mass_[i]));
  return omega;
}

void FrictionalBase::law(const Eigen::VectorXd& u, const Eigen::VectorXd& v, Eigen::VectorXd& f,
                         std::vector<double>* anchors) const {
  f.setZero(u.size());
  for (std::size_t i = 0; i < nodes_.size(); ++i) {
    const int dx = 2 * nodes_[i], dy = dx + 1;
    // Normal: a spring and a dashpot pressing only (no tension across the base).
    const double normal = u(dy) < 0.0 ? std::max(0.0, -k_n_[i] * u(dy) - c_n_[i] * v(dy)) : 0.0;
    // Tangential: an elastic spring from its anchor, capped at mu N (Coulomb); where the cap
    // holds the anchor follows the node, as the return map of an elastic-plastic spring does.
    const double anchor = anchors ? (*anchors)[i] : anchor_[i];
    double shear = -k_t_[i] * (u(dx) - anchor);
    const double cap = mu_ * normal;
    if (std::abs(shear) > cap) {
      shear = std::copysign(cap, shear);
      if (anchors) (*anchors)[i] = u(dx) + shear / k_t_[i];
    }
    f(dx) = shear;
    f(dy) = normal;
  }
}

void FrictionalBase::evaluate(const Eigen::VectorXd& u, const Eigen::VectorXd& v,
                              Eigen::VectorXd& f) {
  law(u, v, f, &anchor_);
}

void FrictionalBase::forces(const Eigen::VectorXd& u, const Eigen::VectorXd& v,
                            Eigen::VectorXd& f) const {
  law(u, v, f, nullptr);
}

BaseMotion FrictionalBase::motion(const Eigen::VectorXd& u) const {
  // Weighted by each node's share of the base: the mean slide, and the least-squares tilt of
  // the vertical displacements along x (theta = -d u_y / d x, > 0 tipping toward +x).
  double w = 0.0, sx = 0.0, sux = 0.0, suy = 0.0, open = 0.0;
  for (std::size_t i = 0; i < nodes_.size(); ++i) {
    const double x = weight_[i];
    w += x;
    sx += x * model_x_[i];
    sux += x * u(2 * nodes_[i]);
    suy += x * u(2 * nodes_[i] + 1);
    if (u(2 * nodes_[i] + 1) >= 0.0) open += x;
  }
  BaseMotion m;
  m.slide = sux / w;
  const double xm = sx / w, uym = suy / w;
  double sxx = 0.0, sxy = 0.0;
  for (std::size_t i = 0; i < nodes_.size(); ++i) {
    const double dx = model_x_[i] - xm;
    sxx += weight_[i] * dx * dx;
    sxy += weight_[i] * dx * (u(2 * nodes_[i] + 1) - uym);
  }
  m.rotation = sxx > 0.0 ? -sxy / sxx : 0.0;
  m.uplift = open / w;
  return m;
}

void FrictionalBase::set_anchors(std::vector<double> anchors) {
  if (anchors.size() != anchor_.size())
    throw std::invalid_argument("frictional base: " + std::to_string(anchors.size()) +
                                " anchors for " + std::to_string(anchor_.size()) + " nodes");
  anchor_ = std::move(anchors);
}

}  // namespace iw
