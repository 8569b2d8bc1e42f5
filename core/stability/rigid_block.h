// The wall as a rigid block on its foundation (docs/design-checks.md, "Stability"): its section
// properties, the classical static checks of a gravity wall under a resultant load, and its
// response to the rocks' load history as a sliding block (Newmark 1965) and as a rocking block
// (Housner 1963). Plain data and pure functions, so that each result can be checked by hand.
//
// Frame: x to the right, y up, the base flat at y = y_base between x_left and x_right. Loads are
// WallLoadHistory resultants (core/stability/wall_load.h). Masses, weights and loads are per the FE
// body's thickness, as the FE has them.
#pragma once

#include "core/stability/wall_load.h"

#include <string>

namespace iw {

struct FeMesh;

struct RigidBlock {
  double mass = 0.0;        ///< [kg]
  double xc = 0.0, yc = 0.0;   ///< centroid [m]
  double inertia_c = 0.0;   ///< polar moment of inertia about the centroid [kg m^2]
  double x_left = 0.0, x_right = 0.0, y_base = 0.0;   ///< the base's corners [m]
  double thickness = 1.0;   ///< [m] (base pressures are per area)
  double g = 9.81;          ///< [m/s^2]
  [[nodiscard]] double weight() const { return mass * g; }
  [[nodiscard]] double base_width() const { return x_right - x_left; }
};

/// The block of an FE body of uniform `density` and `thickness`, from its elements (corner
/// nodes: straight-sided), standing on its lowest nodes: the base is the x-extent of the nodes
/// within `base_tolerance` of the lowest y. Throws InputError for an empty mesh.
RigidBlock rigid_block_of(const FeMesh& mesh, double density, double thickness, double g,
                          double base_tolerance = 1e-9);

/// A load history of one horizontal impulse `jx` [N s] at height `y` over [0, pulse], then no
/// load in rows of `row` until `t_end` (the validation rows' input).
WallLoadHistory single_impulse(double jx, double y, double pulse, double row, double t_end);

/// A steady load: the resultant with its moment sums (as a WallLoadHistory row).
struct ResultantLoad {
  double fx = 0.0, fy = 0.0, y_fx = 0.0, x_fy = 0.0;   ///< [N], [N m]
};
/// The mean of the rows of `h` that end within (t_end - window, t_end], weighted by their
/// interval: the load of the rocks at rest at the end of a run. `spread` (may be null) gets the
/// largest |fx - mean fx| over those rows [N]. Zero for an empty history.
ResultantLoad mean_load_at_end(const WallLoadHistory& h, double window, double* spread = nullptr);

/// The classical static checks of a gravity wall under its weight and a load (retaining-wall
/// practice): overturning about the toe, sliding at the base, the resultant's place on the base
/// and the base pressure, with a linear (no tension) pressure distribution.
struct StaticStability {
  int toe_side = 1;             ///< +1: the toe is the right corner (the load pushes to +x)
  double x_toe = 0.0;           ///< [m]
  double normal = 0.0;          ///< N = W - fy, the base's normal force [N]
  double horizontal = 0.0;      ///< |fx| [N]
  double resisting = 0.0;       ///< moment about the toe of the weight and the load's vertical part [N m]
  double overturning = 0.0;     ///< moment about the toe of the load's horizontal part [N m]
  double fs_overturning = 0.0;  ///< resisting / overturning (1e30 without an overturning moment)
  double fs_sliding = 0.0;      ///< mu N / |fx| (1e30 without a horizontal load)
  double from_toe = 0.0;        ///< where the resultant crosses the base, from the toe [m]
  double eccentricity = 0.0;    ///< from the base's centre, toward the toe positive [m]
  double q_max = 0.0, q_min = 0.0;   ///< base pressure [Pa] (q_max infinite when from_toe <= 0)
};
StaticStability static_stability(const RigidBlock& b, const ResultantLoad& load, double mu);

/// A Coulomb sliding block (Newmark 1965): M a = fx(t) - sign(v) mu N(t), N = W - fy(t), sticking
/// while |fx| <= mu N at rest. Each row's load is constant over its interval, and the motion is
/// integrated exactly for such a load.
struct SlidingResponse {
  double max_displacement = 0.0;     ///< largest |x| [m]
  double final_displacement = 0.0;   ///< signed, at the end [m]
  double max_velocity = 0.0;         ///< largest |v| [m/s]
  double time_of_max = 0.0;          ///< [s]
  double first_slip = -1.0;          ///< when it first slid [s] (-1: never)
};
SlidingResponse coulomb_sliding(const RigidBlock& b, const WallLoadHistory& h, double mu);

/// Housner's rocking block: the block turns about the base corner it tips over, theta > 0 about
/// the right corner (toward +x), theta < 0 about the left one:
///   I_C theta'' = T_C(t) - W R_C sin(alpha_C - |theta|)   (signs as the side's)
/// with I_C, R_C, alpha_C of the block about that corner and T_C the load's moment about it,
/// taken on the block's reference position (small rotations). It uplifts when T_C exceeds
/// W R_C sin alpha_C; landing on the other corner keeps the angular momentum about it
/// (Housner's impact: for a rectangle omega' / omega = 1 - 3/2 sin^2 alpha); it overturns when
/// |theta| reaches alpha_C. The toe is assumed to hold (no sliding while it rocks).
struct RockingResponse {
  double max_rotation = 0.0;    ///< largest |theta| [rad]
  double max_right = 0.0, max_left = 0.0;   ///< largest rotation about each corner [rad]
  double time_of_max = 0.0;     ///< [s]
  double first_uplift = -1.0;   ///< [s] (-1: never)
  int impacts = 0;              ///< landings from one corner onto the other
  bool overturned = false;
  double overturned_at = -1.0;  ///< [s]
  double alpha_right = 0.0, alpha_left = 0.0;   ///< the tipping angles about each corner [rad]
  double uplift_right = 0.0, uplift_left = 0.0; ///< the moments that uplift it [N m]
  bool truncated = false;       ///< a row's landings outran the step guard (its rest skipped)
};

/// The factor on the rocks' impulses that would just overturn the block, from its largest
/// rotations: about a corner with tipping angle alpha, reaching theta from rest on the base
/// takes W R (cos(alpha - theta) - cos alpha) and overturning W R (1 - cos alpha); for one short
/// impulse from rest the energy grows with the impulse squared, so the factor is
/// sqrt((1 - cos alpha) / (cos(alpha - theta) - cos alpha)), the smaller over the two corners
/// (1 when it overturned; 1e30 when it never lifted).
double rocking_impulse_factor(const RockingResponse& r);
/// `max_step`: the longest integration step [s] (RK4; rows are split to it).
RockingResponse housner_rocking(const RigidBlock& b, const WallLoadHistory& h,
                                double max_step = 1e-4);

/// The angular velocity ratio of a landing from the corner `from_right` onto the other one:
/// (I_G + M (G - C_new).(G - C_old)) / I_C_new.
double rocking_impact_ratio(const RigidBlock& b, bool from_right);

}  // namespace iw
