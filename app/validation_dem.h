// DEM validation cases (docs/validation.md, "Rocks (DEM)") as functions returning the measured
// figure, shared by `impactwall validate` and the tests.
#pragma once

#include "app/validation.h"

namespace iw {

/// Rebound speed ratio of a disc (r = 0.1 m, granite) thrown at a rigid floor at 2 m/s, no
/// gravity, k_n = 1e7 N/m, dt = `dt_fraction` of the critical step.
double dem_floor_restitution(double e_n, double dt_fraction = 0.005);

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

/// Appends the DEM rows to `report`: restitution (floor, head on) for e_n = 0.1, 0.5, 0.9
/// within 1 %, momentum to 1e-12, incline rolling and sliding within 1 %, rolling-resistance
/// stopping distance within 1 %.
void append_dem_validation(ValidationReport& report);

}  // namespace iw
