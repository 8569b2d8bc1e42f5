// DEM scene driver (see dem_analysis.h).
#include "core/sim/dem_analysis.h"

#include "core/error.h"
#include "core/io/results_writer.h"
#include "core/sim/checkpoint.h"
#include "core/sim/step_loop.h"
#include "core/sim/snapshot_schedule.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>

namespace iw {
namespace {

std::string fmt(double v) {
  std::ostringstream s;
  s.precision(4);
  s << v;
  return s.str();
}

ContactProperties contact_of(double e_n, double e_t, double mu, double rolling_resistance,
                             double R_t) {
  return {e_n, e_t, mu, rolling_resistance, R_t};
}

// Each rock material's contact properties, in the scene's order.
std::vector<ContactProperties> material_contacts(const DemSpec& dem) {
  std::vector<ContactProperties> materials;
  for (const auto& m : dem.materials)
    materials.push_back(contact_of(m.e_n, m.e_t, m.mu, m.rolling_resistance, m.R_t));
  return materials;
}

// The index of the rock material `name` (empty: the only one); throws InputError if none.
int material_index(const DemSpec& dem, const std::string& name, const std::string& where) {
  if (name.empty() && dem.materials.size() == 1) return 0;
  for (std::size_t k = 0; k < dem.materials.size(); ++k)
    if (dem.materials[k].name == name) return static_cast<int>(k);
  throw InputError(where + "dem: no rock material named '" + name + "'");
}

// The scene's discs with their materials and initial velocities; throws InputError if none.
Discs scene_discs(const DemSpec& dem, const std::vector<DiscSpec>& specs,
                  const std::string& where) {
  Discs discs;
  for (const auto& s : specs) {
    const int m = material_index(dem, s.material, where);
    const std::size_t i = discs.add_disc(s.position.x(), s.position.y(), s.radius,
                                         dem.materials[static_cast<std::size_t>(m)].rho,
                                         dem.thickness, m,
                                         dem.blocks ? dem.effective_width : 0.0);
    discs.vx[i] = s.velocity.x();
    discs.vy[i] = s.velocity.y();
    discs.omega[i] = s.angular_velocity;
  }
  if (discs.size() == 0) throw InputError(where + "dem: the scene has no discs");
  return discs;
}

// Each rigid boundary as a polyline, with its contact properties.
void boundary_lines(const DemSpec& dem, std::vector<RigidPolyline>& lines,
                    std::vector<ContactProperties>& boundaries) {
  for (std::size_t b = 0; b < dem.boundaries.size(); ++b) {
    const BoundarySpec& spec = dem.boundaries[b];
    RigidPolyline line;
    line.points = spec.points;
    line.closed = spec.closed;
    line.boundary = static_cast<int>(b);
    lines.push_back(line);
    boundaries.push_back(
        contact_of(spec.e_n, spec.e_t, spec.mu, spec.rolling_resistance, spec.R_t));
  }
}

// Drop height: the highest disc above the lowest point of the scene, along gravity.
double drop_height(const Eigen::Vector2d& gravity, const Discs& discs,
                   const std::vector<RigidPolyline>& lines, const DemCouplingInputs* coupling) {
  const Eigen::Vector2d down = gravity.normalized();
  auto height = [&](const Eigen::Vector2d& q) { return -down.dot(q); };
  double highest = -std::numeric_limits<double>::infinity();
  double lowest = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < discs.size(); ++i) {
    const double h = height({discs.x[i], discs.y[i]});
    highest = std::max(highest, h);
    lowest = std::min(lowest, h - discs.radius[i]);
  }
  for (const auto& l : lines)
    for (const auto& q : l.points) lowest = std::min(lowest, height(q));
  if (coupling) {
    const Pinballs& pb = coupling->fe.pinballs;
    for (std::size_t k = 0; k < pb.size(); ++k)
      lowest = std::min(lowest, height({pb.x[k], pb.y[k]}) - pb.radius[k]);
    for (const auto& l : coupling->fe.edges.lines)
      for (const auto& q : l.points) lowest = std::min(lowest, height(q));
  }
  return std::max(0.0, highest - lowest);
}

// The speed the auto and materials stiffness rules size on: dem.impact_speed, else the fastest
// initial disc plus the fall from the drop height; throws InputError without either.
double impact_speed_scale(const Scene& scene, const Discs& discs,
                          const std::vector<RigidPolyline>& lines,
                          const DemCouplingInputs* coupling) {
  const DemSpec& dem = scene.dem;
  double v = dem.impact_speed;
  if (v > 0.0) return v;
  double v0 = 0.0;
  for (std::size_t i = 0; i < discs.size(); ++i)
    v0 = std::max(v0, std::hypot(discs.vx[i], discs.vy[i]));
  if (scene.gravity && scene.gravity->norm() > 0.0) {
    const double drop = drop_height(*scene.gravity, discs, lines, coupling);
    v = v0 + std::sqrt(2.0 * scene.gravity->norm() * drop);
  } else {
    v = v0;
  }
  if (!(v > 0.0))
    throw InputError(scene.source_path + ": dem.stiffness = \"" +
                     (dem.stiffness_auto ? "auto" : "materials") +
                     "\" needs a speed scale: set dem.impact_speed (m/s), or give gravity or "
                     "initial velocities");
  return v;
}

// The box of every disc, boundary and FE contact in the scene, grown by `margin`.
std::array<double, 4> scene_box(const Discs& discs, const std::vector<RigidPolyline>& lines,
                                const DemCouplingInputs* coupling, double margin) {
  double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
  auto grow = [&](double x, double y, double rad) {
    x0 = std::min(x0, x - rad);
    y0 = std::min(y0, y - rad);
    x1 = std::max(x1, x + rad);
    y1 = std::max(y1, y + rad);
  };
  for (std::size_t i = 0; i < discs.size(); ++i) grow(discs.x[i], discs.y[i], discs.radius[i]);
  for (const auto& l : lines)
    for (const auto& q : l.points) grow(q.x(), q.y(), 0.0);
  if (coupling) {
    const Pinballs& pb = coupling->fe.pinballs;
    for (std::size_t k = 0; k < pb.size(); ++k) grow(pb.x[k], pb.y[k], pb.radius[k]);
    for (const auto& l : coupling->fe.edges.lines)
      for (const auto& q : l.points) grow(q.x(), q.y(), 0.0);
  }
  return {x0 - margin, y0 - margin, x1 + margin, y1 + margin};
}

}  // namespace

