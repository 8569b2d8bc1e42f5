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
#include "core/sim/step_loop.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numeric>
#include <numbers>
#include <optional>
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
  if (edges) edge_layout_ = std::make_unique<EdgeLayout>(model.mesh(), 0);

  DemCouplingInputs in;
  if (edges) in.fe.edges = edge_layout_->initial();
  else in.fe.pinballs = layout_->initial();
  if (!edges && !scene.coupling.pinball_spheres) layout_->add_faces(in.fe.pinballs);
  if (scene.transient.static_start) {
    // The discs meet the body where it rests under its own loads.
    const Eigen::VectorXd u0 = model.solve_static(fe_->load_at(0.0));
    const Eigen::VectorXd v0 = Eigen::VectorXd::Zero(model.n_dofs());
    if (edges) edge_layout_->kinematics(u0, v0, in.fe.edges);
    else layout_->kinematics(u0, v0, in.fe.pinballs);
  }
  const CouplingSpec& c = scene.coupling;
  // Every connected part of the mesh is a body of its own, with the coupling's surface.
  const int n_bodies = layout_->n_bodies();
  in.fe.surfaces.assign(static_cast<std::size_t>(std::max(1, n_bodies)),
                        {c.e_n, c.e_t, c.mu, c.rolling_resistance, c.R_t});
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

// One coupled run from its start (or a checkpoint) to its end: the loop's state, and the
// begin / step / stop / finish parts of CoupledAnalysis::run.
class CoupledAnalysis::Run {
 public:
  Run(CoupledAnalysis& a, ResultsWriter* writer, CheckpointReader* resume);
  long first_step() const { return first_step_; }
  long n_steps() const { return n_steps_; }
  /// FE step `step` (1-based) with the DEM steps within it, and what is recorded after it.
  void step(long step);
  /// The cancel flag stopped the run before `step`: every series closed at the state reached.
  void stop(long step);
  /// The checkpoint of a run to go on with step `next_step` (after the results position).
  void save(CheckpointWriter& out, long next_step);
  CoupledRunResult finish();

 private:
  using Clock = std::chrono::steady_clock;

  void describe();
  void begin_records(CheckpointReader* resume);
  void restore(CheckpointReader& in);
  /// The DEM steps of FE step `step`: the pinballs (or the FE edges) moved over the step,
  /// and the rocks' impulse on the wall gathered into impulse_.
  void dem_steps();
  /// The coupled and wall ledgers on the steps that evaluate them; throws SolverError when the
  /// coupling created energy or the interface solve failed.
  void check_ledgers(long step);
  void disc_snapshot(long step);
  void maybe_disc_snapshot(long step) {
    if (schedule_.due(step)) disc_snapshot(step);
  }
  /// Coupled ledger: DEM total without the transfer, plus the FE energy without the coupling
  /// load's work; constant up to the coupling error.
  double coupled_energy() const {
    return sim_.energy().total() - sim_.energy().transferred + fe_.transient_energy_without_extra();
  }
  double coupled_error(double energy) const {
    const double scale =
        std::max({sim_.energy_scale(), fe_.kinetic_energy() + fe_.strain_energy(), 1e-300});
    return std::abs(energy - e0_) / scale;
  }
  /// Wall ledger: the work the rocks did on the wall (the DEM's booking) against the work the
  /// coupling load did on it (the FE's), relative to the wall's own energy: the largest kinetic
  /// plus strain energy it has had (above a static start) plus the largest work it had received
  /// (docs/design.md, "FE-DEM coupling").
  double wall_error() {
    wall_energy_peak_ = std::max(wall_energy_peak_, fe_.kinetic_energy() + fe_.strain_energy() -
                                                        fe_.initial_strain_energy());
    wall_work_peak_ = std::max(wall_work_peak_, std::abs(fe_.extra_work()));
    const double scale = std::max(wall_energy_peak_ + wall_work_peak_, 1e-300);
    return std::abs(sim_.energy().transferred - fe_.extra_work()) / scale;
  }

