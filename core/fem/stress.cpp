// Stress recovery: sigma = D B u_e per element, nodal averaging.
#include "core/fem/stress.h"

#include "core/error.h"
#include "core/fem/elements.h"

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

StressField recover_stress(const FeModel& model, const Eigen::VectorXd& u) {
  const FeMesh& mesh = model.mesh();
  StressField field;
  field.element.setZero(mesh.n_elements(), 3);
  field.nodal.setZero(mesh.n_nodes(), 3);
  Eigen::VectorXd count = Eigen::VectorXd::Zero(mesh.n_nodes());
  for (int e = 0; e < mesh.n_elements(); ++e) {
    field.element.row(e) = element_stress(model, u, e, 1.0 / 3.0, 1.0 / 3.0).transpose();
    for (int k = 0; k < mesh.nodes_per_element(); ++k) {
      const auto r = node_natural_coordinates(mesh.order, k);
      const int n = mesh.elements(e, k);
      field.nodal.row(n) += element_stress(model, u, e, r[0], r[1]).transpose();
      count(n) += 1.0;
    }
  }
  field.von_mises_nodal.resize(mesh.n_nodes());
  const Elastic2D& mat = model.material();
  for (int n = 0; n < mesh.n_nodes(); ++n) {
    if (count(n) > 0) field.nodal.row(n) /= count(n);
    field.von_mises_nodal(n) = mat.von_mises(field.nodal(n, 0), field.nodal(n, 1), field.nodal(n, 2));
  }
  return field;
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
