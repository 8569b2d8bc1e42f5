// Zienkiewicz's SS22 single-step scheme for M u'' + C u' + K u = F (Teixeira et al., eqs. 2-4;
// Zienkiewicz & Taylor vol. 1, ch. 18):
//   S alpha = F_avg - C v_n - K (u_n + theta1 dt v_n),
//   S = M + theta1 dt C + theta2 dt^2 / 2 K, factorized once per dt,
//   u_{n+1} = u_n + dt v_n + dt^2 / 2 alpha,   v_{n+1} = v_n + dt alpha.
// With theta1 = theta2 = 1/2 it is Newmark's average acceleration rule: unconditionally stable,
// second-order accurate, no numerical damping, and the discrete energy balance is exact.
//
// Two implementations of the same step (docs/design.md, "Time integration"):
//  - Path::blocked (the default): the unknowns grouped in pairs (the two DOFs of a node, found
//    from the matrix pattern; a lone DOF is paired with an inert one), the pairs ordered by
//    approximate minimum degree, S factorized as L D L' and L, K and C kept as 2 x 2 blocks;
//    each step is a forward block sweep (taking the block rows of K and C as it goes) and a
//    backward one (updating u and v block by block), on two-wide vectors.
//  - Path::reference: Eigen's SimplicialLDLT on S and Eigen's sparse products (the earlier
//    implementation, kept bit for bit as the reference for tests and benchmarks).
// Both solve the same system; they sum in different orders, so they agree to round-off.
#pragma once

#include <Eigen/Core>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>

#include <memory>
#include <vector>

namespace iw {

class Ss22 {
 public:
  using SparseMatrix = Eigen::SparseMatrix<double>;
  enum class Path { blocked, reference };

  /// `damping` may be null (no C terms). The matrices are referenced, not copied, by the
  /// reference path (they must outlive the object); the blocked path keeps its own copy.
  /// Throws SolverError when S cannot be factorized.
  Ss22(const SparseMatrix& mass, const SparseMatrix* damping, const SparseMatrix& stiffness,
       double dt, double theta1 = 0.5, double theta2 = 0.5, Path path = Path::blocked);
  ~Ss22();
  Ss22(const Ss22&) = delete;
  Ss22& operator=(const Ss22&) = delete;

  /// Advances (u, v) by one step under the step-averaged load `force_avg`; returns alpha, the
  /// step's mean acceleration. Allocates nothing once the sizes are set.
  const Eigen::VectorXd& step(Eigen::VectorXd& u, Eigen::VectorXd& v,
                              const Eigen::VectorXd& force_avg);

  /// Solves S x = rhs with the effective matrix S = M + theta1 dt C + theta2 dt^2/2 K (free-DOF
  /// vectors). Uses a scratch buffer of the object: not to be called concurrently on one object.
  void solve_effective(const Eigen::VectorXd& rhs, Eigen::VectorXd& x) const;

  double dt() const { return dt_; }
  Path path() const { return path_; }

 private:
  struct Blocked;
  const SparseMatrix& mass_;
  const SparseMatrix* damping_;
  const SparseMatrix& stiffness_;
  double dt_, theta1_, theta2_;
  Path path_;
  Eigen::SimplicialLDLT<SparseMatrix> solver_;   // reference path only
  std::unique_ptr<Blocked> blocked_;             // blocked path only
  Eigen::VectorXd alpha_, rhs_, work_, product_;
};

}  // namespace iw
