// The analysis driver for an FE body: assembles what the scene asks for and steps it.
#include "core/sim/fe_analysis.h"

#include "core/error.h"
#include "core/fem/elements.h"
#include "core/io/results_writer.h"
#include "core/modal/modal.h"
#include "core/sim/checkpoint.h"
#include "core/sim/step_loop.h"
#include "core/sim/snapshot_schedule.h"
#include "core/time/ss22.h"
#include "core/time/time_function.h"

#include <Eigen/SparseCholesky>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>
#include <sstream>

namespace iw {
namespace {

Elastic2D make_material(const Scene& scene, const BodySpec& body) {
  const MaterialSpec& m = scene.material(body.material);
  Elastic2D mat;
  mat.youngs_modulus = m.youngs_modulus;
  mat.poisson_ratio = m.poisson_ratio;
  mat.density = m.density;
  mat.thickness = body.thickness;
  mat.plane = body.plane;
  return mat;
}

Eigen::MatrixX2d nodal_pairs(const FeMesh& mesh, const Eigen::VectorXd& full) {
  Eigen::MatrixX2d m(mesh.n_nodes(), 2);
  for (int i = 0; i < mesh.n_nodes(); ++i) m.row(i) << full(2 * i), full(2 * i + 1);
  return m;
}

std::string where(const Scene& scene, const std::string& what) {
  return scene.source_path + ": " + what + ": ";
}

}  // namespace

std::optional<FeRunResult::MaterialDamping> material_rayleigh(const Scene& scene,
                                                              const FeModel& supported) {
  const double zeta = scene.material(single_fe_body(scene).material).damping_ratio;
  if (!(zeta > 0.0)) return std::nullopt;
  const SparseMatrix k_ff = supported.restrict_to_free(supported.stiffness());
  const SparseMatrix m_ff = supported.restrict_to_free(supported.mass());
  const ModalResult modes = lowest_modes(k_ff, m_ff, 2);
  if (modes.omega.size() < 2 || !(modes.omega[0] > 1e-6 * modes.omega[1]))
    throw InputError(where(scene, "materials") + "damping_ratio needs a supported body with two "
                     "elastic modes (this one moves as a rigid body: fix it with [[supports]])");
  const RayleighCoefficients c = rayleigh_from_targets(modes.omega[0], zeta, modes.omega[1], zeta);
  return FeRunResult::MaterialDamping{zeta, modes.frequency_hz[0], modes.frequency_hz[1], c.a0,
                                      c.a1};
}

const BodySpec& single_fe_body(const Scene& scene) {
  if (scene.bodies.size() != 1)
    throw InputError(scene.source_path + ": bodies: this version analyses exactly one FE body, "
                     "the scene has " + std::to_string(scene.bodies.size()));
  return scene.bodies.front();
}

struct FeAnalysis::Transient {
  SparseMatrix k_ff, m_ff, c_ff;
  bool damped = false;
  std::unique_ptr<Ss22> integrator;
  Eigen::VectorXd u, v, a;   // free DOFs
  double dt = 0.0;
  long n_steps = 0, step = 0;
  double work = 0.0, extra_work = 0.0, dissipated = 0.0, strain0 = 0.0;
  // SS22's numerical dissipation (theta1 or theta2 above 1/2; docs/design.md, "Time
  // integration"), accumulated every step from its closed form.
  double numerical = 0.0;
  double theta1 = 0.5, theta2 = 0.5;
  bool numerically_damped = false;
  // Energies of the current state, evaluated when asked for (or every energy_every steps):
  // `energy_step` is the step they belong to.
  mutable double kinetic = 0.0, strain = 0.0;
  mutable long energy_step = -1;
  mutable Eigen::VectorXd product;   // M v, K u, C v buffer
  SnapshotSchedule snapshots;
  std::vector<Eigen::VectorXd> load_free;   // each scene load's force at the free DOFs
  Eigen::VectorXd u_old, v_old, f_avg, f_total, v_mid, extra, lag;
  mutable Eigen::VectorXd pred_f, pred_w, pred_rhs, pred_alpha;   // predict_free, load_response
  Eigen::SimplicialLDLT<SparseMatrix> mass_solver;
  // Rest: the body starts in equilibrium (a static start, or no load and no motion) and stays
  // there while every load's step average equals `rest_factor` bit for bit and no extra load
  // (the rocks) comes in; those steps skip the solve, the state being the equilibrium itself.
  bool at_rest = false;
  long steps_at_rest = 0;
  std::vector<double> rest_factor, factor;   // per scene load: at rest, and this step's average
  // A frictional base: its forces over the coming step (full and at the free DOFs), evaluated
  // at the step's predicted midpoint u_n + dt/2 v_n (update_base_force).
  Eigen::VectorXd base_full, base_free, base_u, base_v;
  Eigen::VectorXd base_applied;   // the forces of the step just taken (empty before the first)
};

FeAnalysis::FeAnalysis(const Scene& scene, FeMesh mesh) : scene_(scene) {
  const BodySpec& body = single_fe_body(scene);
  model_ = std::make_unique<FeModel>(std::move(mesh), make_material(scene, body), body.mass);
  effects_.push_back(body.order == 1 ? "fe_elastic_t3" : "fe_elastic_t6");
  if (scene.transient.enabled || scene.modal.enabled)
    effects_.push_back(body.mass == MassModel::lumped ? "fe_inertia_lumped"
                                                      : "fe_inertia_consistent");

  add_supports(scene);
  add_loads(scene);
  add_damping(scene, body);
  add_probes(scene);
  add_sections(scene);
}

void FeAnalysis::add_supports(const Scene& scene) {
  for (std::size_t i = 0; i < scene.supports.size(); ++i) {
    const SupportSpec& s = scene.supports[i];
    const std::string key = "supports[" + std::to_string(i) + "]";
    if (s.frictional && scene.supports.size() > 1)
      throw InputError(where(scene, key + ".type") + "a body on a frictional base has no other "
                       "supports (the scene has " + std::to_string(scene.supports.size()) + ")");
    try {
      if (s.frictional) {
        base_ = std::make_unique<FrictionalBase>(
            *model_, FrictionalBaseSpec{s.set, s.friction, s.subgrade_modulus,
                                        s.shear_subgrade_modulus, s.base_damping_ratio});
        base_stiffness_ = base_->linear_stiffness(model_->n_dofs());
        model_->add_stiffness(base_stiffness_);
      } else {
        model_->fix_nodes(model_->node_set(s.set), s.fix_x, s.fix_y);
      }
    } catch (const InputError& e) {
      throw InputError(where(scene, key + ".set") + e.what());
    }
  }
  if (base_) effects_.push_back("frictional_base");
  else if (!scene.supports.empty()) effects_.push_back("supports");
}

void FeAnalysis::add_loads(const Scene& scene) {
  bool has_point = false, has_pressure = false, has_gravity = false;
  for (std::size_t i = 0; i < scene.loads.size(); ++i) {
    const LoadSpec& l = scene.loads[i];
    const std::string key = "loads[" + std::to_string(i) + "]";
    try {
      Eigen::VectorXd f;
      switch (l.type) {
        case LoadType::point:
          if (l.at) {
            f = model_->point_load_at(*l.at, l.force);
          } else {
            const auto& nodes = model_->node_set(l.set);
            if (nodes.size() != 1)
              throw InputError("set '" + l.set + "' has " + std::to_string(nodes.size()) +
                               " nodes; a point load needs a set of one node, or 'at'");
            f = model_->point_load_at_node(nodes.front(), l.force);
          }
          has_point = true;
          break;
        case LoadType::edge_pressure:
          f = model_->edge_pressure(l.set, l.pressure);
          has_pressure = true;
          break;
        case LoadType::gravity:
          f = model_->gravity(l.acceleration);
          has_gravity = true;
          break;
      }
      loads_.push_back({std::move(f), TimeFunction(l.time)});
    } catch (const InputError& e) {
      throw InputError(where(scene, key) + e.what());
    }
  }
  if (has_point) effects_.push_back("point_load");
  if (has_pressure) effects_.push_back("edge_pressure");
  if (has_gravity) effects_.push_back("gravity");
  if (base_ && scene.transient.enabled && !has_gravity)
    throw InputError(where(scene, "supports[0].type") + "a wall on a frictional base needs its "
                     "weight: add a [[loads]] table with type = \"gravity\"");
}

void FeAnalysis::add_damping(const Scene& scene, const BodySpec& body) {
  // The wall's own stiffness, without the base springs (the transient's K and its damping).
  const SparseMatrix wall_k =
      base_ ? SparseMatrix(model_->stiffness() - base_stiffness_) : model_->stiffness();
  if (scene.damping.enabled && scene.transient.enabled &&
      (scene.damping.a0 != 0.0 || scene.damping.a1 != 0.0)) {
    damping_full_ = scene.damping.a0 * model_->mass() + scene.damping.a1 * wall_k;
    effects_.push_back("rayleigh_damping");
  }
  // Structural damping as a material property: Rayleigh with the ratio at the supported body's
  // first two modes (docs/design.md, "Structural damping").
  if (scene.transient.enabled && !base_) material_damping_ = material_rayleigh(scene, *model_);
  if (scene.transient.enabled && base_) {
    // On a frictional base the mass-proportional term would resist the wall's rigid slide and
    // rocking (Hall 2006): the damping keeps the stiffness term of the Rayleigh fit at the
    // fixed-base wall's first two modes, a1 K, and drops a0 M (docs/design.md, "Frictional
    // base").
    FeModel fixed(model_->mesh(), model_->material(), body.mass);
    fixed.fix_nodes(base_->nodes(), true, true);
    material_damping_ = material_rayleigh(scene, fixed);
    if (material_damping_) material_damping_->a0 = 0.0;
  }
  if (material_damping_) {
    damping_full_ = material_damping_->a0 * model_->mass() + material_damping_->a1 * wall_k;
    effects_.push_back("rayleigh_damping");
  }
}

void FeAnalysis::add_probes(const Scene& scene) {
  for (std::size_t i = 0; i < scene.output.probes.size(); ++i) {
    const ProbeSpec& p = scene.output.probes[i];
    const std::string key = "output.probes[" + std::to_string(i) + "]";
    try {
      Probe probe{p, {}, {}};
      if (p.at) {
        probe.stress = StressProbe::at_point(*model_, *p.at);
        std::array<double, 2> r{};
        const int e = model_->locate(*p.at, &r);
        Eigen::VectorXd n;
        Eigen::MatrixXd dn;
        shape_functions(model_->mesh().order, r[0], r[1], n, dn);
        probe.weights.resize(n.size(), 2);
        for (Eigen::Index k = 0; k < n.size(); ++k) {
          probe.weights(k, 0) = model_->mesh().elements(e, k);
          probe.weights(k, 1) = n(k);
        }
      } else {
        const auto& nodes = model_->node_set(p.set);
        if (nodes.size() != 1)
          throw InputError("set '" + p.set + "' has " + std::to_string(nodes.size()) +
                           " nodes; a probe needs a set of one node, or 'at'");
        probe.stress = StressProbe::at_node(*model_, nodes.front());
        probe.weights.resize(1, 2);
        probe.weights << nodes.front(), 1.0;
      }
      probes_.push_back(std::move(probe));
    } catch (const InputError& e) {
      throw InputError(where(scene, key) + e.what());
    }
  }
}

void FeAnalysis::add_sections(const Scene& scene) {
  for (std::size_t i = 0; i < scene.output.sections.size(); ++i) {
    const SectionSpec& s = scene.output.sections[i];
    try {
      sections_.emplace_back(s, model_->node_set(s.set));
    } catch (const InputError& e) {
      throw InputError(where(scene, "output.sections[" + std::to_string(i) + "].set") + e.what());
    }
  }
}

FeAnalysis::~FeAnalysis() = default;

Eigen::VectorXd FeAnalysis::load_at(double t) const {
  Eigen::VectorXd f = Eigen::VectorXd::Zero(model_->n_dofs());
  for (const auto& l : loads_) f += l.time.value(t) * l.force;
  return f;
}

Eigen::VectorXd FeAnalysis::load_average(double a, double b) const {
  Eigen::VectorXd f = Eigen::VectorXd::Zero(model_->n_dofs());
  for (const auto& l : loads_) f += l.time.average(a, b) * l.force;
  return f;
}

void FeAnalysis::record(double t, const Eigen::VectorXd& u, const Eigen::VectorXd& reactions,
                        FeRunResult& result, ResultsWriter* writer) const {
  const Elastic2D& mat = model_->material();
  for (std::size_t i = 0; i < probes_.size(); ++i) {
    const Probe& p = probes_[i];
    ProbeHistory& h = result.probes[i];
    const Eigen::Vector3d s = p.stress.evaluate(*model_, u);
    const double vm = mat.von_mises(s(0), s(1), s(2));
    double ux = 0.0, uy = 0.0;
    for (Eigen::Index k = 0; k < p.weights.rows(); ++k) {
      const int node = static_cast<int>(p.weights(k, 0));
      ux += p.weights(k, 1) * u(2 * node);
      uy += p.weights(k, 1) * u(2 * node + 1);
    }
    h.t.push_back(t);
    h.sigma_xx.push_back(s(0));
    h.sigma_yy.push_back(s(1));
    h.sigma_xy.push_back(s(2));
    h.von_mises.push_back(vm);
    h.ux.push_back(ux);
    h.uy.push_back(uy);
    if (vm > h.max_von_mises || h.t.size() == 1) {
      h.max_von_mises = vm;
      h.time_of_max = t;
    }
    if (writer) writer->append_probe(h.name, t, s(0), s(1), s(2), vm);
  }
  if (base_) {
    const BaseMotion m = base_->motion(u);
    BaseMotionHistory& h = *result.base_motion;
    h.t.push_back(t);
    h.slide.push_back(m.slide);
    h.rotation.push_back(m.rotation);
    h.uplift.push_back(m.uplift);
    if (writer) writer->append_base_motion(t, m.slide, m.rotation, m.uplift);
  }
  for (std::size_t i = 0; i < sections_.size(); ++i) {
    const SectionResultants r = section_resultants(model_->mesh(), sections_[i].second, reactions);
    SectionHistory& h = result.sections[i];
    h.t.push_back(t);
    h.normal.push_back(r.normal);
    h.shear.push_back(r.shear);
    h.moment.push_back(r.moment);
    if (writer) writer->append_section(h.name, t, r.normal, r.shear, r.moment);
  }
}

void FeAnalysis::run_static_and_modal(FeRunResult& result, ResultsWriter* writer) {
  if (!series_started_) start_series(result, writer);
  const FeMesh& mesh = model_->mesh();
  auto as_nodes = [&](const Eigen::VectorXd& full) { return nodal_pairs(mesh, full); };
  if (scene_.static_analysis.enabled) {
    // Static: every load at full magnitude (factor 1), time functions not applied.
    Eigen::VectorXd f = Eigen::VectorXd::Zero(model_->n_dofs());
    for (const auto& l : loads_) f += l.force;
    const Eigen::VectorXd u = model_->solve_static(f);
    // On a frictional base the static solve has the base bonded: its springs' forces.
    const Eigen::VectorXd reactions = sections_.empty() ? Eigen::VectorXd()
                                      : base_ ? Eigen::VectorXd(-(base_stiffness_ * u))
                                              : model_->reactions(u, f);
    record(0.0, u, reactions, result, writer);
    if (!scene_.transient.enabled)
      snapshot(0.0, u, Eigen::VectorXd::Zero(model_->n_dofs()), writer);
  }

  if (scene_.modal.enabled) {
    const SparseMatrix k_ff = model_->restrict_to_free(model_->stiffness());
    const SparseMatrix m_ff = model_->restrict_to_free(model_->mass());
    ModalResult modes = lowest_modes(k_ff, m_ff, scene_.modal.n_modes);
    result.modes_hz = modes.frequency_hz;
    if (writer) {
      std::vector<Eigen::MatrixX2d> shapes;
      for (Eigen::Index k = 0; k < modes.shapes.cols(); ++k)
        shapes.push_back(as_nodes(model_->expand(modes.shapes.col(k), true)));
      writer->write_modes(modes.frequency_hz, shapes);
    }
    // Shapes over the full DOFs for callers.
    Eigen::MatrixXd full(model_->n_dofs(), modes.shapes.cols());
    for (Eigen::Index k = 0; k < modes.shapes.cols(); ++k)
      full.col(k) = model_->expand(modes.shapes.col(k), true);
    modes.shapes = std::move(full);
    result.modal = std::move(modes);
  }

}

FeRunResult FeAnalysis::run(ResultsWriter* writer, const ProgressCallback& progress,
                            CheckpointReader* resume) {
  const auto start = std::chrono::steady_clock::now();
  FeRunResult result;
  // A resumed run computes the static and modal parts again (deterministic, the same values)
  // without writing them: the file has them already.
  ResultsWriter* first = resume ? nullptr : writer;
  start_series(result, first);
  run_static_and_modal(result, first);

  if (scene_.transient.enabled) {
    begin_transient(result, first);
    if (resume) restore_transient(*resume, result);
    run_steps(
        tr_->step + 1, tr_->n_steps, cancel_, checkpoint_, writer, progress,
        [&](long) { step_transient(nullptr, result, writer); },
        [&](CheckpointWriter& out, long) { save_transient(out, result); },
        [&](long) { stop_transient(result, writer); });
    result.time_reached = transient_time();
  }
  if (writer) writer->flush();
  result.wall_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

// ------------------------------------------------------------------------------ transient


void FeAnalysis::start_series(FeRunResult& result, ResultsWriter* writer) {
  series_started_ = true;
  result.effects = effects_;
  result.material_damping = material_damping_;
  for (const auto& p : probes_) {
    ProbeHistory h;
    h.name = p.spec.name;
    h.position = p.stress.position;
    h.node = p.stress.node;
    result.probes.push_back(h);
    if (writer) writer->add_probe(h.name, h.position(0), h.position(1), h.node);
  }
  if (base_) {
    result.base_motion = BaseMotionHistory{};
    if (writer) writer->start_base_motion();
  }
  for (const auto& s : sections_) {
    SectionHistory h;
    h.name = s.first.name;
    result.sections.push_back(h);
    if (writer) writer->add_section(h.name);
  }
}

void FeAnalysis::snapshot(double t, const Eigen::VectorXd& u, const Eigen::VectorXd& v,
                          ResultsWriter* writer) const {
  if (!writer) return;
  const StressField s = recover_stress(*model_, u);
  writer->write_snapshot(t, nodal_pairs(model_->mesh(), u), nodal_pairs(model_->mesh(), v),
                         s.element, s.nodal, s.von_mises_nodal);
}

Eigen::VectorXd FeAnalysis::transient_reactions(double t) const {
  Transient& s = *tr_;
  if (sections_.empty()) return Eigen::VectorXd();
  // No fixed DOFs: what holds the body is the base, the forces it applied over the step that
  // ended here (those of the coming step at t = 0). They are defined at the steps' midpoints,
  // where the friction's anchors are set; evaluated at the step's end, a sliding node would
  // read short of mu N by k_t v dt / 2.
  if (base_) return s.base_applied.size() ? s.base_applied : s.base_full;
  Eigen::VectorXd rhs = model_->restrict_to_free(load_at(t)) - s.k_ff * s.u;
  if (s.extra.size() == rhs.size()) rhs += s.extra;
  if (s.damped) rhs -= s.c_ff * s.v;
  s.a = s.mass_solver.solve(rhs);
  return model_->reactions(model_->expand(s.u, true), load_at(t), model_->expand(s.v, true),
                           model_->expand(s.a, true), s.damped ? &damping_full_ : nullptr);
}

void FeAnalysis::begin_transient(FeRunResult& result, ResultsWriter* writer) {
  const TransientAnalysisSpec& spec = scene_.transient;
  if (!series_started_) start_series(result, writer);
  tr_ = std::make_unique<Transient>();
  Transient& s = *tr_;
  s.dt = spec.dt;
  s.n_steps = static_cast<long>(std::ceil(spec.duration / s.dt - 1e-9));
  result.dt = s.dt;
  result.steps = s.n_steps;
  result.duration = static_cast<double>(s.n_steps) * s.dt;
  if (result.modal && !result.modal->omega.empty()) {
    const double steps_per_period = 2.0 * std::numbers::pi / (result.modal->omega.front() * s.dt);
    if (steps_per_period < 20.0) {
      std::ostringstream msg;
      msg << "transient dt = " << s.dt << " s gives " << steps_per_period
          << " steps per period of the first mode; SS22 period error is about (w dt)^2/12 = "
          << 100.0 * std::pow(result.modal->omega.front() * s.dt, 2) / 12.0
          << " %: use dt <= T1/20 for accuracy";
      result.warnings.push_back(msg.str());
    }
  }
  s.k_ff = model_->restrict_to_free(
      base_ ? SparseMatrix(model_->stiffness() - base_stiffness_) : model_->stiffness());
  s.m_ff = model_->restrict_to_free(model_->mass());
  if (base_) {
    // The base forces are explicit: the step must resolve the stiffest base spring on its node.
    const double omega = base_->max_omega();
    if (s.dt * omega > 0.25) {
      std::ostringstream msg;
      msg << scene_.source_path << ": analysis.transient.dt: " << s.dt
          << " s is too long for the frictional base: its stiffest spring on its node needs "
             "dt <= 0.25 / omega = "
          << 0.25 / omega << " s (omega = " << omega
          << " rad/s); shorten dt or lower supports.subgrade_modulus";
      throw InputError(msg.str());
    }
  }
  s.damped = damping_full_.nonZeros() > 0;
  if (s.damped) s.c_ff = model_->restrict_to_free(damping_full_);
  s.integrator = std::make_unique<Ss22>(s.m_ff, s.damped ? &s.c_ff : nullptr, s.k_ff, s.dt,
                                        spec.theta1, spec.theta2, ss22_path_);
  s.theta1 = spec.theta1;
  s.theta2 = spec.theta2;
  s.numerically_damped = spec.theta1 != 0.5 || spec.theta2 != 0.5;
  const int n_free = model_->n_free();
  for (const Load& l : loads_) s.load_free.push_back(model_->restrict_to_free(l.force));
  s.factor.resize(loads_.size());
  s.rest_factor.resize(loads_.size());
  bool unloaded = true;
  for (std::size_t l = 0; l < loads_.size(); ++l) {
    s.rest_factor[l] = loads_[l].time.value(0.0);
    unloaded = unloaded && s.rest_factor[l] == 0.0;
  }
  s.at_rest = spec.static_start || unloaded;
  for (Eigen::VectorXd* x : {&s.u_old, &s.v_old, &s.f_avg, &s.f_total, &s.v_mid, &s.product})
    x->resize(n_free);
  s.v = Eigen::VectorXd::Zero(n_free);
  if (spec.static_start) {
    s.u = model_->restrict_to_free(model_->solve_static(load_at(0.0)));
    s.strain0 = 0.5 * s.u.dot(s.k_ff * s.u);
    s.strain = s.strain0;
  } else {
    s.u = Eigen::VectorXd::Zero(n_free);
  }
  s.energy_step = 0;
  // Acceleration at t = 0 from equilibrium, then a_{n+1} = 2 alpha - a_n (alpha is the mean
  // acceleration of the step for theta1 = 1/2); used for the inertial part of the reactions.
  // The reactions' inertial part needs the acceleration; it is taken from equilibrium at the
  // recorded state, M a = f - C v - K u (the recurrence a_{n+1} = 2 alpha - a_n would keep a
  // sign-alternating error forever after a sudden load).
  if (!sections_.empty()) s.mass_solver.compute(s.m_ff);
  s.a = Eigen::VectorXd::Zero(n_free);
  if (base_) {
    update_base_force();
    // At rest only when the base holds the static start as the bonded solve had it (every node
    // pressed, none sliding); otherwise the steps are solved from the start.
    const Eigen::VectorXd bonded = -(base_stiffness_ * model_->expand(s.u, true));
    if ((s.base_full - bonded).lpNorm<Eigen::Infinity>() >
        1e-9 * std::max(1.0, bonded.lpNorm<Eigen::Infinity>()))
      s.at_rest = false;
  }
  s.snapshots = SnapshotSchedule(scene_.output.snapshots, s.dt, s.n_steps);
  record(0.0, model_->expand(s.u, true), transient_reactions(0.0), result, writer);
  if (s.snapshots.due(0))
    snapshot(0.0, model_->expand(s.u, true), model_->expand(s.v, true), writer);
}

void FeAnalysis::step_transient(const Eigen::VectorXd* extra_average, FeRunResult& result,
                                ResultsWriter* writer) {
  Transient& s = *tr_;
  const double t0 = static_cast<double>(s.step) * s.dt, t1 = t0 + s.dt;
  // The scene's loads averaged over the step, at the free DOFs, on buffers sized once (the
  // same sums in the same order as restricting load_average(t0, t1)).
  for (std::size_t l = 0; l < loads_.size(); ++l) s.factor[l] = loads_[l].time.average(t0, t1);
  if (s.at_rest)
    s.at_rest = s.factor == s.rest_factor &&
                (!extra_average || (extra_average->array() == 0.0).all());
  if (s.at_rest) {
    // Still in equilibrium under the same loads and nothing else: the step would hand back the
    // state it was given (up to round-off), so it is not solved; no work, no dissipation.
    if (extra_average) model_->restrict_into(*extra_average, s.extra);
    result.steps_at_rest = ++s.steps_at_rest;
  } else {
    s.f_avg.setZero();
    for (std::size_t l = 0; l < loads_.size(); ++l) s.f_avg += s.factor[l] * s.load_free[l];
    if (base_) s.f_avg += s.base_free;   // its work is part of the loads' (friction included)
    s.u_old = s.u;
    s.v_old = s.v;
    const Eigen::VectorXd* alpha = nullptr;
    if (extra_average) {
      model_->restrict_into(*extra_average, s.extra);
      s.f_total = s.f_avg + s.extra;
      alpha = &s.integrator->step(s.u, s.v, s.f_total);
      s.extra_work += s.extra.dot(s.u - s.u_old);
    } else {
      alpha = &s.integrator->step(s.u, s.v, s.f_avg);
    }
    s.work += s.f_avg.dot(s.u - s.u_old);
    if (s.damped || s.numerically_damped) s.v_mid = 0.5 * (s.v + s.v_old);
    if (s.damped) {
      s.product.noalias() = s.c_ff * s.v_mid;
      s.dissipated += s.dt * s.v_mid.dot(s.product);
    }
    if (s.numerically_damped) {
      // The step's equation of motion taken on du = u_{n+1} - u_n splits exactly into the
      // changes of kinetic and strain energy, the Rayleigh dissipation dt v_mid' C v_mid, and
      // what SS22 evaluates away from the midpoint: du' K [(theta1 - 1/2) dt v_n +
      // (theta2 - 1/2) dt^2/2 alpha] + (theta1 - 1/2) dt^2 v_mid' C alpha. That is its
      // numerical dissipation (zero for theta1 = theta2 = 1/2).
      const double dt = s.dt;
      s.lag = (s.theta1 - 0.5) * dt * s.v_old + (s.theta2 - 0.5) * 0.5 * dt * dt * *alpha;
      s.product.noalias() = s.k_ff * s.lag;
      s.u_old = s.u - s.u_old;   // du (u_old is not read again this step)
      s.numerical += s.u_old.dot(s.product);
      if (s.damped) {
        s.product.noalias() = s.c_ff * *alpha;
        s.numerical += (s.theta1 - 0.5) * dt * dt * s.v_mid.dot(s.product);
      }
    }
  }
  ++s.step;
  if (base_ && !s.at_rest) {
    s.base_applied = s.base_full;
    update_base_force();
  }
  // A NaN or infinity anywhere in u reaches the work sums (0 x NaN is NaN): checked every step
  // without the energies.
  if (!std::isfinite(s.work + s.extra_work + s.dissipated + s.numerical))
    throw SolverError("transient: the solution became NaN or infinite at t = " +
                      std::to_string(t1) + " s; check loads and material values");
  // Energy ledger: kinetic + strain + dissipated = external work. For theta1 = theta2 = 1/2
  // it closes to round-off (the scheme conserves the discrete energy exactly). The energies
  // (two sparse products) are evaluated every energy_every steps and at every recorded step;
  // the work and dissipation above are accumulated every step, so the ledger is exact
  // whenever it is evaluated.
  const bool recorded = s.step % scene_.output.probe_every == 0 || s.step == s.n_steps;
  if (recorded || s.step % energy_every_ == 0) {
    const double kinetic = kinetic_energy(), strain = strain_energy();
    if (!std::isfinite(kinetic + strain))
      throw SolverError("transient: the solution became NaN or infinite at t = " +
                        std::to_string(t1) + " s; check loads and material values");
    const double work = s.work + s.extra_work;
    // Relative to the energy in the body (strain of a static start included) or the work done.
    const double scale = std::max({std::abs(work), kinetic + strain, 1e-30});
    const double error =
        std::abs(kinetic + strain - s.strain0 + s.dissipated + s.numerical - work) / scale;
    result.max_relative_energy_error = std::max(result.max_relative_energy_error, error);
    if (recorded) {
      record(t1, model_->expand(s.u, true), transient_reactions(t1), result, writer);
      if (writer) writer->append_energy(t1, kinetic, strain, work, s.dissipated);
    }
  }
  if (s.snapshots.due(s.step))
    snapshot(t1, model_->expand(s.u, true), model_->expand(s.v, true), writer);
}

void FeAnalysis::predict_free(Eigen::VectorXd& u_full) const {
  const Transient& s = *tr_;
  const double t0 = static_cast<double>(s.step) * s.dt, t1 = t0 + s.dt;
  bool resting = s.at_rest;
  for (std::size_t l = 0; l < loads_.size() && resting; ++l)
    resting = loads_[l].time.average(t0, t1) == s.rest_factor[l];
  if (resting) {   // the step would hand back the state (step_transient skips it)
    model_->expand_into(s.u, true, u_full);
    return;
  }
  // Eq. (4) without the extra load: S alpha = F_avg - C v_n - K (u_n + theta1 dt v_n).
  s.pred_f.setZero(s.u.size());
  for (std::size_t l = 0; l < loads_.size(); ++l)
    s.pred_f += loads_[l].time.average(t0, t1) * s.load_free[l];
  if (base_) s.pred_f += s.base_free;
  s.pred_w = s.u + (s.theta1 * s.dt) * s.v;
  s.pred_rhs = s.pred_f;
  s.pred_rhs.noalias() -= s.k_ff * s.pred_w;
  if (s.damped) s.pred_rhs.noalias() -= s.c_ff * s.v;
  s.integrator->solve_effective(s.pred_rhs, s.pred_alpha);
  s.pred_w = s.u + s.dt * s.v + (0.5 * s.dt * s.dt) * s.pred_alpha;
  model_->expand_into(s.pred_w, true, u_full);
}

void FeAnalysis::load_response(const Eigen::VectorXd& f_full, Eigen::VectorXd& du_full) const {
  const Transient& s = *tr_;
  model_->restrict_into(f_full, s.pred_rhs);
  s.integrator->solve_effective(s.pred_rhs, s.pred_alpha);
  s.pred_alpha *= 0.5 * s.dt * s.dt;
  model_->expand_into(s.pred_alpha, true, du_full);
}

void FeAnalysis::update_base_force() {
  Transient& s = *tr_;
  model_->expand_into(s.u, true, s.base_u);
  model_->expand_into(s.v, true, s.base_v);
  s.base_u += (0.5 * s.dt) * s.base_v;
  base_->evaluate(s.base_u, s.base_v, s.base_full);
  model_->restrict_into(s.base_full, s.base_free);
}

void FeAnalysis::refresh_energies() const {
  const Transient& s = *tr_;
  if (s.energy_step == s.step) return;
  s.product.noalias() = s.m_ff * s.v;
  s.kinetic = 0.5 * s.v.dot(s.product);
  s.product.noalias() = s.k_ff * s.u;
  s.strain = 0.5 * s.u.dot(s.product);
  s.energy_step = s.step;
}

void FeAnalysis::stop_transient(FeRunResult& result, ResultsWriter* writer) {
  Transient& s = *tr_;
  const double t = transient_time();
  result.cancelled = true;
  result.time_reached = t;
  if (s.step % scene_.output.probe_every != 0) {
    record(t, model_->expand(s.u, true), transient_reactions(t), result, writer);
    if (writer)
      writer->append_energy(t, kinetic_energy(), strain_energy(), s.work + s.extra_work,
                            s.dissipated);
  }
  if (!s.snapshots.due(s.step))
    snapshot(t, model_->expand(s.u, true), model_->expand(s.v, true), writer);
}

void FeAnalysis::save_transient(CheckpointWriter& out, const FeRunResult& result) const {
  const Transient& s = *tr_;
  refresh_energies();
  out.tag("fe_transient");
  out.put(s.u);
  out.put(s.v);
  out.put(s.a);
  out.put(s.extra);
  out.put<std::int64_t>(s.step);
  for (double x : {s.work, s.extra_work, s.dissipated, s.numerical, s.strain0, s.kinetic, s.strain})
    out.put(x);
  out.put<std::uint8_t>(s.at_rest ? 1 : 0);
  out.put<std::int64_t>(s.steps_at_rest);
  out.put<std::uint64_t>(s.snapshots.taken());
  out.put<std::uint64_t>(result.probes.size());
  for (const ProbeHistory& h : result.probes) {
    for (const auto* v : {&h.t, &h.sigma_xx, &h.sigma_yy, &h.sigma_xy, &h.von_mises, &h.ux, &h.uy})
      out.put(*v);
    out.put(h.max_von_mises);
    out.put(h.time_of_max);
  }
  out.put<std::uint64_t>(result.sections.size());
  for (const SectionHistory& h : result.sections)
    for (const auto* v : {&h.t, &h.normal, &h.shear, &h.moment}) out.put(*v);
  if (base_) {
    out.put(base_->anchors());
    out.put(s.base_full);
    out.put(s.base_applied);
    const BaseMotionHistory& h = *result.base_motion;
    for (const auto* v : {&h.t, &h.slide, &h.rotation, &h.uplift}) out.put(*v);
  }
  out.put(result.max_relative_energy_error);
  out.tag("fe_transient_end");
}

void FeAnalysis::restore_transient(CheckpointReader& in, FeRunResult& result) {
  Transient& s = *tr_;
  in.tag("fe_transient");
  in.get(s.u);
  in.get(s.v);
  in.get(s.a);
  in.get(s.extra);
  const auto n_free = static_cast<Eigen::Index>(model_->n_free());
  if (s.u.size() != n_free || s.v.size() != n_free || s.a.size() != n_free)
    in.damaged("its FE state has " + std::to_string(s.u.size()) + " free DOFs, the scene's mesh " +
               std::to_string(n_free));
  s.step = static_cast<long>(in.get<std::int64_t>());
  if (s.step < 0 || s.step > s.n_steps) in.damaged("its FE step is outside the scene's run");
  for (double* x : {&s.work, &s.extra_work, &s.dissipated, &s.numerical, &s.strain0, &s.kinetic,
                    &s.strain})
    in.get(*x);
  s.at_rest = in.get<std::uint8_t>() != 0;
  s.steps_at_rest = static_cast<long>(in.get<std::int64_t>());
  result.steps_at_rest = s.steps_at_rest;
  if (s.steps_at_rest < 0 || s.steps_at_rest > s.step) in.damaged("its FE rest count is outside the run");
  s.energy_step = s.step;
  s.snapshots.set_taken(in.get<std::uint64_t>());
  if (in.get<std::uint64_t>() != result.probes.size())
    in.damaged("the probes differ from the scene's");
  for (ProbeHistory& h : result.probes) {
    for (auto* v : {&h.t, &h.sigma_xx, &h.sigma_yy, &h.sigma_xy, &h.von_mises, &h.ux, &h.uy})
      in.get(*v);
    in.get(h.max_von_mises);
    in.get(h.time_of_max);
  }
  if (in.get<std::uint64_t>() != result.sections.size())
    in.damaged("the sections differ from the scene's");
  for (SectionHistory& h : result.sections)
    for (auto* v : {&h.t, &h.normal, &h.shear, &h.moment}) in.get(*v);
  if (base_) {
    std::vector<double> anchors;
    in.get(anchors);
    if (anchors.size() != base_->nodes().size()) in.damaged("its frictional base differs");
    base_->set_anchors(std::move(anchors));
    in.get(s.base_full);
    in.get(s.base_applied);
    if (s.base_full.size() != model_->n_dofs()) in.damaged("its base forces do not fit the mesh");
    model_->restrict_into(s.base_full, s.base_free);
    BaseMotionHistory& h = *result.base_motion;
    for (auto* v : {&h.t, &h.slide, &h.rotation, &h.uplift}) in.get(*v);
  }
  in.get(result.max_relative_energy_error);
  in.tag("fe_transient_end");
}

Eigen::VectorXd FeAnalysis::displacement() const { return model_->expand(tr_->u, true); }
Eigen::VectorXd FeAnalysis::velocity() const { return model_->expand(tr_->v, true); }
Eigen::VectorXd FeAnalysis::acceleration() const { return model_->expand(tr_->a, true); }
double FeAnalysis::transient_time() const { return static_cast<double>(tr_->step) * tr_->dt; }
long FeAnalysis::transient_steps() const { return tr_->n_steps; }
void FeAnalysis::displacement(Eigen::VectorXd& out) const { model_->expand_into(tr_->u, true, out); }
void FeAnalysis::velocity(Eigen::VectorXd& out) const { model_->expand_into(tr_->v, true, out); }
double FeAnalysis::kinetic_energy() const {
  refresh_energies();
  return tr_->kinetic;
}
double FeAnalysis::strain_energy() const {
  refresh_energies();
  return tr_->strain;
}
double FeAnalysis::extra_work() const { return tr_->extra_work; }
double FeAnalysis::numerical_dissipation() const { return tr_->numerical; }
double FeAnalysis::initial_strain_energy() const { return tr_->strain0; }
double FeAnalysis::rayleigh_dissipation() const { return tr_->dissipated; }
double FeAnalysis::transient_energy_without_extra() const {
  return kinetic_energy() + strain_energy() - tr_->strain0 + tr_->dissipated + tr_->numerical -
         tr_->work;
}

}  // namespace iw
