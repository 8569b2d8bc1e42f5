// DEM validation cases (docs/validation.md, "Rocks (DEM)") as functions returning the measured
// figure, shared by `impactwall validate` and the tests.
#pragma once

#include "workflows/validation.h"

#include <string>

namespace iw {

/// Rebound speed ratio of a disc (r = 0.1 m, granite) thrown at a rigid floor at 2 m/s, no
/// gravity, k_n = 1e7 N/m, dt = `dt_fraction` of the critical step. `phase` in [0, 1) moves the
/// start up by that fraction of the distance one step covers, which moves the touch within a
/// step by as much.
double dem_floor_restitution(double e_n, double dt_fraction = 0.005, double phase = 0.0);

/// The smallest and largest dem_floor_restitution() over `phases` evenly spread onset phases.
struct RestitutionRange {
  double lowest = 0.0, highest = 0.0;
};
RestitutionRange dem_floor_restitution_range(double e_n, double dt_fraction, int phases);

/// The first rebound of a disc dropped on a floor, run as a user runs the scene (its own
/// stiffness and time step, through DemAnalysis): the speeds just before the touch and just
/// after the parting, taken from the run's disc states and carried ballistically (exact for the
/// scheme under constant gravity) to the height where the disc meets the floor.
struct DropRebound {
  double impact_speed = 0.0, rebound_speed = 0.0;   ///< [m/s]
  double requested = 0.0;   ///< the floor's e_n (a boundary's properties govern its contacts)
  double dt_fraction = 0.0; ///< the run's dt / dt_crit
};
/// Throws InputError when the scene is not one disc dropped on one boundary under gravity.
DropRebound sample_drop_rebound(const std::string& scene_path);

/// Two equal discs head on at 3 m/s each: measured restitution, and the largest drift of the
/// total linear momentum during the impact relative to one disc's momentum.
struct HeadOnOutcome {
  double restitution = 0.0;
  double momentum_drift = 0.0;
};
HeadOnOutcome dem_head_on(double e_n, double dt_fraction = 0.005);

/// Disc released on a 30 degree incline (mu for disc and slope): acceleration along the slope
/// [m/s^2] between t = 0.3 s and 0.8 s, and omega r / v of the speed gained (1 = rolling).
struct InclineOutcome {
  double acceleration = 0.0;
  double spin_ratio = 0.0;
};
InclineOutcome dem_incline(double mu);

/// Distance [m] a disc rolling at v0 on flat ground with rolling resistance mu_r travels before
/// it stops; also the ledger's balance error at the end.
double dem_rolling_stop_distance(double mu_r, double v0, double* balance_error = nullptr);

/// A disc (r 0.1 m, 3 m/s, no spin) striking a rigid floor at `angle_deg` from it, the floor
/// with e_n 0.5, friction mu and tangential restitution R_t = r_t: the centre's tangential and
/// normal velocity after over before, and the spin it leaves with [rad/s].
struct TangentialRebound {
  double tangential_ratio = 0.0, normal_ratio = 0.0, spin = 0.0;
};
TangentialRebound dem_tangential_rebound(double r_t, double angle_deg, double mu,
                                         double dt_fraction);

/// Appends the DEM rows to `report`: restitution (floor, head on) for e_n = 0.1, 0.5, 0.9
/// within 1 %, momentum to 1e-12, at 0.005 dt_crit and at the step a user gets (the default
/// safety times dt_crit); the floor's worst onset phase at that step within 1.5 %; the
/// rebound of the disc_drop sample from `samples_dir` within 1 %; incline rolling and sliding
/// within 1 %, rolling-resistance stopping distance within 1 %; R_t at 30 and 60 degrees,
/// sticking and at the Coulomb limit, within 2 %.
void append_dem_validation(ValidationReport& report, const std::string& samples_dir);

}  // namespace iw
