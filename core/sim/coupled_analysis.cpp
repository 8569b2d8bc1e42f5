// FE-DEM coupled driver (see coupled_analysis.h).
#include "core/sim/coupled_analysis.h"

#include "core/error.h"
#include "core/fem/stress.h"
#include "core/io/results_writer.h"
#include "core/sim/checkpoint.h"
#include "core/sim/coupled_watch.h"
#include "core/sim/pinball_interface.h"
#include "core/sim/interface_record.h"
#include "core/sim/snapshot_schedule.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numeric>
#include <numbers>
#include <sstream>

namespace iw {
namespace {

// FE steps between evaluations of the coupled energy ledger (its max relative error and the
// "coupling created energy" guard), besides the steps whose energy is written and the last:
// the FE energies are two sparse products, the dearest part of an FE step of a small wall.
// The work and dissipation integrals are accumulated every step, so the ledger is exact at
// every evaluation; the max error reported samples it every kEnergyEvery steps.
constexpr long kEnergyEvery = 16;
// The wall's ledger (work of the rocks on the wall against the work the wall received, over the
// wall's own energy) warns above this at the end of a run.
constexpr double kWallLedgerWarn = 0.01;
// ... and stops the run above this, once the wall's energy scale is at least kWallShareFloor of
// the rocks' (before, the ratio of two small numbers says nothing).
constexpr double kWallLedgerStop = 0.05;
constexpr double kWallShareFloor = 1e-4;

}  // namespace

CoupledAnalysis::CoupledAnalysis(const Scene& scene, FeMesh mesh,
                                 const std::vector<DiscSpec>& discs)
    : scene_(scene) {
  if (!scene.transient.enabled)
    throw InputError(scene.source_path +
                     ": a scene with FE bodies and discs needs [analysis.transient]");
  fe_ = std::make_unique<FeAnalysis>(scene, std::move(mesh));
  const FeModel& model = fe_->model();
  // The pinball layout also gives the mass behind the surface in the edge mode.
  const bool edges = scene.coupling.mode == CouplingMode::edges;
  layout_ = std::make_unique<PinballLayout>(model.mesh(),
                                            edges ? 1 : scene.coupling.pinballs_per_edge, 0);
  if (edges) loops_ = std::make_unique<BoundaryLoops>(model.mesh(), 0);

  DemCouplingInputs in;
  if (edges) in.fe.edges = loops_->initial();
  else in.fe.pinballs = layout_->initial();
  if (!edges && !scene.coupling.pinball_spheres) layout_->add_faces(in.fe.pinballs);
  if (scene.transient.static_start) {
    // The discs meet the body where it rests under its own loads.
    const Eigen::VectorXd u0 = model.solve_static(fe_->load_at(0.0));
    const Eigen::VectorXd v0 = Eigen::VectorXd::Zero(model.n_dofs());
    if (edges) loops_->kinematics(u0, v0, in.fe.edges);
    else layout_->kinematics(u0, v0, in.fe.pinballs);
  }
  const CouplingSpec& c = scene.coupling;
  // Every connected part of the mesh is a body of its own, with the coupling's surface.
  const int n_bodies = layout_->n_bodies();
  in.fe.surfaces.assign(static_cast<std::size_t>(std::max(1, n_bodies)),
                        {c.restitution_normal, c.restitution_tangential, c.friction,
                         c.rolling_resistance, c.tangential_restitution});
  {
    // The wall's elastic constants, for dem.stiffness = "materials".
    const Elastic2D& m = model.material();
    in.surface_compliance.assign(in.fe.surfaces.size(),
                                 (1.0 - m.poisson_ratio * m.poisson_ratio) / m.youngs_modulus);
  }
  // Mass behind a pinball: its element's mass shared equally among the element's nodes.
  const Elastic2D& mat = model.material();
  node_mass_min_ = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < layout_->size(); ++k) {
    const int e = layout_->element(k);
    const double m = mat.density * mat.thickness * std::abs(element_signed_area(model.mesh(), e)) /
                     model.mesh().nodes_per_element();
    node_mass_min_ = std::min(node_mass_min_, m);
    if (!edges && n_bodies > 1) in.fe.pinball_mass.push_back(m);
  }
  if (edges && n_bodies > 1)
    warnings_.push_back(
        "the mesh has " + std::to_string(n_bodies) + " separate parts (FE bodies): in the edge "
        "coupling mode they do not touch each other; use coupling.mode = \"pinballs\" for "
        "contact between them");
  in.node_mass = node_mass_min_;
  in.fe_dt = scene.transient.dt;
  in.substeps = c.substeps;
  dem_ = std::make_unique<DemAnalysis>(scene, discs, &in);