  CoupledAnalysis& a_;
  const Scene& scene_;
  FeAnalysis& fe_;
  DemAnalysis& dem_;
  ResultsWriter* writer_;
  const Clock::time_point start_ = Clock::now();
  CoupledRunResult r_;
  DemSystem& sim_;
  const FeModel& model_;
  const FeMesh& mesh_;
  const int n_sub_;
  const double big_, dt_;   ///< the FE step DT and the DEM step [s]
  long n_steps_ = 0, first_step_ = 1;
  std::optional<RockWatch> rocks_;
  std::optional<NodeStressHistory> nodes_;
  double e0_ = 0.0, wall_energy_peak_ = 0.0, wall_work_peak_ = 0.0;
  /// output.interface_loads: the coupling load of every FE step (core/sim/interface_record.h).
  std::unique_ptr<InterfaceRecord> interface_record_;
  std::optional<WallLoadRecord> wall_load_;
  SnapshotSchedule schedule_;
  long last_snapshot_ = -1;
  /// The interface solved within the step: lockstep (one DEM step per FE step) with pinballs.
  std::unique_ptr<PinballInterface> interface_;
  // Buffers of the loop, sized once: no heap allocation per step.
  Pinballs base_;   ///< the pinballs' kinematics at the start of the FE step
  FeEdges edge_base_, edge_start_, edge_rate_;
  Eigen::VectorXd impulse_, load_, u_n_, v_n_, u_rec_;
  std::vector<double> start_x_, start_y_, rate_x_, rate_y_;
  long energy_every_ = 1;
  bool fe_moved_ = true;   ///< u_n, v_n and base are to be taken from the FE state
  double dem_timed_ = 0.0;   ///< DEM phase sums at the last look
};

CoupledAnalysis::Run::Run(CoupledAnalysis& a, ResultsWriter* writer, CheckpointReader* resume)
    : a_(a),
      scene_(a.scene_),
      fe_(*a.fe_),
      dem_(*a.dem_),
      writer_(writer),
      r_{},
      sim_((r_.dem = dem_.setup(), dem_.system())),
      model_(fe_.model()),
      mesh_(model_.mesh()),
      n_sub_(dem_.substeps()),
      big_(scene_.transient.dt),
      dt_(sim_.parameters().dt) {
  describe();
  // A resumed run sets up the FE part again without writing it (the file has it already).
  ResultsWriter* first = resume ? nullptr : writer_;
  fe_.run_static_and_modal(r_.fe, first);
  fe_.set_energy_every(kEnergyEvery);
  fe_.begin_transient(r_.fe, first);
  n_steps_ = fe_.transient_steps();
  r_.dem.steps = n_steps_ * n_sub_;
  r_.dem.duration = static_cast<double>(n_steps_) * big_;
  for (const auto& e : r_.fe.effects) r_.effects.push_back(e);
  for (const auto& e : r_.dem.effects)
    if (std::find(r_.effects.begin(), r_.effects.end(), e) == r_.effects.end())
      r_.effects.push_back(e);

  // The rocks at the wall line, against the wall's horizontal extent.
  rocks_.emplace(sim_, mesh_.nodes.col(0).minCoeff(), mesh_.nodes.col(0).maxCoeff());
  r_.highest_at_wall = -std::numeric_limits<double>::infinity();
  e0_ = coupled_energy();
  // The nodal stresses, recovered when critical nodes are asked for or the design is checked.
  nodes_.emplace(model_, scene_.coupling.critical_nodes > 0 || scene_.design.enabled);
  begin_records(resume);
  if (resume) {
    restore(*resume);
  } else {
    if (writer_) {
      dem_.write_initial(*writer_);
      dem_.write_energy(*writer_, 0.0);
    }
    nodes_->record(0.0, fe_.displacement(), r_);
    maybe_disc_snapshot(0);
    rocks_->observe(sim_, r_);
    r_.dem.max_speed = sim_.max_speed();
  }

  const Pinballs& pins = sim_.pinballs();
  base_ = pins;
  const FeEdges& edges = sim_.fe_edges();
  edge_base_ = edge_start_ = edge_rate_ = edges;
  const Eigen::Index n = model_.n_dofs();
  impulse_.resize(n);
  load_.resize(n);
  u_n_.resize(n);
  v_n_.resize(n);
  u_rec_.resize(n);
  start_x_.resize(pins.size());
  start_y_.resize(pins.size());
  rate_x_.resize(pins.size());
  rate_y_.resize(pins.size());
  energy_every_ = std::max<long>(1, n_steps_ / 2000);
  sim_.set_phase_timing(true);
}

