// SS22: one factorization per dt, one back-substitution per step.
#include "core/time/ss22.h"

#include "core/error.h"

namespace iw {

Ss22::Ss22(const SparseMatrix& mass, const SparseMatrix* damping, const SparseMatrix& stiffness,
           double dt, double theta1, double theta2)
    : mass_(mass), damping_(damping), stiffness_(stiffness), dt_(dt), theta1_(theta1),
      theta2_(theta2) {
  SparseMatrix s = mass + (0.5 * theta2 * dt * dt) * stiffness;
  if (damping) s += (theta1 * dt) * (*damping);
  solver_.compute(s);
  if (solver_.info() != Eigen::Success)
    throw SolverError(
        "SS22: the effective matrix M + theta1 dt C + theta2 dt^2/2 K could not be factorized "
        "(is the mass matrix positive, and the mesh valid?)");
}

const Eigen::VectorXd& Ss22::step(Eigen::VectorXd& u, Eigen::VectorXd& v,
                                  const Eigen::VectorXd& force_avg) {
  // Eq. (4): M alpha + C (v_n + theta1 dt alpha) + K (u_n + theta1 dt v_n + theta2 dt^2/2 alpha)
  //          = F_avg
  // In place on buffers sized once: no heap allocation per step, and the same operations in
  // the same order as the expression forms (Eigen evaluates `f - K w` as f, then K w
  // scattered into it with factor -1; `r -= C v` through a temporary), so the same bits.
  work_ = u + (theta1_ * dt_) * v;
  rhs_ = force_avg;
  rhs_.noalias() -= stiffness_ * work_;
  if (damping_) {
    product_.noalias() = (*damping_) * v;
    rhs_ -= product_;
  }
  alpha_ = solver_.solve(rhs_);
  u += dt_ * v + (0.5 * dt_ * dt_) * alpha_;
  v += dt_ * alpha_;
  return alpha_;
}

}  // namespace iw