  // The FE sees the contact forces explicitly (from the predicted pinball motion), so its step
  // must resolve the contact on the lightest node: DT omega_c small, omega_c = sqrt(k_n / m).
  // Measured on the impact wall: DT omega_c = 0.3 keeps the coupled ledger within 0.3 %, 0.75
  // gives 5 %, 1.5 gives 25 %.
  const double k_n = dem_->setup().surface_stiffness;   // of the rocks against the wall
  staggered_limit_ = 2.0 * std::sqrt(node_mass_min_ / k_n);
  // The edge mode can put a contact's whole force on one node: measured, it needs a step about
  // four times shorter than the pinballs for the same contact (tests/dem/test_coupling.cpp).
  if (edges) staggered_limit_ *= 0.25;
  // Two bodies' pinballs in contact: the two lightest nodes in series, m_eff = m_node / 2.
  if (!edges && n_bodies > 1) staggered_limit_ *= std::sqrt(0.5);
  const double allowed = scene.dem.safety * staggered_limit_;
  if (scene.transient.dt > allowed) {
    std::ostringstream msg;
    msg.precision(3);
    msg << "analysis.transient.dt = " << scene.transient.dt << " s is above dem.safety x the "
        << "staggered contact limit 2 sqrt(m_node / k_n)"
        << (!edges && n_bodies > 1 ? " / sqrt(2) (two bodies' pinballs meet)" : "") << " = "
        << staggered_limit_
        << " s (m_node = " << node_mass_min_ << " kg, k_n = " << k_n
        << " N/m): the coupled energy error grows with DT; use analysis.transient.dt <= "
        << allowed << " s";
    warnings_.push_back(msg.str());
  }
}

CoupledAnalysis::~CoupledAnalysis() = default;