void CoupledAnalysis::Run::describe() {
  r_.substeps = n_sub_;
  r_.fe_dt = big_;
  r_.dem_dt = dt_;
  r_.pinballs = static_cast<int>(sim_.pinballs().size());
  r_.mode = a_.edge_layout_ ? "edges" : "pinballs";
  r_.node_mass_min = a_.node_mass_min_;
  r_.pinball_radius_min = a_.edge_layout_ ? 0.0 : std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; !a_.edge_layout_ && k < a_.layout_->size(); ++k) {
    r_.pinball_radius_min = std::min(r_.pinball_radius_min, a_.layout_->radius(k));
    r_.pinball_radius_max = std::max(r_.pinball_radius_max, a_.layout_->radius(k));
  }
}

void CoupledAnalysis::Run::begin_records(CheckpointReader* resume) {
  if (scene_.output.interface_loads) {
    interface_record_ = std::make_unique<InterfaceRecord>(
        InterfaceRecord::reachable_nodes(mesh_, *a_.layout_), model_.n_dofs(),
        scene_.output.interface_loads_every, big_);
    if (writer_ && !resume) interface_record_->start(*writer_);
  }
  // Rows of about 0.1 ms (whole FE steps): fine enough for the rigid-block checks to see every
  // contact pulse (a few ms long), and independent of the output settings.
  const int wall_every = std::max(1, static_cast<int>(std::floor(1e-4 / big_ + 1e-9)));
  wall_load_.emplace(mesh_, InterfaceRecord::reachable_nodes(mesh_, *a_.layout_), wall_every,
                     big_);
  if (writer_ && !resume) WallLoadRecord::start(*writer_);
  schedule_ = SnapshotSchedule(scene_.output.snapshots, big_, n_steps_);
  if (n_sub_ == 1 && !a_.edge_layout_ && scene_.coupling.interface_solve)
    interface_ = std::make_unique<PinballInterface>(fe_, *a_.layout_);
}

void CoupledAnalysis::Run::disc_snapshot(long step) {
  last_snapshot_ = step;
  if (writer_) dem_.write_snapshot(*writer_);
  // A light copy for reports: the rocks and the wall's displacement and nodal von Mises.
  CoupledSnapshot snap;
  snap.t = static_cast<double>(step) * big_;
  const Discs& d = sim_.discs();
  snap.x.assign(d.x.begin(), d.x.end());
  snap.y.assign(d.y.begin(), d.y.end());
  snap.radius.assign(d.radius.begin(), d.radius.end());
  snap.displacement = fe_.displacement();
  snap.von_mises = recover_stress(model_, snap.displacement).von_mises_nodal;
  r_.snapshots.push_back(std::move(snap));
}

// Checkpoint: everything the loop carries from one FE step to the next.
void CoupledAnalysis::Run::save(CheckpointWriter& out, long next_step) {
  out.tag("coupled_run");
  fe_.save_transient(out, r_.fe);
  sim_.save_state(out);
  out.put<std::int64_t>(next_step);
  rocks_->save(out);
  nodes_->save(out);
  out.put<std::uint64_t>(schedule_.taken());
  out.put<std::int64_t>(last_snapshot_);
  out.put<std::uint64_t>(r_.snapshots.size());
  for (const CoupledSnapshot& c : r_.snapshots) {
    out.put(c.t);
    out.put(c.x);
    out.put(c.y);
    out.put(c.radius);
    out.put(c.displacement);
    out.put(c.von_mises);
  }
  for (double x : {e0_, wall_energy_peak_, wall_work_peak_, r_.wall_relative_energy_error_max,
                   r_.highest_at_wall, r_.max_tension, r_.max_tension_time, r_.max_compression,
                   r_.max_compression_time, r_.max_relative_energy_error, r_.dem.max_speed,
                   r_.dem.max_relative_energy_error})
    out.put(x);
  out.put(r_.max_tension_node);
  out.put(r_.max_compression_node);
  if (interface_) interface_->save(out);
  if (interface_record_) interface_record_->save(out);
  wall_load_->save(out, r_.wall_load);
  out.tag("coupled_run_end");
}