void DemAnalysis::materials_stiffness(const Scene& scene, const Discs& discs,
                                      const DemCouplingInputs* coupling, double v,
                                      DemParameters& p, double k_given) {
  // docs/design.md, "Contact stiffness from the materials": each contact kind's k_n is the
  // Hertz line contact's linear equivalent at the impact speed v, on the rock material's mean
  // radius; a flat (a boundary, an FE body) counts its compliance over a cylinder of the rock's
  // radius, a rigid boundary (no E) none.
  const DemSpec& dem = scene.dem;
  DemRunResult& r = setup_;
  if (k_given > 0.0 && !(v > 0.0)) return;   // no speed to size the overlaps on
  const std::size_t nm = dem.materials.size(), nb = dem.boundaries.size();
  const double t = dem.thickness;
  std::vector<double> radius(nm, 0.0);
  std::vector<int> count(nm, 0);
  for (std::size_t i = 0; i < discs.size(); ++i) {
    radius[static_cast<std::size_t>(discs.material[i])] += discs.radius[i];
    ++count[static_cast<std::size_t>(discs.material[i])];
  }
  auto compliance = [](double e, double nu) { return e > 0.0 ? (1.0 - nu * nu) / e : 0.0; };
  auto mass = [&](std::size_t a) {
    const double area = std::numbers::pi * radius[a] * radius[a];
    return dem.materials[a].rho * t *
           (dem.blocks ? area * (4.0 / 3.0) * radius[a] / dem.effective_width : area);
  };
  for (std::size_t a = 0; a < nm; ++a)
    if (count[a] > 0) radius[a] /= count[a];
  double k_max = 0.0;
  auto kind = [&](const std::string& name, double m_eff, double r1, double c1, double r2,
                  double c2) {
    LineContactEquivalent q;
    if (k_given > 0.0) {
      // The scene's k_n for every kind: its undamped overlap and duration at v.
      q.k = k_given;
      q.overlap = v * std::sqrt(m_eff / k_given);
      q.duration = std::numbers::pi * std::sqrt(m_eff / k_given);
      q.force = k_given * q.overlap;
    } else {
      q = line_contact_equivalent(m_eff, v, t, r1, c1, r2, c2);
    }
    r.contact_kinds.push_back({name, r1, q.k, q.overlap, q.duration, q.force});
    k_max = std::max(k_max, q.k);
    return q.k;
  };
  // Kinds without rocks of their material are never met: they take the stiffest kind's k_n.
  p.pair_stiffness.assign(nm * nm, 0.0);
  p.boundary_stiffness.assign(nm * nb, 0.0);
  const std::size_t nbody = coupling ? coupling->fe.surfaces.size() : 0;
  p.surface_stiffness.assign(nm * nbody, 0.0);
  if (k_given == 0.0 && coupling && nbody > 0 && coupling->surface_compliance.size() != nbody)
    throw InputError(scene.source_path + ": dem.stiffness = \"materials\" needs the FE body's E "
                     "and nu");
  for (std::size_t a = 0; a < nm; ++a) {
    if (count[a] == 0) continue;
    const RockMaterialSpec& ma = dem.materials[a];
    const double ca = compliance(ma.youngs_modulus, ma.poisson_ratio);
    for (std::size_t b = a; b < nm; ++b) {
      if (count[b] == 0) continue;
      const RockMaterialSpec& mb = dem.materials[b];
      const double m1 = mass(a), m2 = mass(b);
      p.pair_stiffness[a * nm + b] = p.pair_stiffness[b * nm + a] =
          kind("rock-rock " + ma.name + "/" + mb.name, m1 * m2 / (m1 + m2), radius[a], ca,
               radius[b], compliance(mb.youngs_modulus, mb.poisson_ratio));
    }
    for (std::size_t b = 0; b < nb; ++b) {
      const BoundarySpec& bs = dem.boundaries[b];
      p.boundary_stiffness[a * nb + b] =
          kind("rock-boundary " + ma.name + "/" + bs.name, mass(a), radius[a], ca, radius[a],
               compliance(bs.youngs_modulus, bs.poisson_ratio));
    }
    for (std::size_t b = 0; b < nbody; ++b) {
      const double cb = b < coupling->surface_compliance.size() ? coupling->surface_compliance[b]
                                                                 : 0.0;
      const double k = kind("rock-FE body " + ma.name + "/" + std::to_string(b), mass(a),
                            radius[a], ca, radius[a], cb);
      p.surface_stiffness[a * nbody + b] = k;
      r.surface_stiffness = std::max(r.surface_stiffness, k);
    }
  }
  if (k_given > 0.0) {
    // Reported only: every contact keeps the scene's k_n.
    p.pair_stiffness.clear();
    p.boundary_stiffness.clear();
    p.surface_stiffness.clear();
    r.surface_stiffness = 0.0;
    return;
  }
  if (!(k_max > 0.0))
    throw InputError(scene.source_path + ": dem.stiffness = \"materials\": no rock to size a "
                     "contact on");
  for (auto* table : {&p.pair_stiffness, &p.boundary_stiffness, &p.surface_stiffness})
    for (double& k : *table)
      if (k == 0.0) k = k_max;
  p.normal_stiffness = k_max;
}

