// Pinballs (see pinballs.h).
#include "core/coupling/pinballs.h"

#include "core/error.h"
#include "core/fem/elements.h"

#include <Eigen/LU>

#include <algorithm>

#include <map>
#include <utility>

namespace iw {
namespace {

Eigen::MatrixXd corners(const FeMesh& mesh, int e) {
  Eigen::MatrixXd xy(3, 2);
  for (int c = 0; c < 3; ++c) xy.row(c) = mesh.nodes.row(mesh.elements(e, c));
  return xy;
}

}  // namespace

PinballLayout::PinballLayout(const FeMesh& mesh, int per_edge, int body)
    : mesh_(mesh), body_(body), part_(mesh_parts(mesh)) {
  if (per_edge < 1) throw InputError("coupling.pinballs_per_edge must be >= 1");
  for (int p : part_) n_parts_ = std::max(n_parts_, p + 1);
  // Element of each corner pair.
  std::map<std::pair<int, int>, int> owner;
  for (int e = 0; e < mesh.n_elements(); ++e)
    for (int c = 0; c < 3; ++c) {
      int a = mesh.elements(e, c), b = mesh.elements(e, (c + 1) % 3);
      if (a > b) std::swap(a, b);
      owner[{a, b}] = e;
    }
  const Eigen::MatrixXi edges = boundary_edges(mesh);
  const int npe = mesh.nodes_per_element();
  // The edge that starts where each edge ends (the boundary is closed loops, body on the left).
  std::map<int, Eigen::Index> starting;
  for (Eigen::Index r = 0; r < edges.rows(); ++r) starting[edges(r, 0)] = r;
  for (Eigen::Index r = 0; r < edges.rows(); ++r) {
    const int a = edges(r, 0), b = edges(r, 1);
    const int e = owner.at({std::min(a, b), std::max(a, b)});
    const Eigen::Vector2d pa = mesh.nodes.row(a).transpose(), pb = mesh.nodes.row(b).transpose();
    const double length = (pb - pa).norm();
    const Eigen::Vector2d along = (pb - pa) / length;
    const Eigen::Vector2d inward(-along.y(), along.x());   // the body lies on the left
    const double radius = length / (2.0 * per_edge);
    const Eigen::MatrixXd xy = corners(mesh, e);
    Eigen::MatrixXd all_xy(npe, 2);
    for (int c = 0; c < npe; ++c) all_xy.row(c) = mesh.nodes.row(mesh.elements(e, c));
    for (int k = 0; k < per_edge; ++k) {
      const Eigen::Vector2d centre =
          pa + (k + 0.5) * (length / per_edge) * along + radius * inward;
      const std::array<double, 2> nat = natural_coordinates(xy, centre);
      Eigen::VectorXd n;
      Eigen::MatrixXd dn;
      shape_functions(mesh.order, nat[0], nat[1], n, dn);
      const Eigen::Matrix2d jac = dn.transpose() * all_xy;   // J(a, b) = d x_b / d xi_a
      element_.push_back(e);
      radius_.push_back(radius);
      face_normal_.push_back(-inward);
      // Neighbours: along the edge, and across its ends the last pinball of the edge ending at
      // a and the first of the edge starting at b (pinballs are laid edge by edge).
      const int self = static_cast<int>(r) * per_edge + k;
      int left = self - 1, right = self + 1;
      if (k == 0) {
        left = -1;
        for (Eigen::Index q = 0; q < edges.rows(); ++q)
          if (edges(q, 1) == a) left = static_cast<int>(q) * per_edge + per_edge - 1;
      }
      if (k + 1 == per_edge) {
        const auto it = starting.find(b);
        right = it == starting.end() ? -1 : static_cast<int>(it->second) * per_edge;
      }
      left_.push_back(left);
      right_.push_back(right);
      n_centre_.push_back(n);
      dn_centre_.push_back(dn * jac.transpose().inverse());
    }
  }
}

Eigen::Vector2d PinballLayout::reference_centre(std::size_t k) const {
  Eigen::Vector2d p = Eigen::Vector2d::Zero();
  const int e = element_[k];
  for (Eigen::Index c = 0; c < n_centre_[k].size(); ++c)
    p += n_centre_[k](c) * mesh_.nodes.row(mesh_.elements(e, c)).transpose();
  return p;
}

std::vector<int> PinballLayout::nodes(std::size_t k) const {
  std::vector<int> out;
  for (int c = 0; c < mesh_.nodes_per_element(); ++c) out.push_back(mesh_.elements(element_[k], c));
  return out;
}

Pinballs PinballLayout::initial() const {
  Pinballs p;
  const std::size_t n = size();
  p.x.resize(n);
  p.y.resize(n);
  p.vx.assign(n, 0.0);
  p.vy.assign(n, 0.0);
  p.omega.assign(n, 0.0);
  p.radius = radius_;
  p.body.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    p.body[k] = body(k);
    const Eigen::Vector2d c = reference_centre(k);
    p.x[k] = c.x();
    p.y[k] = c.y();
  }
  return p;
}

