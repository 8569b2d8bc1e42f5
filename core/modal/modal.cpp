// Shift-invert Lanczos for the generalized symmetric eigenproblem. The shift sigma < 0 makes
// K - sigma M positive definite, so a sparse Cholesky (LDL') factorization serves; Spectra's
// default operator would use a general sparse LU.
#include "core/modal/modal.h"

#include "core/error.h"

#include <Eigen/SparseCholesky>
#include <Spectra/MatOp/SparseSymMatProd.h>
#include <Spectra/SymGEigsShiftSolver.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>

namespace iw {
namespace {

/// y = (K - sigma M)^{-1} x, the operator Spectra's shift-invert mode asks for.
class CholeskyShiftInvert {
 public:
  using Scalar = double;
  CholeskyShiftInvert(const Eigen::SparseMatrix<double>& k, const Eigen::SparseMatrix<double>& m)
      : k_(k), m_(m) {}
  Eigen::Index rows() const { return k_.rows(); }
  Eigen::Index cols() const { return k_.cols(); }
  void set_shift(double sigma) {
    solver_.compute(k_ - sigma * m_);
    if (solver_.info() != Eigen::Success)
      throw SolverError("modal analysis: K - sigma M could not be factorized");
  }
  void perform_op(const double* x_in, double* y_out) const {
    Eigen::Map<const Eigen::VectorXd> x(x_in, rows());
    Eigen::Map<Eigen::VectorXd> y(y_out, rows());
    y = solver_.solve(x);
  }

 private:
  const Eigen::SparseMatrix<double>& k_;
  const Eigen::SparseMatrix<double>& m_;
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver_;
};

}  // namespace

ModalResult lowest_modes(const Eigen::SparseMatrix<double>& stiffness,
                         const Eigen::SparseMatrix<double>& mass, int n_modes) {
  const Eigen::Index n = stiffness.rows();
  if (n_modes < 1 || n_modes >= n)
    throw InputError("modal analysis: modes = " + std::to_string(n_modes) +
                     " must be between 1 and the number of free DOFs - 1 (" +
                     std::to_string(n - 1) + ")");
  // Scale of the eigenvalues: trace(K)/trace(M) is of the order of the highest omega^2; a shift
  // of -1e-8 of it sits below every physical mode but keeps K - sigma M regular.
  const double scale = stiffness.diagonal().sum() / mass.diagonal().sum();
  const double sigma = -1e-8 * scale;
  CholeskyShiftInvert op(stiffness, mass);
  Spectra::SparseSymMatProd<double> bop(mass);
  const Eigen::Index ncv = std::min<Eigen::Index>(n, std::max<Eigen::Index>(2 * n_modes + 1, 20));
  Spectra::SymGEigsShiftSolver<CholeskyShiftInvert, Spectra::SparseSymMatProd<double>,
                               Spectra::GEigsMode::ShiftInvert>
      solver(op, bop, n_modes, ncv, sigma);
  solver.init();
  solver.compute(Spectra::SortRule::LargestMagn, 2000, 1e-12);
  if (solver.info() != Spectra::CompInfo::Successful)
    throw SolverError("modal analysis: the eigensolver did not converge; ask for fewer modes");
  const Eigen::VectorXd lambda = solver.eigenvalues();
  const Eigen::MatrixXd vectors = solver.eigenvectors();
  std::vector<int> order(static_cast<std::size_t>(lambda.size()));
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int a, int b) { return lambda(a) < lambda(b); });
  ModalResult result;
  result.shapes.resize(n, static_cast<Eigen::Index>(order.size()));
  for (std::size_t k = 0; k < order.size(); ++k) {
    const double w = std::sqrt(std::max(0.0, lambda(order[k])));
    result.omega.push_back(w);
    result.frequency_hz.push_back(w / (2.0 * std::numbers::pi));
    Eigen::VectorXd phi = vectors.col(order[k]);
    phi /= std::sqrt(phi.dot(mass * phi));
    result.shapes.col(static_cast<Eigen::Index>(k)) = phi;
  }
  return result;
}

}  // namespace iw
