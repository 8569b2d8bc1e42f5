// Stress recovery: sigma = D B u_e per element, nodal averaging.
#include "core/fem/stress.h"

#include "core/error.h"
#include "core/fem/elements.h"
#include "core/fem/fem_parallel.h"

#include <algorithm>
#include <sstream>

namespace iw {

Eigen::Vector3d element_stress(const FeModel& model, const Eigen::VectorXd& u, int e, double xi,
                               double eta) {
  Eigen::MatrixXd b;
  strain_displacement(model.element_coordinates(e), xi, eta, b);
  const std::vector<int> dofs = model.element_dofs(e);
  Eigen::VectorXd ue(static_cast<Eigen::Index>(dofs.size()));
  for (std::size_t i = 0; i < dofs.size(); ++i) ue(static_cast<Eigen::Index>(i)) = u(dofs[i]);
  return model.material().elasticity_matrix() * (b * ue);
}

namespace {

// Pass 2 of a recovery, per node: the unweighted average over the elements sharing it (T3: the
// element rows of `field`; T6: the rows of `at_nodes`, row e per + k = node k of e), gathered
// over the node -> element map in ascending element order (the order a serial element loop
// adds them), so the sums do not depend on the threads; then von Mises of the average.
void average_at_nodes(const FeModel& model, const Eigen::MatrixX3d& at_nodes, StressField& field) {
  const FeMesh& mesh = model.mesh();
  const int per = mesh.nodes_per_element();
  const bool t3 = mesh.order == 1;
  const long n_nodes = mesh.n_nodes();
  const std::vector<int>& start = model.node_element_start();
  const std::vector<int>& slots = model.node_element_slots();
  const Elastic2D& mat = model.material();
  for_range(n_nodes, fem_detail::run_parallel(n_nodes), [&](long n) {
    Eigen::RowVector3d sum = Eigen::RowVector3d::Zero();
    double count = 0.0;
    for (int q = start[static_cast<std::size_t>(n)]; q < start[static_cast<std::size_t>(n) + 1];
         ++q) {
      const int slot = slots[static_cast<std::size_t>(q)];
      if (t3) sum += field.element.row(slot / per);
      else sum += at_nodes.row(slot);
      count += 1.0;
    }
    if (count > 0) sum /= count;
    field.nodal.row(n) = sum;
    field.von_mises_nodal(n) = mat.von_mises(sum(0), sum(1), sum(2));
  });
}

}  // namespace

StressField recover_stress(const FeModel& model, const Eigen::VectorXd& u) {
  StressField field;
  StressRecovery(model).recover(u, field);
  return field;
}

StressRecovery::StressRecovery(const FeModel& model)
    : model_(model), d_(model.material().elasticity_matrix()) {
  const FeMesh& mesh = model.mesh();
  per_ = mesh.nodes_per_element();
  t3_ = mesh.order == 1;
  const int n_el = mesh.n_elements();
  const int per_element = t3_ ? 1 : 1 + per_;
  b_.resize(static_cast<std::size_t>(n_el * per_element));
  dofs_.resize(static_cast<std::size_t>(n_el * 2 * per_));
  // Per element (on threads for a large mesh), into its own slots.
  for_range(n_el, fem_detail::run_parallel(n_el), [&](long el) {
    const int e = static_cast<int>(el);
    const Eigen::MatrixXd xy = model.element_coordinates(e);
    const std::size_t at = static_cast<std::size_t>(e * per_element);
    strain_displacement(xy, 1.0 / 3.0, 1.0 / 3.0, b_[at]);
    for (int k = 0; !t3_ && k < per_; ++k) {
      const auto r = node_natural_coordinates(mesh.order, k);
      strain_displacement(xy, r[0], r[1], b_[at + 1 + static_cast<std::size_t>(k)]);
    }
    const std::vector<int> dofs = model.element_dofs(e);
    std::copy(dofs.begin(), dofs.end(), dofs_.begin() + static_cast<std::ptrdiff_t>(e) * 2 * per_);
  });
  if (!t3_) at_nodes_.resize(n_el * per_, 3);
}

void StressRecovery::recover(const Eigen::VectorXd& u, StressField& field) {
  const FeMesh& mesh = model_.mesh();
  const long n_el = mesh.n_elements(), n_nodes = mesh.n_nodes();
  field.element.resize(n_el, 3);
  field.nodal.resize(n_nodes, 3);
  field.von_mises_nodal.resize(n_nodes);
  const int per_element = t3_ ? 1 : 1 + per_;
  const int n_dofs = 2 * per_;
  // Pass 1, per element (on threads for a large mesh): the stress at the centroid and (T6) at
  // each of its nodes, into the element's own rows; a T3's B is constant, so its centroid
  // stress serves its nodes too. As element_stress(): D (B u_e), with u_e of the element's own
  // size (at most T6's 12) on the stack.
  auto stress = [&](long e, const Eigen::MatrixXd& b) {
    Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 12, 1> ue(n_dofs);
    const int* dofs = dofs_.data() + e * n_dofs;
    for (int i = 0; i < n_dofs; ++i) ue(i) = u(dofs[i]);
    Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 3, 1> strain(3);
    strain.noalias() = b * ue;
    return Eigen::Vector3d(d_ * strain);
  };
  for_range(n_el, fem_detail::run_parallel(n_el), [&](long e) {
    const std::size_t at = static_cast<std::size_t>(e * per_element);
    field.element.row(e) = stress(e, b_[at]).transpose();
    for (int k = 0; !t3_ && k < per_; ++k)
      at_nodes_.row(e * per_ + k) = stress(e, b_[at + 1 + static_cast<std::size_t>(k)]).transpose();
  });
  average_at_nodes(model_, at_nodes_, field);
}

StressProbe StressProbe::at_node(const FeModel& model, int node) {
  const FeMesh& mesh = model.mesh();
  StressProbe probe;
  probe.node = node;
  probe.position = mesh.nodes.row(node).transpose();
  for (int e = 0; e < mesh.n_elements(); ++e)
    for (int k = 0; k < mesh.nodes_per_element(); ++k)
      if (mesh.elements(e, k) == node) {
        const auto r = node_natural_coordinates(mesh.order, k);
        probe.add_sample(model, e, r[0], r[1]);
      }
  if (probe.samples_.empty())
    throw InputError("node " + std::to_string(node) + " belongs to no element");
  return probe;
}

StressProbe StressProbe::at_point(const FeModel& model, const Eigen::Vector2d& p) {
  std::array<double, 2> r{};
  const int e = model.locate(p, &r);
  if (e < 0) {
    std::ostringstream msg;
    msg << "point (" << p(0) << ", " << p(1) << ") m is outside the body";
    throw InputError(msg.str());
  }
  StressProbe probe;
  probe.position = p;
  probe.add_sample(model, e, r[0], r[1]);
  return probe;
}

void StressProbe::add_sample(const FeModel& model, int element, double xi, double eta) {
  Eigen::MatrixXd b;
  strain_displacement(model.element_coordinates(element), xi, eta, b);
  samples_.push_back({model.material().elasticity_matrix() * b, model.element_dofs(element)});
}

Eigen::Vector3d StressProbe::evaluate(const FeModel& /*model*/, const Eigen::VectorXd& u) const {
  Eigen::Vector3d s = Eigen::Vector3d::Zero();
  for (const auto& sample : samples_)
    for (std::size_t k = 0; k < sample.dofs.size(); ++k)
      s += sample.stress_matrix.col(static_cast<Eigen::Index>(k)) * u(sample.dofs[k]);
  return s / static_cast<double>(samples_.size());
}

}  // namespace iw