void PinballLayout::add_faces(Pinballs& p) const {
  const std::size_t n = size();
  p.face_nx.resize(n);
  p.face_ny.resize(n);
  p.left = left_;
  p.right = right_;
  p.flat_joint.assign(n, 0);
  // Two neighbours are flat-joined when their faces' normals agree to round-off (pinballs of
  // one edge, or of collinear edges of a straight side).
  auto flat = [&](std::size_t k, int q) {
    return q >= 0 && face_normal_[k].dot(face_normal_[static_cast<std::size_t>(q)]) > 1.0 - 1e-9;
  };
  for (std::size_t k = 0; k < n; ++k) {
    p.face_nx[k] = face_normal_[k].x();
    p.face_ny[k] = face_normal_[k].y();
    if (flat(k, left_[k])) p.flat_joint[k] |= 1;
    if (flat(k, right_[k])) p.flat_joint[k] |= 2;
  }
}

void PinballLayout::kinematics(const Eigen::VectorXd& u, const Eigen::VectorXd& v,
                               Pinballs& out) const {
  for (std::size_t k = 0; k < size(); ++k) {
    const int e = element_[k];
    const Eigen::VectorXd& n = n_centre_[k];
    const Eigen::MatrixXd& dn = dn_centre_[k];
    double x = 0.0, y = 0.0, vx = 0.0, vy = 0.0, curl = 0.0;
    for (Eigen::Index c = 0; c < n.size(); ++c) {
      const int node = mesh_.elements(e, c);
      x += n(c) * (mesh_.nodes(node, 0) + u(2 * node));
      y += n(c) * (mesh_.nodes(node, 1) + u(2 * node + 1));
      vx += n(c) * v(2 * node);
      vy += n(c) * v(2 * node + 1);
      curl += dn(c, 0) * v(2 * node + 1) - dn(c, 1) * v(2 * node);
    }
    out.x[k] = x;
    out.y[k] = y;
    out.vx[k] = vx;
    out.vy[k] = vy;
    out.omega[k] = 0.5 * curl;
  }
}

Eigen::VectorXd PinballLayout::weights_at(std::size_t k, const Eigen::Vector2d& point) const {
  const std::array<double, 2> nat = natural_coordinates(corners(mesh_, element_[k]), point);
  Eigen::VectorXd n;
  Eigen::MatrixXd dn;
  shape_functions(mesh_.order, nat[0], nat[1], n, dn);
  return n;
}

void PinballLayout::scatter_force(std::size_t k, const Eigen::Vector2d& force, double moment,
                                  Eigen::VectorXd& f) const {
  // The transpose of the kinematics: the centre moves with N_i(c), the spin is
  // 1/2 sum (dN_i/dx v_iy - dN_i/dy v_ix). Applying the force at the contact point's material
  // point instead would make the body's work differ from the DEM's by force . (grad v) arm, the
  // work of the element's strain rate over the pinball radius: measured, 4-7 % of the rock's
  // energy in a stiff impact, whatever the step.
  const int e = element_[k];
  const Eigen::VectorXd& nc = n_centre_[k];
  const Eigen::MatrixXd& dn = dn_centre_[k];
  for (Eigen::Index c = 0; c < nc.size(); ++c) {
    const int node = mesh_.elements(e, c);
    f(2 * node) += nc(c) * force.x() - 0.5 * moment * dn(c, 1);
    f(2 * node + 1) += nc(c) * force.y() + 0.5 * moment * dn(c, 0);
  }
}

