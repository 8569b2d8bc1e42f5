// Discs: the particles of the DEM half, held as a structure of arrays (ARCHITECTURE.md, dem/;
// seed section 3). Every other part refers to a disc by its index, never by pointer, so that the
// arrays can grow and be handed whole to the contact search (CellGrid) and to the integrator.
// A disc is a cylinder of thickness t seen end-on: m = rho pi r^2 t, I = m r^2 / 2.
#pragma once

#include <cstddef>
#include <vector>

namespace iw {

/// All discs of a scene, one entry per disc in every array (same index = same disc).
/// Angles are counter-clockwise positive; forces and torques are the accumulators of the current
/// step (the integrator zeroes them with clear_forces()).
struct Discs {
  std::vector<double> x;        ///< centre x [m]
  std::vector<double> y;        ///< centre y [m]
  std::vector<double> vx;       ///< centre velocity x [m/s]
  std::vector<double> vy;       ///< centre velocity y [m/s]
  std::vector<double> theta;    ///< rotation angle, counter-clockwise [rad]
  std::vector<double> omega;    ///< angular velocity, counter-clockwise [rad/s]
  std::vector<double> fx;       ///< force accumulator x [N]
  std::vector<double> fy;       ///< force accumulator y [N]
  std::vector<double> torque;   ///< torque accumulator about the centre, counter-clockwise [N m]
  std::vector<double> radius;   ///< radius [m]
  std::vector<double> mass;     ///< mass, rho pi r^2 t [kg]
  std::vector<double> inertia;  ///< polar moment of inertia about the centre, m r^2 / 2 [kg m^2]
  std::vector<int> material;    ///< index into the scene's material table [-]

  /// Appends a disc at rest with centre (x, y) [m], radius r [m], density rho [kg/m^3],
  /// thickness t [m] and a material index; returns its index. Throws InputError if r, rho or t
  /// is not a positive finite number or the material index is negative.
  std::size_t add_disc(double x, double y, double r, double rho, double t, int material);

  /// Number of discs.
  [[nodiscard]] std::size_t size() const { return x.size(); }

  /// Zeroes fx, fy and torque (start of a force evaluation).
  void clear_forces();
};

}  // namespace iw