void CoupledAnalysis::Run::restore(CheckpointReader& in) {
  in.tag("coupled_run");
  fe_.restore_transient(in, r_.fe);
  sim_.restore_state(in);
  first_step_ = static_cast<long>(in.get<std::int64_t>());
  if (first_step_ < 1 || first_step_ > n_steps_ + 1) in.damaged("its step is outside the run");
  rocks_->restore(in);
  nodes_->restore(in);
  schedule_.set_taken(in.get<std::uint64_t>());
  last_snapshot_ = static_cast<long>(in.get<std::int64_t>());
  r_.snapshots.resize(in.count(8));
  for (CoupledSnapshot& c : r_.snapshots) {
    in.get(c.t);
    in.get(c.x);
    in.get(c.y);
    in.get(c.radius);
    in.get(c.displacement);
    in.get(c.von_mises);
  }
  for (double* x : {&e0_, &wall_energy_peak_, &wall_work_peak_,
                    &r_.wall_relative_energy_error_max, &r_.highest_at_wall, &r_.max_tension,
                    &r_.max_tension_time, &r_.max_compression, &r_.max_compression_time,
                    &r_.max_relative_energy_error, &r_.dem.max_speed,
                    &r_.dem.max_relative_energy_error})
    in.get(*x);
  in.get(r_.max_tension_node);
  in.get(r_.max_compression_node);
  if (interface_) interface_->restore(in);
  if (interface_record_) interface_record_->restore(in);
  wall_load_->restore(in, r_.wall_load);
  in.tag("coupled_run_end");
}

void CoupledAnalysis::Run::stop(long step) {
  // Stopped: the state reached closes every series and is the last snapshot.
  r_.cancelled = true;
  fe_.stop_transient(r_.fe, writer_);
  if (interface_record_) interface_record_->close(writer_);
  wall_load_->close(r_.wall_load, writer_);
  dem_.check(r_.dem);
  if ((step - 1) % scene_.output.probe_every != 0)
    nodes_->record(fe_.transient_time(), fe_.displacement(), r_);
  if (writer_) dem_.write_energy(*writer_, r_.max_relative_energy_error);
  if (last_snapshot_ != step - 1) disc_snapshot(step - 1);
}

void CoupledAnalysis::Run::dem_steps() {
  Pinballs& pins = sim_.pinballs();
  FeEdges& edges = sim_.fe_edges();
  const PinballLayout& layout = *a_.layout_;
  // A step the FE skipped at rest (FeAnalysis: the body in equilibrium, its loads unchanged)
  // left u and v as they were: u_n, v_n and the kinematics from them still hold.
  if (fe_moved_) {
    fe_.displacement(u_n_);
    fe_.velocity(v_n_);
    if (a_.edge_layout_) a_.edge_layout_->kinematics(u_n_, v_n_, edge_base_);
    else layout.kinematics(u_n_, v_n_, base_);
  }
  if (a_.edge_layout_) {
    // Edge mode: the same straight path for every boundary vertex.
    for (std::size_t l = 0; l < edges.size(); ++l)
      for (std::size_t q = 0; q < edges.lines[l].points.size(); ++q) {
        edge_start_.lines[l].points[q] = edges.lines[l].points[q];
        edge_rate_.velocity[l][q] = (edge_base_.lines[l].points[q] +
                                     big_ * edge_base_.velocity[l][q] - edges.lines[l].points[q]) /
                                    big_;
      }
  }

  impulse_.setZero();
  if (interface_) {
    // Lockstep with pinballs: the interface is solved within the step, so that the pinballs
    // end where the FE step under their forces ends (pinball_interface.h).
    sim_.begin_step();
    interface_->solve(sim_, u_n_, big_);
    sim_.end_step();
    for (const PinballForce& f : sim_.pinball_forces())
      layout.scatter_force(f.pinball, dt_ * f.force, dt_ * f.moment, impulse_);
    return;
  }
  // Otherwise (substeps, or the edge mode) each pinball moves on a straight path from where
  // the DEM last had it to the FE prediction for the end of the step, x_n + DT v_n: its path
  // is continuous and its velocity is its actual rate, so the DEM ledger sees no jumps; the
  // prediction error of the previous step (second order in DT) is spread over this one.
  for (std::size_t q = 0; q < pins.size(); ++q) {
    start_x_[q] = pins.x[q];
    start_y_[q] = pins.y[q];
    rate_x_[q] = (base_.x[q] + big_ * base_.vx[q] - start_x_[q]) / big_;
    rate_y_[q] = (base_.y[q] + big_ * base_.vy[q] - start_y_[q]) / big_;
  }
  for (int k = 1; k <= n_sub_; ++k) {
    const double s = k * dt_;
    for (std::size_t q = 0; q < pins.size(); ++q) {
      pins.x[q] = start_x_[q] + s * rate_x_[q];
      pins.y[q] = start_y_[q] + s * rate_y_[q];
      pins.vx[q] = rate_x_[q];
      pins.vy[q] = rate_y_[q];
      pins.omega[q] = base_.omega[q];
    }
    for (std::size_t l = 0; l < edges.size(); ++l)
      for (std::size_t q = 0; q < edges.lines[l].points.size(); ++q) {
        edges.lines[l].points[q] = edge_start_.lines[l].points[q] + s * edge_rate_.velocity[l][q];
        edges.velocity[l][q] = edge_rate_.velocity[l][q];
      }
    sim_.step();
    for (const PinballForce& f : sim_.pinball_forces())
      layout.scatter_force(f.pinball, dt_ * f.force, dt_ * f.moment, impulse_);
    if (a_.edge_layout_)
      for (const EdgeForce& f : sim_.edge_forces())
        a_.edge_layout_->scatter_force(f, dt_, impulse_);
  }
}