EdgeLayout::EdgeLayout(const FeMesh& mesh, int body) : mesh_(mesh), body_(body) {
  const std::vector<int> part = mesh_parts(mesh);
  std::vector<int> node_part(static_cast<std::size_t>(mesh.n_nodes()), 0);
  for (int e = 0; e < mesh.n_elements(); ++e)
    for (Eigen::Index c = 0; c < mesh.elements.cols(); ++c)
      node_part[static_cast<std::size_t>(mesh.elements(e, c))] = part[static_cast<std::size_t>(e)];
  const Eigen::MatrixXi edges = boundary_edges(mesh);
  std::map<int, Eigen::Index> from;   // start node -> edge row
  for (Eigen::Index r = 0; r < edges.rows(); ++r) from[edges(r, 0)] = r;
  std::vector<char> used(static_cast<std::size_t>(edges.rows()), 0);
  for (Eigen::Index r0 = 0; r0 < edges.rows(); ++r0) {
    if (used[static_cast<std::size_t>(r0)]) continue;
    std::vector<int> loop;
    Eigen::Index r = r0;
    while (!used[static_cast<std::size_t>(r)]) {
      used[static_cast<std::size_t>(r)] = 1;
      loop.push_back(edges(r, 0));
      if (mesh.order == 2) loop.push_back(edges(r, 2));
      const auto next = from.find(edges(r, 1));
      if (next == from.end())
        throw InputError("mesh: the boundary is not a set of closed loops (node " +
                         std::to_string(edges(r, 1)) + " ends an edge and starts none)");
      r = next->second;
    }
    loop_part_.push_back(node_part[static_cast<std::size_t>(loop.front())]);
    loops_.push_back(std::move(loop));
  }
}

FeEdges EdgeLayout::initial() const {
  FeEdges e;
  for (std::size_t l = 0; l < loops_.size(); ++l) {
    const std::vector<int>& loop = loops_[l];
    RigidPolyline line;
    line.closed = true;
    line.boundary = body_ + loop_part_[l];
    for (int node : loop) line.points.emplace_back(mesh_.nodes(node, 0), mesh_.nodes(node, 1));
    e.lines.push_back(std::move(line));
    e.velocity.emplace_back(loop.size(), Eigen::Vector2d::Zero());
  }
  return e;
}

void EdgeLayout::kinematics(const Eigen::VectorXd& u, const Eigen::VectorXd& v,
                               FeEdges& out) const {
  for (std::size_t l = 0; l < loops_.size(); ++l)
    for (std::size_t k = 0; k < loops_[l].size(); ++k) {
      const int node = loops_[l][k];
      out.lines[l].points[k] = Eigen::Vector2d(mesh_.nodes(node, 0) + u(2 * node),
                                               mesh_.nodes(node, 1) + u(2 * node + 1));
      out.velocity[l][k] = Eigen::Vector2d(v(2 * node), v(2 * node + 1));
    }
}

void EdgeLayout::scatter_force(const EdgeForce& f, double factor, Eigen::VectorXd& out) const {
  const std::vector<int>& loop = loops_[f.line];
  const std::size_t a = static_cast<std::size_t>(f.segment);
  const int na = loop[a], nb = loop[(a + 1) % loop.size()];
  out(2 * na) += factor * (1.0 - f.s) * f.force.x();
  out(2 * na + 1) += factor * (1.0 - f.s) * f.force.y();
  out(2 * nb) += factor * f.s * f.force.x();
  out(2 * nb + 1) += factor * f.s * f.force.y();
}

}  // namespace iw