DemAnalysis::DemAnalysis(const Scene& scene, const std::vector<DiscSpec>& specs,
                         const DemCouplingInputs* coupling)
    : scene_(scene), coupled_(coupling != nullptr) {
  const DemSpec& dem = scene.dem;
  const std::string where = scene.source_path + ": ";
  for (const auto& m : dem.materials) material_names_.push_back(m.name);
  const std::vector<ContactProperties> materials = material_contacts(dem);
  Discs discs = scene_discs(dem, specs, where);
  std::vector<RigidPolyline> lines;
  std::vector<ContactProperties> boundaries;
  boundary_lines(dem, lines, boundaries);

  DemParameters p;
  // A zero [gravity] vector is no gravity: nothing is computed for it and it is not an effect.
  if (scene.gravity && scene.gravity->squaredNorm() > 0.0) p.gravity = scene.gravity;
  p.air_drag = dem.air_drag;
  p.sleep = {dem.sleep, dem.sleep_speed, dem.sleep_time, dem.wake_speed};
  size_stiffness(scene, discs, lines, coupling, p);

  // With an FE body: its surface against the lightest node behind a pinball or edge.
  DemRunResult& r = setup_;
  const bool fe_surface =
      coupling && (coupling->fe.pinballs.size() > 0 || coupling->fe.edges.size() > 0);
  r.dt_critical = DemSystem::critical_time_step(
      discs, materials, boundaries, !lines.empty(), p.normal_stiffness, p.tangential_stiffness,
      fe_surface ? coupling->fe.surfaces : std::vector<ContactProperties>{},
      fe_surface ? coupling->node_mass : 0.0);
  choose_time_step(dem, coupling, where, p);
  // Domain: given, or the box of everything in the scene grown by the margin.
  p.domain = dem.domain ? *dem.domain : scene_box(discs, lines, coupling, dem.domain_margin);
  r.dt = p.dt;
  r.discs_initial = static_cast<int>(discs.size());
  try {
    if (coupling)
      system_ = std::make_unique<DemSystem>(std::move(discs), materials, lines, boundaries, p,
                                            coupling->fe);
    else
      system_ = std::make_unique<DemSystem>(std::move(discs), materials, lines, boundaries, p);
  } catch (const InputError& e) {
    throw InputError(where + e.what());
  }
  r.effects = system_->effects();
}