void CoupledAnalysis::Run::check_ledgers(long step) {
  // The ledger is evaluated on the same steps with or without a results file, so that its
  // largest error does not depend on what is written.
  const bool energy_step = step % energy_every_ == 0 || step == n_steps_;
  const bool write_energy = writer_ && energy_step;
  if (!energy_step && step % kEnergyEvery != 0) return;
  // The ledger (between evaluations NaN still stops the run at once: step_transient checks
  // the FE state through its work sums every step).
  const double energy = coupled_energy();
  const double error = coupled_error(energy);
  if (!std::isfinite(error))
    throw SolverError(scene_.source_path + ": the coupled state became NaN or infinite at t = " +
                      std::to_string(fe_.transient_time()) + " s");
  r_.max_relative_energy_error = std::max(r_.max_relative_energy_error, error);
  r_.wall_relative_energy_error = wall_error();
  r_.wall_relative_energy_error_max =
      std::max(r_.wall_relative_energy_error_max, r_.wall_relative_energy_error);
  if (energy > e0_ && error > scene_.dem.energy_tolerance) {
    std::ostringstream msg;
    msg.precision(3);
    msg << scene_.source_path << ": the FE-DEM coupling created energy (" << 100.0 * error
        << " % of the energy in motion) by t = " << fe_.transient_time()
        << " s: analysis.transient.dt = " << big_ << " s is too long for the contact on the "
        << "lightest node (staggered limit " << a_.staggered_limit_
        << " s); lower analysis.transient.dt to " << scene_.dem.safety * a_.staggered_limit_
        << " s or below, or soften dem.stiffness";
    throw SolverError(msg.str());
  }
  // With the interface solved the wall ledger is exact to the solve's tolerance: once the
  // wall holds a share of the rocks' energy worth the name, a wall ledger off by more than
  // kWallLedgerStop means the solve failed, and the run stops (its stresses would carry
  // that error). The predicted interface lags by a step at every contact onset, so its
  // ledger is only reported (and warned about at the end).
  if (interface_ && r_.wall_relative_energy_error > kWallLedgerStop &&
      wall_energy_peak_ + wall_work_peak_ > kWallShareFloor * sim_.energy_scale()) {
    std::ostringstream msg;
    msg.precision(3);
    msg << scene_.source_path << ": the wall's ledger is off by "
        << 100.0 * r_.wall_relative_energy_error << " % by t = " << fe_.transient_time()
        << " s (work of the rocks on the wall " << sim_.energy().transferred
        << " J, work the wall received " << fe_.extra_work() << " J; interface solve: "
        << interface_->stats().unconverged << " steps unconverged): lower "
        << "analysis.transient.dt (now " << big_ << " s)";
    throw SolverError(msg.str());
  }
  if (write_energy) dem_.write_energy(*writer_, error);
}

