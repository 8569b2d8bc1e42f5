// DEM validation cases (see validation_dem.h). Each sets up a DemSystem directly, so that the
// figure measures the engine alone.
#include "workflows/validation_dem.h"

#include "core/contact/contact_laws.h"
#include "core/dem/dem_system.h"
#include "core/error.h"
#include "core/io/scene_loader.h"
#include "core/sim/dem_analysis.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <numbers>
#include <sstream>
#include <string>

namespace iw {
namespace {

constexpr double kRho = 2600.0, kThick = 1.0, kG = 9.81;

std::string fmt(double v) {
  std::ostringstream s;
  s.precision(4);
  s << v;
  return s.str();
}

DemParameters parameters(double k_n, double dt, bool gravity) {
  DemParameters p;
  p.normal_stiffness = k_n;
  p.tangential_stiffness = 2.0 / 7.0 * k_n;
  p.dt = dt;
  if (gravity) p.gravity = Eigen::Vector2d(0.0, -kG);
  return p;
}

RigidPolyline segment(Eigen::Vector2d a, Eigen::Vector2d b) {
  RigidPolyline l;
  l.points = {a, b};
  return l;
}

}  // namespace

double dem_floor_restitution(double e_n, double dt_fraction, double phase) {
  const double k = 1e7;
  const double mass = kRho * std::numbers::pi * 0.1 * 0.1 * kThick;
  const double dt =
      dt_fraction * critical_time_step(k, mass, clipped_damping_ratio_for_restitution(e_n));
  Discs discs;
  discs.add_disc(0.0, 0.2 + phase * 2.0 * dt, 0.1, kRho, kThick, 0);
  discs.vy[0] = -2.0;
  const ContactProperties props{e_n, 0.9, 0.0, 0.0};
  DemSystem sim(discs, {props}, {segment({-1, 0}, {1, 0})}, {props}, parameters(k, dt, false));
  while (sim.discs().vy[0] < 0.0 || sim.n_contacts() > 0) sim.step();
  return sim.discs().vy[0] / 2.0;
}

RestitutionRange dem_floor_restitution_range(double e_n, double dt_fraction, int phases) {
  RestitutionRange r{1e300, -1e300};
  for (int j = 0; j < phases; ++j) {
    const double e = dem_floor_restitution(e_n, dt_fraction, (j + 0.5) / phases);
    r.lowest = std::min(r.lowest, e);
    r.highest = std::max(r.highest, e);
  }
  return r;
}

DropRebound sample_drop_rebound(const std::string& scene_path) {
  const Scene scene = load_scene_file(scene_path);
  if (scene.dem.discs.size() != 1 || scene.dem.boundaries.size() != 1 || !scene.gravity ||
      !scene.transient.enabled)
    throw InputError(scene_path + ": the drop rebound needs one disc, one boundary, gravity and "
                     "a transient");
  DemAnalysis analysis(scene, scene.dem.discs);
  DemSystem& sim = analysis.system();
  const double g = scene.gravity->norm(), r = sim.discs().radius[0];
  DropRebound out;
  out.requested = scene.dem.boundaries[0].e_n;
  out.dt_fraction = analysis.setup().dt / analysis.setup().dt_critical;
  // The floor is the line y = y_floor (the sample's is horizontal); the disc meets it at
  // y = y_floor + r. Free flight keeps v^2 / 2 + g y exactly in the scheme (constant force).
  const double y_floor = scene.dem.boundaries[0].points.front().y();
  const double y_touch = y_floor + r;
  auto speed_at_touch = [&] {
    const double vx = sim.discs().vx[0], vy = sim.discs().vy[0];
    return std::sqrt(vx * vx + vy * vy + 2.0 * g * (sim.discs().y[0] - y_touch));
  };
  bool touched = false;
  const double end = scene.transient.duration;
  while (sim.time() < end) {
    const double before = speed_at_touch();
    sim.step();
    if (!touched && sim.n_contacts() > 0) {
      touched = true;
      out.impact_speed = before;
    }
    if (touched && sim.n_contacts() == 0 && sim.discs().y[0] > y_touch) {
      out.rebound_speed = speed_at_touch();
      return out;
    }
  }
  throw InputError(scene_path + ": the disc did not rebound within the transient");
}

HeadOnOutcome dem_head_on(double e_n, double dt_fraction) {
  Discs discs;
  discs.add_disc(-0.15, 0.0, 0.1, kRho, kThick, 0);
  discs.add_disc(0.15, 0.0, 0.1, kRho, kThick, 0);
  discs.vx[0] = 3.0;
  discs.vx[1] = -3.0;
  const double k = 1e7;
  const double dt = dt_fraction * critical_time_step(k, 0.5 * discs.mass[0],
                                                     clipped_damping_ratio_for_restitution(e_n));
  DemSystem sim(discs, {ContactProperties{e_n, 0.9, 0.5, 0.0}}, {}, {}, parameters(k, dt, false));
  const double p_one = discs.mass[0] * 3.0;
  HeadOnOutcome out;
  while (sim.n_contacts() > 0 || sim.discs().vx[0] > 0.0) {
    sim.step();
    const Discs& d = sim.discs();
    out.momentum_drift =
        std::max(out.momentum_drift, std::abs(d.mass[0] * d.vx[0] + d.mass[1] * d.vx[1]) / p_one);
  }
  const Discs& d = sim.discs();
  out.restitution = (d.vx[1] - d.vx[0]) / 6.0;
  return out;
}

InclineOutcome dem_incline(double mu) {
  const double theta = std::numbers::pi / 6.0, r = 0.1, k = 1e7;
  const Eigen::Vector2d down(std::cos(theta), -std::sin(theta));
  const Eigen::Vector2d normal(std::sin(theta), std::cos(theta));
  const Eigen::Vector2d contact(0.5, 0.0);   // a point of the slope surface
  Discs discs;
  const Eigen::Vector2d c = contact + r * normal;
  discs.add_disc(c.x(), c.y(), r, kRho, kThick, 0);
  const double dt = 0.05 * critical_time_step(2.0 / 7.0 * k, discs.mass[0] / 3.0, 0.0);
  const ContactProperties props{0.5, 0.9, mu, 0.0};
  DemSystem sim(discs, {props}, {segment(contact - down, contact + 20.0 * down)}, {props},
                parameters(k, dt, true));
  double t1 = 0.0, v1 = 0.0, w1 = 0.0;
  auto along = [&] { return sim.discs().vx[0] * down.x() + sim.discs().vy[0] * down.y(); };
  while (sim.time() < 0.8) {
    sim.step();
    if (t1 == 0.0 && sim.time() >= 0.3) {
      t1 = sim.time();
      v1 = along();
      w1 = sim.discs().omega[0];
    }
  }
  InclineOutcome out;
  const double v2 = along();
  out.acceleration = (v2 - v1) / (sim.time() - t1);
  out.spin_ratio = -(sim.discs().omega[0] - w1) * r / (v2 - v1);
  return out;
}

double dem_rolling_stop_distance(double mu_r, double v0, double* balance_error) {
  const double r = 0.1, k = 1e7;
  Discs discs;
  discs.add_disc(0.0, r, r, kRho, kThick, 0);
  discs.vx[0] = v0;
  discs.omega[0] = -v0 / r;
  const double dt = 0.05 * critical_time_step(2.0 / 7.0 * k, discs.mass[0] / 3.0, 0.0);
  const ContactProperties props{0.5, 0.9, 0.8, mu_r};
  DemSystem sim(discs, {props}, {segment({-1, 0}, {100, 0})}, {props}, parameters(k, dt, true));
  while (sim.time() < 0.1 || std::abs(sim.discs().vx[0]) > 1e-4) sim.step();
  if (balance_error) *balance_error = sim.relative_balance_error();
  return sim.discs().x[0];
}

TangentialRebound dem_tangential_rebound(double r_t, double angle_deg, double mu,
                                         double dt_fraction) {
  const double r = 0.1, k = 1e7, v = 3.0, e_n = 0.5;
  const double a = angle_deg * std::numbers::pi / 180.0;
  Discs discs;
  discs.add_disc(0.0, r + 1e-3, r, kRho, kThick, 0);
  discs.vx[0] = v * std::cos(a);    // along the floor
  discs.vy[0] = -v * std::sin(a);   // into it
  const double dt = dt_fraction * critical_time_step(k, discs.mass[0],
                                                     clipped_damping_ratio_for_restitution(e_n));
  const ContactProperties floor{e_n, 0.9, mu, 0.0, r_t};
  DemSystem sim(discs, {floor}, {segment({-10, 0}, {10, 0})}, {floor}, parameters(k, dt, false));
  while (sim.discs().vy[0] < 0.0 || sim.n_contacts() > 0) sim.step();
  TangentialRebound out;
  out.tangential_ratio = sim.discs().vx[0] / discs.vx[0];
  out.normal_ratio = -sim.discs().vy[0] / discs.vy[0];
  out.spin = sim.discs().omega[0];
  return out;
}

void append_dem_validation(ValidationReport& report, const std::string& samples_dir) {
  auto row = [&](const std::string& c, const std::string& q, double value, double reference,
                 const std::string& unit, double tol_percent, const std::string& note) {
    ValidationRow r;
    r.case_name = c;
    r.quantity = q;
    r.element.assign("DEM");
    r.mesh.push_back('-');  // (assigning a 1-char literal trips a GCC 12 -Wrestrict false positive)
    r.value = value;
    r.unit = unit;
    r.versus = "analytic";
    r.analytic = reference;
    r.error_percent = 100.0 * (value - reference) / reference;
    r.tolerance_percent = tol_percent;
    r.pass = std::abs(r.error_percent) <= tol_percent;
    r.note = note;
    report.rows.push_back(r);
  };
  for (double e : {0.1, 0.5, 0.9}) {
    row("restitution", "e_n floor", dem_floor_restitution(e), e, "-", 1.0,
        "requested " + fmt(e) + "; dt 0.005 dt_crit");
    const HeadOnOutcome h = dem_head_on(e);
    row("restitution", "e_n head-on", h.restitution, e, "-", 1.0,
        "momentum drift " + fmt(h.momentum_drift) + "; dt 0.005 dt_crit");
    if (!(h.momentum_drift <= 1e-12)) report.rows.back().pass = false;
  }
  // At the step a user gets: dt = the default safety times dt_crit (docs/validation.md,
  // "Restitution at the user's step").
  const double user = DemSpec{}.safety;
  const std::string at_user = "dt " + fmt(user) + " dt_crit (the default)";
  for (double e : {0.1, 0.5, 0.9}) {
    row("restitution", "e_n floor, user dt", dem_floor_restitution(e, user), e, "-", 1.0,
        at_user);
    const HeadOnOutcome h = dem_head_on(e, user);
    row("restitution", "e_n head-on, user dt", h.restitution, e, "-", 1.0,
        at_user + "; momentum drift " + fmt(h.momentum_drift));
    if (!(h.momentum_drift <= 1e-12)) report.rows.back().pass = false;
  }
  {
    // The worst of 16 onset phases, the row's value the one farther from e.
    const double e = 0.5;
    const RestitutionRange range = dem_floor_restitution_range(e, user, 16);
    const double worst =
        std::abs(range.lowest - e) > std::abs(range.highest - e) ? range.lowest : range.highest;
    row("restitution", "e_n floor, worst phase", worst, e, "-", 1.5,
        at_user + "; 16 onset phases: " + fmt(range.lowest) + " to " + fmt(range.highest));
  }
  {
    const std::string path = (std::filesystem::path(samples_dir) / "disc_drop.toml").string();
    const DropRebound drop = sample_drop_rebound(path);
    row("disc_drop", "e_n rebound", drop.rebound_speed / drop.impact_speed, drop.requested, "-",
        1.0,
        "samples/disc_drop.toml as run (dt " + fmt(drop.dt_fraction) + " dt_crit): " +
            fmt(drop.impact_speed) + " m/s in, " + fmt(drop.rebound_speed) + " m/s out");
  }
  const double theta = std::numbers::pi / 6.0;
  const InclineOutcome roll = dem_incline(0.5);
  row("incline30", "a rolling", roll.acceleration, 2.0 / 3.0 * kG * std::sin(theta), "m/s2", 1.0,
      "mu 0.5 >= tan/3; (2/3) g sin; omega r / v = " + fmt(roll.spin_ratio));
  const InclineOutcome slide = dem_incline(0.1);
  row("incline30", "a sliding", slide.acceleration,
      kG * (std::sin(theta) - 0.1 * std::cos(theta)), "m/s2", 1.0, "mu 0.1 < tan/3; g (sin - mu cos)");
  const double v0 = 2.0, mu_r = 0.05;
  double balance = 0.0;
  const double distance = dem_rolling_stop_distance(mu_r, v0, &balance);   // before fmt(balance)
  row("rolling_res", "stop distance", distance,
      3.0 * v0 * v0 / (4.0 * mu_r * kG), "m", 1.0,
      "3 v0^2 / (4 mu_r g), v0 2 m/s, mu_r 0.05; ledger " + fmt(balance));
  // R_t, the practitioners' tangential restitution (docs/validation.md, "Tangential
  // restitution R_t"): a disc without spin strikes a floor at 30 and 60 degrees. Where it
  // sticks (mu 10) its centre leaves with R_t of its tangential velocity: held at 0.005 dt_crit
  // (the law), shown at the user's step (the contact's 8-10 steps move it by up to 3 %). Where
  // Coulomb's cap binds throughout (R_t 0.5, mu below (k_t / k_n) cot(angle), so that the
  // spring outgrows mu F_n at once, and below cot(angle) / (3 (1 + e_n)), so that the contact
  // point never stops slipping), the impulse mu (v_n + v_n') takes off the tangential velocity,
  // v_n' the rebound measured.
  for (double angle : {30.0, 60.0})
    for (double r_t : {0.5, 0.8}) {
      const std::string q = "R_t " + fmt(r_t) + " at " + fmt(angle) + " deg, sticking";
      const TangentialRebound fine = dem_tangential_rebound(r_t, angle, 10.0, 0.005);
      row("tangential_rt", q, fine.tangential_ratio, r_t, "-", 2.0,
          "mu 10, e_n 0.5, no initial spin; out: spin " + fmt(fine.spin) +
              " rad/s; dt 0.005 dt_crit");
      const TangentialRebound user_step = dem_tangential_rebound(r_t, angle, 10.0, user);
      // Indicative: its own condition is 4 % (docs/validation.md), outside the verdict.
      row("tangential_rt", q + ", user dt", user_step.tangential_ratio, r_t, "-", 4.0,
          at_user + ": the contact spans 8-10 steps");
      report.rows.back().indicative = true;
    }
  for (const auto& [angle, mu] : {std::pair{30.0, 0.1}, std::pair{60.0, 0.03}}) {
    const double a = angle * std::numbers::pi / 180.0;
    const TangentialRebound slide = dem_tangential_rebound(0.5, angle, mu, user);
    row("tangential_rt", "R_t 0.5 at " + fmt(angle) + " deg, Coulomb limit",
        slide.tangential_ratio, 1.0 - mu * std::tan(a) * (1.0 + slide.normal_ratio), "-", 2.0,
        "mu " + fmt(mu) + ": v_t' / v_t = 1 - mu tan(angle) (1 + e), e = " +
            fmt(slide.normal_ratio) + " measured; " + at_user);
  }
}

}  // namespace iw