void DemAnalysis::size_stiffness(const Scene& scene, const Discs& discs,
                                 const std::vector<RigidPolyline>& lines,
                                 const DemCouplingInputs* coupling, DemParameters& p) {
  // Normal stiffness. Auto: the overlap of a disc meeting a rigid surface at speed v is
  // v sqrt(m / k) (undamped), and m = rho pi r^2 t, so a target overlap f r for every radius
  // needs k = rho pi t v^2 / f^2 (the disc-disc case, m_eff = m / 2, is then milder).
  const DemSpec& dem = scene.dem;
  DemRunResult& r = setup_;
  r.stiffness_auto = dem.stiffness_auto;
  r.stiffness_materials = dem.stiffness_materials;
  if (dem.stiffness_auto || dem.stiffness_materials) {
    const double v = impact_speed_scale(scene, discs, lines, coupling);
    r.impact_speed = v;
    if (dem.stiffness_auto) {
      double rho = 0.0;
      for (const auto& m : dem.materials) rho = std::max(rho, m.rho);
      p.normal_stiffness =
          rho * std::numbers::pi * dem.thickness * v * v / (dem.max_overlap * dem.max_overlap);
      if (dem.blocks) {
        // A block's mass grows as r^3, so its overlap f r needs k growing with r: sized on
        // the largest rock, k = rho (4/3) pi r_max t v^2 / (b f^2).
        double r_max = 0.0;
        for (std::size_t i = 0; i < discs.size(); ++i) r_max = std::max(r_max, discs.radius[i]);
        p.normal_stiffness *= (4.0 / 3.0) * r_max / dem.effective_width;
      }
    } else {
      materials_stiffness(scene, discs, coupling, v, p, 0.0);
    }
  } else {
    p.normal_stiffness = dem.stiffness * dem.thickness;
  }
  p.tangential_stiffness = dem.tangential_stiffness_ratio * p.normal_stiffness;
  r.normal_stiffness = p.normal_stiffness;
  // Each contact kind's overlap and duration at the impact speed, for the summary (the
  // "materials" rule listed them as it sized them; a given k_n at dem.impact_speed, if any).
  if (!dem.stiffness_materials) {
    const double v = dem.stiffness_auto ? r.impact_speed : dem.impact_speed;
    materials_stiffness(scene, discs, coupling, v, p, p.normal_stiffness);
  }
  if (coupling && r.surface_stiffness == 0.0) r.surface_stiffness = p.normal_stiffness;
}