void CoupledAnalysis::Run::step(long step) {
  auto seconds = [](Clock::time_point x, Clock::time_point y) {
    return std::chrono::duration<double>(y - x).count();
  };
  const Clock::time_point t_step = Clock::now();
  dem_steps();
  load_ = impulse_ / big_;
  const Clock::time_point t_fe = Clock::now();
  const long rested = r_.fe.steps_at_rest;
  fe_.step_transient(&load_, r_.fe, writer_);
  if (a_.fe_load_observer_) a_.fe_load_observer_(step, load_);
  if (interface_record_) interface_record_->add(step, load_, writer_, step == n_steps_);
  wall_load_->add(step, load_, r_.wall_load, writer_, step == n_steps_);
  fe_moved_ = r_.fe.steps_at_rest == rested;
  if (fe_moved_) nodes_->moved();
  const Clock::time_point t_fe_done = Clock::now();
  r_.phases.fe_solve += seconds(t_fe, t_fe_done);
  {
    const DemSystem::PhaseTimes p = sim_.phase_times();
    const double dem_now = p.detection + p.forces + p.integration;
    r_.phases.coupling += seconds(t_step, t_fe) - (dem_now - dem_timed_);
    dem_timed_ = dem_now;
  }
  dem_.check(r_.dem);
  rocks_->observe(sim_, r_);
  check_ledgers(step);
  if (step % scene_.output.probe_every == 0 || step == n_steps_) {
    fe_.displacement(u_rec_);
    nodes_->record(fe_.transient_time(), u_rec_, r_);
  }
  maybe_disc_snapshot(step);
  r_.phases.output += seconds(t_fe_done, Clock::now());
  ++r_.phases.steps;
}

CoupledRunResult CoupledAnalysis::Run::finish() {
  {
    const DemSystem::PhaseTimes p = sim_.phase_times();
    r_.phases.detection = p.detection;
    r_.phases.contact_forces = p.forces;
    r_.phases.dem_integration = p.integration;
    sim_.set_phase_timing(false);
  }
  // Critical nodes: the K highest peaks.
  nodes_->finish(mesh_, scene_.coupling.critical_nodes, writer_, r_);
  rocks_->finish(sim_, scene_.dem.thickness, scene_.dem.blocks ? scene_.dem.effective_width : 0.0,
                 r_);
  r_.time_reached = r_.fe.time_reached = r_.dem.time_reached = fe_.transient_time();
  r_.dem.cancelled = r_.cancelled;
  r_.dem.discs_removed = sim_.removed_count();
  r_.dem.final_energy = sim_.energy();
  r_.dem.initial_energy = sim_.initial_energy();
  r_.transferred = sim_.energy().transferred;
  r_.received = fe_.extra_work();
  r_.fe_numerical_dissipation = fe_.numerical_dissipation();
  r_.interface_solved = interface_ != nullptr;
  if (interface_) r_.interface = interface_->stats();
  r_.wall_relative_energy_error = wall_error();
  r_.warnings = a_.warnings_;
  if (r_.wall_relative_energy_error > kWallLedgerWarn) {
    std::ostringstream msg;
    msg.precision(3);
    msg << "the wall's ledger is off by " << 100.0 * r_.wall_relative_energy_error
        << " % at the end (work of the rocks on the wall " << r_.transferred
        << " J, work the wall received " << r_.received << " J): the wall's stresses carry an "
        << "error of that order; lower analysis.transient.dt (now " << big_ << " s)";
    r_.warnings.push_back(msg.str());
  }
  r_.staggered_limit = a_.staggered_limit_;
  for (const auto& w : r_.fe.warnings) r_.warnings.push_back(w);
  for (const auto& w : r_.dem.warnings) r_.warnings.push_back(w);
  if (writer_) writer_->flush();
  r_.wall_time_s = std::chrono::duration<double>(Clock::now() - start_).count();
  r_.fe.wall_time_s = r_.dem.wall_time_s = r_.wall_time_s;
  return std::move(r_);
}

CoupledRunResult CoupledAnalysis::run(ResultsWriter* writer, const ProgressCallback& progress,
                                      CheckpointReader* resume) {
  Run run(*this, writer, resume);
  run_steps(
      run.first_step(), run.n_steps(), cancel_, checkpoint_, writer, progress,
      [&](long step) { run.step(step); },
      [&](CheckpointWriter& out, long step) { run.save(out, step); },
      [&](long step) { run.stop(step); });
  return run.finish();
}

}  // namespace iw
