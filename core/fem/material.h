// Isotropic linear elasticity in 2D: plane stress (thin plate of thickness t) or plane strain
// (long body, t is the length of the slice). Zienkiewicz & Taylor vol. 1, ch. 6.
#pragma once

#include "core/fem/body_options.h"

#include <Eigen/Core>

namespace iw {

struct Elastic2D {
  double youngs_modulus = 0.0;   ///< E [Pa]
  double poisson_ratio = 0.0;    ///< nu [-]
  double density = 0.0;          ///< rho [kg/m^3]
  double thickness = 1.0;        ///< t [m]
  PlaneModel plane = PlaneModel::stress;

  /// Constitutive matrix D, stress (sxx, syy, sxy) = D (exx, eyy, gxy) [Pa].
  Eigen::Matrix3d elasticity_matrix() const;
  /// Out-of-plane stress: 0 in plane stress, nu (sxx + syy) in plane strain [Pa].
  double sigma_zz(double sxx, double syy) const;
  /// von Mises equivalent stress including sigma_zz [Pa].
  double von_mises(double sxx, double syy, double sxy) const;
  /// Throws InputError when E <= 0, rho <= 0, t <= 0 or nu outside [0, 0.5).
  void check() const;
};

}  // namespace iw
