// Zienkiewicz's SS22 single-step scheme for M u'' + C u' + K u = F (the seed paper, eqs. 2-4;
// Zienkiewicz & Taylor vol. 1, ch. 18):
//   S alpha = F_avg - C v_n - K (u_n + theta1 dt v_n),
//   S = M + theta1 dt C + theta2 dt^2 / 2 K, factorized once per dt,
//   u_{n+1} = u_n + dt v_n + dt^2 / 2 alpha,   v_{n+1} = v_n + dt alpha.
// With theta1 = theta2 = 1/2 it is Newmark's average acceleration rule: unconditionally stable,
// second-order accurate, no numerical damping, and the discrete energy balance is exact.
#pragma once

#include <Eigen/Core>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>

#include <memory>

namespace iw {

class Ss22 {
 public:
  using SparseMatrix = Eigen::SparseMatrix<double>;
  /// `damping` may be null (no C terms). Throws SolverError when S cannot be factorized.
  Ss22(const SparseMatrix& mass, const SparseMatrix* damping, const SparseMatrix& stiffness,
       double dt, double theta1 = 0.5, double theta2 = 0.5);

  /// Advances (u, v) by one step under the step-averaged load `force_avg`; returns alpha, the
  /// step's mean acceleration.
  const Eigen::VectorXd& step(Eigen::VectorXd& u, Eigen::VectorXd& v,
                              const Eigen::VectorXd& force_avg);

  double dt() const { return dt_; }

 private:
  const SparseMatrix& mass_;
  const SparseMatrix* damping_;
  const SparseMatrix& stiffness_;
  double dt_, theta1_, theta2_;
  Eigen::SimplicialLDLT<SparseMatrix> solver_;
  Eigen::VectorXd alpha_, rhs_, work_, product_;
};

}  // namespace iw
