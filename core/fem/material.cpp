// Plane-stress and plane-strain elasticity matrices and the von Mises stress.
#include "core/fem/material.h"

#include "core/error.h"

#include <cmath>
#include <string>

namespace iw {

Eigen::Matrix3d Elastic2D::elasticity_matrix() const {
  const double e = youngs_modulus;
  const double nu = poisson_ratio;
  Eigen::Matrix3d d = Eigen::Matrix3d::Zero();
  if (plane == PlaneModel::stress) {
    const double c = e / (1.0 - nu * nu);
    d << c, c * nu, 0.0, c * nu, c, 0.0, 0.0, 0.0, c * (1.0 - nu) / 2.0;
  } else {
    const double c = e / ((1.0 + nu) * (1.0 - 2.0 * nu));
    d << c * (1.0 - nu), c * nu, 0.0, c * nu, c * (1.0 - nu), 0.0, 0.0, 0.0,
        c * (1.0 - 2.0 * nu) / 2.0;
  }
  return d;
}

double Elastic2D::sigma_zz(double sxx, double syy) const {
  return plane == PlaneModel::stress ? 0.0 : poisson_ratio * (sxx + syy);
}

double Elastic2D::von_mises(double sxx, double syy, double sxy) const {
  const double szz = sigma_zz(sxx, syy);
  const double j2 = ((sxx - syy) * (sxx - syy) + (syy - szz) * (syy - szz) +
                     (szz - sxx) * (szz - sxx)) / 6.0 + sxy * sxy;
  return std::sqrt(3.0 * j2);
}

void Elastic2D::check() const {
  auto bad = [](const std::string& what) { throw InputError("material: " + what); };
  if (!(youngs_modulus > 0.0)) bad("E must be > 0 Pa, got " + std::to_string(youngs_modulus));
  if (!(density > 0.0)) bad("rho must be > 0 kg/m3, got " + std::to_string(density));
  if (!(thickness > 0.0)) bad("thickness must be > 0 m, got " + std::to_string(thickness));
  if (!(poisson_ratio >= 0.0 && poisson_ratio < 0.5))
    bad("nu must be in [0, 0.5), got " + std::to_string(poisson_ratio));
}

}  // namespace iw