void DemAnalysis::choose_time_step(const DemSpec& dem, const DemCouplingInputs* coupling,
                                   const std::string& where, DemParameters& p) {
  DemRunResult& r = setup_;
  if (coupling) {
    // The DEM steps divide the FE step: dt = DT / n.
    const double fe_dt = coupling->fe_dt;
    if (coupling->substeps > 0) {
      substeps_ = coupling->substeps;
    } else {
      // The fewest substeps with dt <= dem.dt when given, else <= safety dt_crit.
      const double target = dem.dt_auto ? dem.safety * r.dt_critical : dem.dt;
      substeps_ = static_cast<int>(std::max(1.0, std::ceil(fe_dt / target - 1e-9)));
    }
    p.dt = fe_dt / substeps_;
    if (p.dt > r.dt_critical) {
      const std::string msg = "analysis.transient.dt / " + coupling->substeps_key + " = " +
                              fmt(p.dt) + " s is above the critical step " + fmt(r.dt_critical) +
                              " s of the stiffest contact (k_n = " + fmt(p.normal_stiffness) +
                              " N/m)";
      const int need = static_cast<int>(std::ceil(fe_dt / r.dt_critical));
      if (!dem.allow_unstable)
        throw InputError(where + msg + ": use " + coupling->substeps_key + " >= " +
                         std::to_string(need) + " or \"auto\", or set dem.allow_unstable = true");
      r.warnings.push_back(msg + " (allowed by dem.allow_unstable)");
    }
  } else if (dem.dt_auto) {
    p.dt = dem.safety * r.dt_critical;
  } else {
    p.dt = dem.dt;
    if (p.dt > r.dt_critical) {
      const std::string msg = "dem.dt = " + fmt(p.dt) + " s is above the critical step " +
                              fmt(r.dt_critical) + " s of the stiffest contact (k_n = " +
                              fmt(p.normal_stiffness) + " N/m on the lightest disc)";
      if (!dem.allow_unstable)
        throw InputError(where + msg + ": use dt <= " + fmt(r.dt_critical) +
                         " s, dt = \"auto\", or set dem.allow_unstable = true");
      r.warnings.push_back(msg + " (allowed by dem.allow_unstable)");
    }
  }
}

DemAnalysis::~DemAnalysis() = default;

void DemAnalysis::write_initial(ResultsWriter& writer) const {
  const DemSystem& sim = *system_;
  const Discs& d = sim.discs();
  writer.write_discs_initial(sim.ids(), d.radius, d.material, material_names_,
                             scene_.dem.thickness);
}

void DemAnalysis::write_snapshot(ResultsWriter& writer) const {
  const DemSystem& sim = *system_;
  const Discs& d = sim.discs();
  writer.write_disc_snapshot(sim.time(), sim.ids(), d.x, d.y, d.vx, d.vy, d.theta, d.omega,
                             d.radius);
}

void DemAnalysis::write_energy(ResultsWriter& writer, double coupled_balance_error) const {
  const DemSystem& sim = *system_;
  const DemEnergy& e = sim.energy();
  std::vector<std::pair<std::string, double>> columns{
      {"kinetic", e.kinetic},
      {"potential", e.potential},
      {"spring_normal", e.spring_normal},
      {"spring_tangential", e.spring_tangential},
      {"damping_normal", e.damping_normal},
      {"damping_tangential", e.damping_tangential},
      {"friction", e.friction},
      {"rolling", e.rolling},
      {"drag", e.drag},
      {"removed", e.removed}};
  if (sim.parameters().sleep.enabled) columns.emplace_back("slept", e.slept);
  if (coupled_) {
    columns.emplace_back("transferred_to_fe", e.transferred);
    columns.emplace_back("balance_error", coupled_balance_error);
  } else {
    columns.emplace_back("balance_error", sim.relative_balance_error());
  }
  writer.append_dem_energy(sim.time(), columns);
}

