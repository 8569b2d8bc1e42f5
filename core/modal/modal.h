// Lowest natural modes of K phi = omega^2 M phi by Lanczos with shift-invert (Spectra).
#pragma once

#include <Eigen/Core>
#include <Eigen/SparseCore>

#include <vector>

namespace iw {

struct ModalResult {
  std::vector<double> omega;            ///< [rad/s], ascending
  std::vector<double> frequency_hz;     ///< omega / (2 pi)
  Eigen::MatrixXd shapes;               ///< #dofs by #modes, mass-normalized (phi' M phi = 1)
};

/// `n_modes` lowest modes of the pencil (K, M), both symmetric, M positive definite, K positive
/// semi-definite. A small negative shift keeps the factorization regular when K is singular
/// (free bodies), so rigid-body modes come out as (near-)zero frequencies.
ModalResult lowest_modes(const Eigen::SparseMatrix<double>& stiffness,
                         const Eigen::SparseMatrix<double>& mass, int n_modes);

}  // namespace iw