CoupledRunResult CoupledAnalysis::run(ResultsWriter* writer, const ProgressCallback& progress,
                                      StateIn* resume) {
  const auto start = std::chrono::steady_clock::now();
  CoupledRunResult r;
  r.dem = dem_->setup();
  DemSystem& sim = dem_->system();
  const FeModel& model = fe_->model();
  const FeMesh& mesh = model.mesh();
  const int n_sub = dem_->substeps();
  const double big = scene_.transient.dt, dt = sim.parameters().dt;
  r.substeps = n_sub;
  r.fe_dt = big;
  r.dem_dt = dt;
  r.pinballs = static_cast<int>(sim.pinballs().size());
  r.mode = loops_ ? "edges" : "pinballs";
  r.node_mass_min = node_mass_min_;
  r.pinball_radius_min = loops_ ? 0.0 : std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; !loops_ && k < layout_->size(); ++k) {
    r.pinball_radius_min = std::min(r.pinball_radius_min, layout_->radius(k));
    r.pinball_radius_max = std::max(r.pinball_radius_max, layout_->radius(k));
  }

  // A resumed run sets up the FE part again without writing it (the file has it already).
  ResultsWriter* first = resume ? nullptr : writer;
  fe_->run_static_and_modal(r.fe, first);
  fe_->set_energy_every(kEnergyEvery);
  fe_->begin_transient(r.fe, first);
  const long n_steps = fe_->transient_steps();
  r.dem.steps = n_steps * n_sub;
  r.dem.duration = static_cast<double>(n_steps) * big;
  for (const auto& e : r.fe.effects) r.effects.push_back(e);
  for (const auto& e : r.dem.effects)
    if (std::find(r.effects.begin(), r.effects.end(), e) == r.effects.end()) r.effects.push_back(e);

  // The rocks at the wall line, against the wall's horizontal extent.
  RockWatch rocks(sim, mesh.nodes.col(0).minCoeff(), mesh.nodes.col(0).maxCoeff());
  r.highest_at_wall = -std::numeric_limits<double>::infinity();

  // Coupled ledger: DEM total without the transfer, plus the FE energy without the coupling
  // load's work; constant up to the coupling error.
  auto coupled_energy = [&]() {
    return sim.energy().total() - sim.energy().transferred + fe_->transient_energy_without_extra();
  };
  double e0 = coupled_energy();
  auto coupled_error = [&](double energy) {
    const double scale =
        std::max({sim.energy_scale(), fe_->kinetic_energy() + fe_->strain_energy(), 1e-300});
    return std::abs(energy - e0) / scale;
  };
  // Wall ledger: the work the rocks did on the wall (the DEM's booking) against the work the
  // coupling load did on it (the FE's), relative to the wall's own energy: the largest kinetic
  // plus strain energy it has had (above a static start) plus the largest work it had received
  // (docs/design.md, "FE-DEM coupling").
  double wall_energy_peak = 0.0, wall_work_peak = 0.0;
  auto wall_error = [&]() {
    wall_energy_peak = std::max(wall_energy_peak, fe_->kinetic_energy() + fe_->strain_energy() -
                                                      fe_->initial_strain_energy());
    wall_work_peak = std::max(wall_work_peak, std::abs(fe_->extra_work()));
    const double scale = std::max(wall_energy_peak + wall_work_peak, 1e-300);
    return std::abs(sim.energy().transferred - fe_->extra_work()) / scale;
  };

  // The nodal stresses, recovered when critical nodes are asked for or the design is checked.
  NodeStressHistory nodes(model, scene_.coupling.critical_nodes > 0 || scene_.design.enabled);

  // output.interface_loads: the coupling load of every FE step (core/sim/interface_record.h).
  std::unique_ptr<InterfaceRecord> interface_record;
  if (scene_.output.interface_loads) {
    interface_record = std::make_unique<InterfaceRecord>(
        InterfaceRecord::reachable_nodes(mesh, *layout_), model.n_dofs(),
        scene_.output.interface_loads_every, big);
    if (writer && !resume) interface_record->start(*writer);
  }

  // Rows of about 0.1 ms (whole FE steps): fine enough for the rigid-block checks to see every
  // contact pulse (a few ms long), and independent of the output settings.
  const int wall_every = std::max(1, static_cast<int>(std::floor(1e-4 / big + 1e-9)));
  WallLoadRecord wall_load(mesh, InterfaceRecord::reachable_nodes(mesh, *layout_), wall_every,
                           big);
  if (writer && !resume) WallLoadRecord::start(*writer);

  SnapshotSchedule schedule(scene_.output.snapshots, big, n_steps);
  long last_snapshot = -1;
  auto disc_snapshot = [&](long step) {
    last_snapshot = step;
    if (writer) dem_->write_snapshot(*writer);
    // A light copy for reports: the rocks and the wall's displacement and nodal von Mises.
    CoupledSnapshot snap;
    snap.t = static_cast<double>(step) * big;
    const Discs& d = sim.discs();
    snap.x.assign(d.x.begin(), d.x.end());
    snap.y.assign(d.y.begin(), d.y.end());
    snap.radius.assign(d.radius.begin(), d.radius.end());
    snap.displacement = fe_->displacement();
    snap.von_mises = recover_stress(model, snap.displacement).von_mises_nodal;
    r.snapshots.push_back(std::move(snap));
  };
  auto maybe_disc_snapshot = [&](long step) {
    if (schedule.due(step)) disc_snapshot(step);
  };
  // The interface solved within the step: lockstep (one DEM step per FE step) with pinballs.
  std::unique_ptr<PinballInterface> interface;
  if (n_sub == 1 && !loops_ && scene_.coupling.interface_solve)
    interface = std::make_unique<PinballInterface>(*fe_, *layout_);
  // Checkpoint: everything the loop carries from one FE step to the next.
  auto save_state = [&](long next_step) {
    StateOut out;
    if (writer) {
      const ResultsPosition at = writer->position();
      put_position(out, &at);
    } else {
      put_position(out, nullptr);
    }
    out.tag("coupled_run");
    fe_->save_transient(out, r.fe);
    sim.save_state(out);
    out.put<std::int64_t>(next_step);
    rocks.save(out);
    nodes.save(out);
    out.put<std::uint64_t>(schedule.taken());
    out.put<std::int64_t>(last_snapshot);
    out.put<std::uint64_t>(r.snapshots.size());
    for (const CoupledSnapshot& c : r.snapshots) {
      out.put(c.t);
      out.put(c.x);
      out.put(c.y);
      out.put(c.radius);
      out.put(c.displacement);
      out.put(c.von_mises);
    }
    for (double x : {e0, wall_energy_peak, wall_work_peak, r.wall_relative_energy_error_max,
                     r.highest_at_wall, r.max_tension, r.max_tension_time, r.max_compression,
                     r.max_compression_time, r.max_relative_energy_error, r.dem.max_speed,
                     r.dem.max_relative_energy_error})
      out.put(x);
    out.put(r.max_tension_node);
    out.put(r.max_compression_node);
    if (interface) interface->save(out);
    if (interface_record) interface_record->save(out);
    wall_load.save(out, r.wall_load);
    out.tag("coupled_run_end");
    return out.take();
  };
  long first_step = 1;
  if (resume) {
    resume->tag("coupled_run");
    fe_->restore_transient(*resume, r.fe);
    sim.restore_state(*resume);
    first_step = static_cast<long>(resume->get<std::int64_t>());
    if (first_step < 1 || first_step > n_steps + 1) resume->damaged("its step is outside the run");
    rocks.restore(*resume);
    nodes.restore(*resume);
    schedule.set_taken(resume->get<std::uint64_t>());
    last_snapshot = static_cast<long>(resume->get<std::int64_t>());
    r.snapshots.resize(resume->count(8));
    for (CoupledSnapshot& c : r.snapshots) {
      resume->get(c.t);
      resume->get(c.x);
      resume->get(c.y);
      resume->get(c.radius);
      resume->get(c.displacement);
      resume->get(c.von_mises);
    }
    for (double* x : {&e0, &wall_energy_peak, &wall_work_peak, &r.wall_relative_energy_error_max,
                      &r.highest_at_wall, &r.max_tension, &r.max_tension_time,
                      &r.max_compression, &r.max_compression_time, &r.max_relative_energy_error,
                      &r.dem.max_speed, &r.dem.max_relative_energy_error})
      resume->get(*x);
    resume->get(r.max_tension_node);
    resume->get(r.max_compression_node);
    if (interface) interface->restore(*resume);
    if (interface_record) interface_record->restore(*resume);
    wall_load.restore(*resume, r.wall_load);
    resume->tag("coupled_run_end");
  } else {
    if (writer) {
      dem_->write_initial(*writer);
      dem_->write_energy(*writer, 0.0);
    }
    nodes.record(0.0, fe_->displacement(), r);
    maybe_disc_snapshot(0);
    rocks.observe(sim, r);
    r.dem.max_speed = sim.max_speed();
  }

  Pinballs& pins = sim.pinballs();
  Pinballs base = pins;   // kinematics at the start of the FE step

  DrivenEdges& edges = sim.driven_edges();
  DrivenEdges edge_base = edges, edge_start = edges, edge_rate = edges;
  // Buffers of the loop, sized once: no heap allocation per step.
  Eigen::VectorXd impulse(model.n_dofs()), load(model.n_dofs()), u_n(model.n_dofs()),
      v_n(model.n_dofs()), u_rec(model.n_dofs());
  std::vector<double> start_x(pins.size()), start_y(pins.size()), rate_x(pins.size()),
      rate_y(pins.size());
  const long energy_every = std::max<long>(1, n_steps / 2000);
  const long report_every = std::max<long>(1, n_steps / 200);
  const int probe_every = scene_.output.probe_every;
  bool fe_moved = true;   // u_n, v_n and base are to be taken from the FE state
  using Clock = std::chrono::steady_clock;
  auto seconds = [](Clock::time_point a, Clock::time_point b) {
    return std::chrono::duration<double>(b - a).count();
  };
  sim.set_phase_timing(true);
  double dem_timed = 0.0;   // DEM phase sums at the last look
  for (long step = first_step; step <= n_steps; ++step) {
    const Clock::time_point t_step = Clock::now();
    if (cancel_requested(cancel_)) {
      if (checkpoint_) *checkpoint_ = save_state(step);
      // Stopped: the state reached closes every series and is the last snapshot.
      r.cancelled = true;
      fe_->stop_transient(r.fe, writer);
      if (interface_record) interface_record->close(writer);
      wall_load.close(r.wall_load, writer);
      dem_->check(r.dem);
      if ((step - 1) % probe_every != 0) nodes.record(fe_->transient_time(), fe_->displacement(), r);
      if (writer) dem_->write_energy(*writer, r.max_relative_energy_error);
      if (last_snapshot != step - 1) disc_snapshot(step - 1);
      break;
    }
    // A step the FE skipped at rest (FeAnalysis: the body in equilibrium, its loads unchanged)
    // left u and v as they were: u_n, v_n and the kinematics from them still hold.
    if (fe_moved) {
      fe_->displacement(u_n);
      fe_->velocity(v_n);
      if (loops_) loops_->kinematics(u_n, v_n, edge_base);
      else layout_->kinematics(u_n, v_n, base);
    }
    if (loops_) {
      // Edge mode: the same straight path for every boundary vertex.
      for (std::size_t l = 0; l < edges.size(); ++l)
        for (std::size_t q = 0; q < edges.lines[l].points.size(); ++q) {
          edge_start.lines[l].points[q] = edges.lines[l].points[q];
          edge_rate.velocity[l][q] = (edge_base.lines[l].points[q] +
                                      big * edge_base.velocity[l][q] - edges.lines[l].points[q]) /
                                     big;
        }
    }

    impulse.setZero();
    if (interface) {
      // Lockstep with pinballs: the interface is solved within the step, so that the pinballs
      // end where the FE step under their forces ends (pinball_interface.h).
      sim.begin_step();
      interface->solve(sim, u_n, big);
      sim.end_step();
      for (const PinballForce& f : sim.pinball_forces())
        layout_->scatter_force(f.pinball, dt * f.force, dt * f.moment, impulse);
    }
    // Otherwise (substeps, or the edge mode) each pinball moves on a straight path from where
    // the DEM last had it to the FE prediction for the end of the step, x_n + DT v_n: its path
    // is continuous and its velocity is its actual rate, so the DEM ledger sees no jumps; the
    // prediction error of the previous step (second order in DT) is spread over this one.
    for (std::size_t q = 0; !interface && q < pins.size(); ++q) {
      start_x[q] = pins.x[q];
      start_y[q] = pins.y[q];
      rate_x[q] = (base.x[q] + big * base.vx[q] - start_x[q]) / big;
      rate_y[q] = (base.y[q] + big * base.vy[q] - start_y[q]) / big;
    }
    for (int k = 1; !interface && k <= n_sub; ++k) {
      const double s = k * dt;
      for (std::size_t q = 0; q < pins.size(); ++q) {
        pins.x[q] = start_x[q] + s * rate_x[q];
        pins.y[q] = start_y[q] + s * rate_y[q];
        pins.vx[q] = rate_x[q];
        pins.vy[q] = rate_y[q];
        pins.omega[q] = base.omega[q];
      }
      for (std::size_t l = 0; l < edges.size(); ++l)
        for (std::size_t q = 0; q < edges.lines[l].points.size(); ++q) {
          edges.lines[l].points[q] = edge_start.lines[l].points[q] + s * edge_rate.velocity[l][q];
          edges.velocity[l][q] = edge_rate.velocity[l][q];
        }
      sim.step();
      for (const PinballForce& f : sim.pinball_forces())
        layout_->scatter_force(f.pinball, dt * f.force, dt * f.moment, impulse);
      if (loops_)
        for (const EdgeForce& f : sim.edge_forces()) loops_->scatter_force(f, dt, impulse);
    }
    load = impulse / big;
    const Clock::time_point t_fe = Clock::now();
    const long rested = r.fe.steps_at_rest;
    fe_->step_transient(&load, r.fe, writer);
    if (fe_load_observer_) fe_load_observer_(step, load);
    if (interface_record) interface_record->add(step, load, writer, step == n_steps);
    wall_load.add(step, load, r.wall_load, writer, step == n_steps);
    fe_moved = r.fe.steps_at_rest == rested;
    if (fe_moved) nodes.moved();
    const Clock::time_point t_fe_done = Clock::now();
    r.phases.fe_solve += seconds(t_fe, t_fe_done);
    {
      const DemSystem::PhaseTimes p = sim.phase_times();
      const double dem_now = p.detection + p.forces + p.integration;
      r.phases.coupling += seconds(t_step, t_fe) - (dem_now - dem_timed);
      dem_timed = dem_now;
    }
    dem_->check(r.dem);
    rocks.observe(sim, r);
    // The ledger is evaluated on the same steps with or without a results file, so that its
    // largest error does not depend on what is written.
    const bool energy_step = step % energy_every == 0 || step == n_steps;
    const bool write_energy = writer && energy_step;
    if (energy_step || step % kEnergyEvery == 0) {
      // The ledger (between evaluations NaN still stops the run at once: step_transient checks
      // the FE state through its work sums every step).
      const double energy = coupled_energy();
      const double error = coupled_error(energy);
      if (!std::isfinite(error))
        throw SolverError(scene_.source_path +
                          ": the coupled state became NaN or infinite at t = " +
                          std::to_string(fe_->transient_time()) + " s");
      r.max_relative_energy_error = std::max(r.max_relative_energy_error, error);
      r.wall_relative_energy_error = wall_error();
      r.wall_relative_energy_error_max =
          std::max(r.wall_relative_energy_error_max, r.wall_relative_energy_error);
      if (energy > e0 && error > scene_.dem.energy_tolerance) {
        std::ostringstream msg;
        msg.precision(3);
        msg << scene_.source_path << ": the FE-DEM coupling created energy (" << 100.0 * error
            << " % of the energy in motion) by t = " << fe_->transient_time()
            << " s: analysis.transient.dt = " << big << " s is too long for the contact on the "
            << "lightest node (staggered limit " << staggered_limit_
            << " s); lower analysis.transient.dt to " << scene_.dem.safety * staggered_limit_
            << " s or below, or soften dem.stiffness";
        throw SolverError(msg.str());
      }
      // With the interface solved the wall ledger is exact to the solve's tolerance: once the
      // wall holds a share of the rocks' energy worth the name, a wall ledger off by more than
      // kWallLedgerStop means the solve failed, and the run stops (its stresses would carry
      // that error). The predicted interface lags by a step at every contact onset, so its
      // ledger is only reported (and warned about at the end).
      if (interface && r.wall_relative_energy_error > kWallLedgerStop &&
          wall_energy_peak + wall_work_peak > kWallShareFloor * sim.energy_scale()) {
        std::ostringstream msg;
        msg.precision(3);
        msg << scene_.source_path << ": the wall's ledger is off by "
            << 100.0 * r.wall_relative_energy_error << " % by t = " << fe_->transient_time()
            << " s (work of the rocks on the wall " << sim.energy().transferred
            << " J, work the wall received " << fe_->extra_work() << " J; interface solve: "
            << interface->stats().unconverged << " steps unconverged): lower "
            << "analysis.transient.dt (now " << big << " s)";
        throw SolverError(msg.str());
      }
      if (write_energy) dem_->write_energy(*writer, error);
    }
    if (step % probe_every == 0 || step == n_steps) {
      fe_->displacement(u_rec);
      nodes.record(fe_->transient_time(), u_rec, r);
    }
    maybe_disc_snapshot(step);
    if (progress && (step % report_every == 0 || step == n_steps))
      progress(static_cast<double>(step) / static_cast<double>(n_steps));
    r.phases.output += seconds(t_fe_done, Clock::now());
    ++r.phases.steps;
  }
  {
    const DemSystem::PhaseTimes p = sim.phase_times();
    r.phases.detection = p.detection;
    r.phases.contact_forces = p.forces;
    r.phases.dem_integration = p.integration;
    sim.set_phase_timing(false);
  }

  // Critical nodes: the K highest peaks.
  nodes.finish(mesh, scene_.coupling.critical_nodes, writer, r);
  rocks.finish(sim, scene_.dem.thickness, scene_.dem.blocks ? scene_.dem.effective_width : 0.0, r);
  r.time_reached = r.fe.time_reached = r.dem.time_reached = fe_->transient_time();
  r.dem.cancelled = r.cancelled;
  r.dem.discs_removed = sim.removed_count();
  r.dem.final_energy = sim.energy();
  r.dem.initial_energy = sim.initial_energy();
  r.transferred = sim.energy().transferred;
  r.received = fe_->extra_work();
  r.fe_numerical_dissipation = fe_->numerical_dissipation();
  r.interface_solved = interface != nullptr;
  if (interface) r.interface = interface->stats();
  r.wall_relative_energy_error = wall_error();
  r.warnings = warnings_;
  if (r.wall_relative_energy_error > kWallLedgerWarn) {
    std::ostringstream msg;
    msg.precision(3);
    msg << "the wall's ledger is off by " << 100.0 * r.wall_relative_energy_error
        << " % at the end (work of the rocks on the wall " << r.transferred
        << " J, work the wall received " << r.received << " J): the wall's stresses carry an "
        << "error of that order; lower analysis.transient.dt (now " << big << " s)";
    r.warnings.push_back(msg.str());
  }
  r.staggered_limit = staggered_limit_;
  for (const auto& w : r.fe.warnings) r.warnings.push_back(w);
  for (const auto& w : r.dem.warnings) r.warnings.push_back(w);
  if (writer) writer->flush();
  r.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  r.fe.wall_time_s = r.dem.wall_time_s = r.wall_time_s;
  return r;
}

}  // namespace iw