void DemAnalysis::check(DemRunResult& r) const {
  const DemSystem& sim = *system_;
  const double dt = sim.parameters().dt;
  const DemEnergy& e = sim.energy();
  const double total = e.total();
  if (!std::isfinite(total))
    throw SolverError(scene_.source_path + ": the DEM state became NaN or infinite at t = " +
                      fmt(sim.time()) + " s: the time step " + fmt(dt) +
                      " s is too large for the contacts (critical " + fmt(r.dt_critical) +
                      " s); use dem.dt = \"auto\" or a smaller dem.safety");
  const double error = sim.relative_balance_error();
  r.max_relative_energy_error = std::max(r.max_relative_energy_error, error);
  if (total > sim.initial_energy() && error > scene_.dem.energy_tolerance)
    throw SolverError(scene_.source_path + ": energy was created (" + fmt(100.0 * error) +
                      " % of the energy in motion) by t = " + fmt(sim.time()) +
                      " s: the time step " + fmt(dt) + " s is too coarse for k_n = " +
                      fmt(r.normal_stiffness) + " N/m (critical " + fmt(r.dt_critical) +
                      " s); lower dem.safety or dem.dt, or soften dem.stiffness");
  r.max_speed = std::max(r.max_speed, sim.max_speed());
}

DemRunResult DemAnalysis::run(ResultsWriter* writer, const ProgressCallback& progress,
                              CheckpointReader* resume) {
  const auto start = std::chrono::steady_clock::now();
  DemRunResult r = setup_;
  DemSystem& sim = *system_;
  const double dt = sim.parameters().dt;
  const long n_steps = static_cast<long>(std::ceil(scene_.transient.duration / dt - 1e-9));
  r.steps = n_steps;
  r.duration = static_cast<double>(n_steps) * dt;

  SnapshotSchedule schedule(scene_.output.snapshots, dt, n_steps);
  long last_snapshot = -1;
  auto maybe_snapshot = [&](long step) {
    if (schedule.due(step) && writer) {
      write_snapshot(*writer);
      last_snapshot = step;
    }
  };
  // The ledger is read every `check_every` steps: creation of energy beyond the tolerance or a
  // NaN stops the run with the likely cause.
  const long check_every = std::max<long>(1, std::min<long>(100, n_steps / 1000 + 1));
  const long energy_every = std::max<long>(1, n_steps / 2000);
  long first_step = 1;
  if (resume) {
    // The state after step first_step - 1, as the stopped run had it.
    resume->tag("dem_run");
    sim.restore_state(*resume);
    first_step = static_cast<long>(resume->get<std::int64_t>());
    if (first_step < 1 || first_step > n_steps + 1) resume->damaged("its step is outside the run");
    schedule.set_taken(resume->get<std::uint64_t>());
    last_snapshot = static_cast<long>(resume->get<std::int64_t>());
    resume->get(r.max_speed);
    resume->get(r.max_relative_energy_error);
    resume->tag("dem_run_end");
  } else {
    if (writer) {
      write_initial(*writer);
      write_energy(*writer);
    }
    maybe_snapshot(0);
    r.max_speed = sim.max_speed();
  }
  auto step = [&](long k) {
    sim.step();
    if (k % check_every == 0 || k == n_steps) check(r);
    if (writer && (k % energy_every == 0 || k == n_steps)) write_energy(*writer);
    maybe_snapshot(k);
  };
  auto save = [&](CheckpointWriter& out, long k) {
    out.tag("dem_run");
    sim.save_state(out);
    out.put<std::int64_t>(k);
    out.put<std::uint64_t>(schedule.taken());
    out.put<std::int64_t>(last_snapshot);
    out.put(r.max_speed);
    out.put(r.max_relative_energy_error);
    out.tag("dem_run_end");
  };
  auto stop = [&](long k) {
    // Stopped: the state reached is the last snapshot, so the results show where it ended.
    r.cancelled = true;
    check(r);
    if (writer && last_snapshot != k - 1) write_snapshot(*writer);
  };
  run_steps(first_step, n_steps, cancel_, checkpoint_, writer, progress, step, save, stop);
  r.time_reached = sim.time();
  r.discs_removed = sim.removed_count();
  r.final_energy = sim.energy();
  r.initial_energy = sim.initial_energy();
  if (writer) writer->flush();
  r.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return r;
}

}  // namespace iw
