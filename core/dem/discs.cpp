// Discs: structure-of-arrays storage of the DEM particles (docs/design.md, dem/).
#include "core/dem/discs.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "core/error.h"

namespace iw {

namespace {

void require_positive(const char* name, double value, const char* unit) {
  // !(value > 0) also rejects NaN.
  if (!(value > 0.0) || !std::isfinite(value)) {
    throw InputError(std::string("disc ") + name + ": must be > 0 (got " + std::to_string(value) +
                     ", unit " + unit + ")");
  }
}

}  // namespace

std::size_t Discs::add_disc(double x0, double y0, double r, double rho, double t, int mat,
                            double block_width) {
  require_positive("radius", r, "m");
  require_positive("density", rho, "kg/m^3");
  require_positive("thickness", t, "m");
  if (mat < 0) {
    throw InputError("disc material: must be >= 0 (got " + std::to_string(mat) + ")");
  }
  const bool block = block_width > 0.0;
  const double m = block ? rho * (4.0 / 3.0) * std::numbers::pi * r * r * r * t / block_width
                         : rho * std::numbers::pi * r * r * t;
  x.push_back(x0);
  y.push_back(y0);
  vx.push_back(0.0);
  vy.push_back(0.0);
  theta.push_back(0.0);
  omega.push_back(0.0);
  fx.push_back(0.0);
  fy.push_back(0.0);
  torque.push_back(0.0);
  radius.push_back(r);
  mass.push_back(m);
  // A solid cylinder about its axis; a solid sphere about a diameter.
  inertia.push_back((block ? 0.4 : 0.5) * m * r * r);
  material.push_back(mat);
  return x.size() - 1;
}

void Discs::clear_forces() {
  std::fill(fx.begin(), fx.end(), 0.0);
  std::fill(fy.begin(), fy.end(), 0.0);
  std::fill(torque.begin(), torque.end(), 0.0);
}

}  // namespace iw
