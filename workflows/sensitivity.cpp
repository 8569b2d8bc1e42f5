// The design's own sensitivity study (workflows/sensitivity.h).
#include "workflows/sensitivity.h"

#include "workflows/ensemble.h"
#include "workflows/pipeline.h"
#include "core/error.h"
#include "core/io/scene_loader.h"
#include "core/io/scene_writer.h"
#include "core/parallel.h"
#include "core/sim/accuracy.h"
#include "core/fem/elements.h"
#include "core/sim/coupled_analysis.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <memory>
#include <mutex>
#include <thread>

namespace iw {

namespace {

constexpr const char* kDtKey = "analysis.transient.dt=";

/// Index of the scene's FE body (the design wall).
std::size_t wall_body_index(const Scene& scene) {
  const BodySpec& body = single_fe_body(scene);
  for (std::size_t i = 0; i < scene.bodies.size(); ++i)
    if (&scene.bodies[i] == &body) return i;
  return 0;
}

}  // namespace

double sensitivity_value(const standards::Check& c, std::string* quantity) {
  const bool by_utilization = c.capacity > 0.0 && std::isfinite(c.utilization);
  if (quantity) *quantity = by_utilization ? std::string("utilization") : c.unit;
  return by_utilization ? c.utilization : c.demand;
}

std::optional<double> DesignSensitivity::change(int axis, std::size_t c) const {
  // Axis 0 compares the DT/2 rerun with the run; 1 and 2 compare their rerun with DT/2.
  const std::size_t v = static_cast<std::size_t>(axis);
  if (v >= variants.size() || c >= run.size()) return std::nullopt;
  const SensitivityVariant& now = variants[v];
  if (now.status != "ok" || c >= now.values.size()) return std::nullopt;
  double ref = run[c];
  if (axis > 0) {
    const SensitivityVariant& half = variants[0];
    if (half.status != "ok" || c >= half.values.size()) return std::nullopt;
    ref = half.values[c];
  }
  const double value = now.values[c];
  if (ref == value) return 0.0;
  if (ref == 0.0) return std::numeric_limits<double>::infinity();
  return std::abs(value - ref) / std::abs(ref);
}

std::optional<double> WallReplay::change(int axis, std::size_t c) const {
  if (status != "ok" || c >= run.size() || c >= dt_half.size() || c >= h_half.size())
    return std::nullopt;
  const double ref = axis == 0 ? run[c] : dt_half[c], now = axis == 0 ? dt_half[c] : h_half[c];
  if (ref == now) return 0.0;
  if (ref == 0.0) return std::numeric_limits<double>::infinity();
  return std::abs(now - ref) / std::abs(ref);
}

bool DesignSensitivity::converged(std::size_t c) const {
  for (int axis = 0; axis < 3; ++axis) {
    const std::optional<double> d = change(axis, c);
    if (!d || !(*d < tolerance)) return false;
  }
  return true;
}

std::vector<SensitivityVariant> sensitivity_variants(const Scene& scene, double run_dt) {
  const std::string dt = std::string(kDtKey) + toml_number(0.5 * run_dt, 9);
  std::vector<SensitivityVariant> out(3);
  out[0].name = "DT/2";
  out[0].overrides = {dt};

  out[1].name = "DT/2, h/2";
  const std::size_t b = wall_body_index(scene);
  const GeometrySpec& g = scene.bodies[b].geometry;
  const std::string geometry = "bodies[" + std::to_string(b) + "].geometry.";
  if (g.type == GeometryType::msh_file) {
    out[1].status = "not run";
    out[1].message = "the wall's mesh is read from a file: there is no element size to halve";
  } else if (g.element_size > 0.0) {
    out[1].overrides = {dt, geometry + "element_size=" + toml_number(0.5 * g.element_size, 9)};
  } else {
    out[1].overrides = {dt, geometry + "element_count=" + std::to_string(4 * g.element_count)};
  }

  out[2].name = "DT/2, 2 k_n";
  if (scene.dem.stiffness_materials) {
    out[2].status = "not run";
    out[2].message = "dem.stiffness = \"materials\": k_n follows from the bodies' E and nu, not "
                     "from a key to double";
  } else {
    // "auto" sets k_n from a target overlap f as k ~ 1 / f^2, so f / sqrt 2 doubles it.
    out[2].overrides = {dt, scene.dem.stiffness_auto
                                ? "dem.max_overlap=" + toml_number(scene.dem.max_overlap / std::sqrt(2.0), 9)
                                : "dem.stiffness=" + toml_number(2.0 * scene.dem.stiffness, 9)};
  }
  return out;
}

namespace {

bool is_concrete_check(const std::string& name) { return name.rfind("concrete", 0) == 0; }

/// What the replay needs, built on the calling thread (Gmsh): the run's scene, mesh and rocks,
/// and the h/2 wall's scene and mesh.
struct ReplayJob {
  Scene scene, scene_h2;
  std::shared_ptr<const FeMesh> mesh, mesh_h2;
  std::vector<DiscSpec> discs;
};

/// The weights that share a nodal force of `mesh` at node i over the nodes of `model`'s mesh:
/// its shape functions at the node's position (the nearest node when the point falls outside).
std::vector<std::pair<int, double>> node_weights(const FeModel& model, const Eigen::Vector2d& p) {
  std::array<double, 2> r{};
  const int e = model.locate(p, &r);
  std::vector<std::pair<int, double>> w;
  if (e < 0) {
    int best = 0;
    for (int n = 1; n < model.mesh().n_nodes(); ++n)
      if ((model.mesh().nodes.row(n).transpose() - p).squaredNorm() <
          (model.mesh().nodes.row(best).transpose() - p).squaredNorm())
        best = n;
    w.emplace_back(best, 1.0);
    return w;
  }
  Eigen::VectorXd n;
  Eigen::MatrixXd dn;
  shape_functions(model.mesh().order, r[0], r[1], n, dn);
  for (Eigen::Index k = 0; k < n.size(); ++k)
    if (n(k) != 0.0) w.emplace_back(model.mesh().elements(e, k), n(k));
  return w;
}

/// The concrete checks' utilizations of `run` on `scene` and `mesh`.
std::vector<double> concrete_values(const Scene& scene, const FeMesh& mesh,
                                    const CoupledRunResult& run,
                                    const std::vector<std::string>& names) {
  const standards::DesignInputs in = design_inputs(scene);
  const std::vector<standards::Check> checks =
      standards::make_design_code(in.code)->checks(in, design_results(scene, mesh, run));
  std::vector<double> out;
  for (const std::string& name : names) {
    const auto c = std::find_if(checks.begin(), checks.end(),
                                [&](const standards::Check& k) { return k.name == name; });
    out.push_back(c == checks.end() ? std::numeric_limits<double>::quiet_NaN()
                                    : sensitivity_value(*c));
  }
  return out;
}

/// Reruns the design scene (the same rock path as the design run: the run is deterministic)
/// and feeds each FE step's rock load to two shadow walls, one way: the same mesh at DT/2 (two
/// steps per FE step under the same step-averaged load) and the h/2 mesh at DT/2 (the load
/// shared over its elements by the shape functions at the coarse nodes' positions). Their
/// records are taken at the run's instants (probe_every doubled).
void run_replay(const ReplayJob& job, double run_dt, const CancelFlag* cancel, WallReplay& out) {
  const auto start = std::chrono::steady_clock::now();
  Scene fine = job.scene, fine_h2 = job.scene_h2;
  for (Scene* sc : {&fine, &fine_h2}) {
    sc->transient.dt = 0.5 * run_dt;
    sc->output.probe_every = 2 * job.scene.output.probe_every;
    sc->output.snapshots.clear();
  }
  FeAnalysis dt2(fine, *job.mesh), h2(fine_h2, *job.mesh_h2);
  dt2.set_energy_every(16);
  h2.set_energy_every(16);
  FeRunResult r_dt2, r_h2;
  dt2.begin_transient(r_dt2, nullptr);
  h2.begin_transient(r_h2, nullptr);
  std::vector<std::vector<std::pair<int, double>>> weights(
      static_cast<std::size_t>(job.mesh->n_nodes()));
  std::vector<char> known(weights.size(), 0);
  Eigen::VectorXd load_h2 = Eigen::VectorXd::Zero(2 * job.mesh_h2->n_nodes());
  CoupledAnalysis run(job.scene, *job.mesh, job.discs);
  run.set_cancel_flag(cancel);
  run.set_fe_load_observer([&](long, const Eigen::VectorXd& load) {
    load_h2.setZero();
    for (int i = 0; i < job.mesh->n_nodes(); ++i) {
      const double fx = load(2 * i), fy = load(2 * i + 1);
      if (fx == 0.0 && fy == 0.0) continue;
      const auto k = static_cast<std::size_t>(i);
      if (!known[k]) {
        weights[k] = node_weights(h2.model(), job.mesh->nodes.row(i).transpose());
        known[k] = 1;
      }
      for (const auto& [node, w] : weights[k]) {
        load_h2(2 * node) += w * fx;
        load_h2(2 * node + 1) += w * fy;
      }
    }
    for (int half = 0; half < 2; ++half) {
      dt2.step_transient(&load, r_dt2, nullptr);
      h2.step_transient(&load_h2, r_h2, nullptr);
    }
  });
  const CoupledRunResult base = run.run(nullptr);
  out.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (base.cancelled) {
    out.status = "cancelled";
    return;
  }
  out.run = concrete_values(job.scene, *job.mesh, base, out.checks);
  CoupledRunResult shadow = base;
  shadow.fe.sections = r_dt2.sections;
  out.dt_half = concrete_values(fine, *job.mesh, shadow, out.checks);
  shadow.fe.sections = r_h2.sections;
  out.h_half = concrete_values(fine_h2, *job.mesh_h2, shadow, out.checks);
}

/// A rerun's scene, mesh and rocks, built on the calling thread (Gmsh).
struct VariantJob {
  Scene scene;
  std::shared_ptr<const FeMesh> mesh;
  std::vector<DiscSpec> discs;
};

/// The reruns' scenes, meshes and rocks, on this thread; a variant whose scene cannot be built
/// is marked failed with the loader's message.
std::vector<VariantJob> variant_jobs(const std::string& scene_path,
                                     const std::vector<std::string>& overrides, double run_dt,
                                     std::vector<SensitivityVariant>& variants) {
  std::vector<VariantJob> jobs(variants.size());
  for (std::size_t v = 0; v < variants.size(); ++v) {
    SensitivityVariant& var = variants[v];
    if (var.status != "ok") continue;
    // The step is set on the scene, after a preset has set its own from the mesh.
    std::vector<std::string> set = overrides;
    for (const std::string& o : var.overrides)
      if (o.rfind(kDtKey, 0) != 0) set.push_back(o);
    try {
      jobs[v].scene = load_scene_file(scene_path, set);
      jobs[v].mesh = std::make_shared<const FeMesh>(mesh_scene_body(jobs[v].scene));
      jobs[v].discs = scene_discs(jobs[v].scene);
      jobs[v].scene = resolve_accuracy(jobs[v].scene, *jobs[v].mesh, jobs[v].discs);
      jobs[v].scene.transient.dt = 0.5 * run_dt;
    } catch (const InputError& e) {
      var.status = "failed";
      var.message = e.what();
    }
  }
  return jobs;
}

/// The wall under the run's own loads: the concrete checks among `checks`, when the h/2 wall
/// (the second variant) can be built. Sets up `job` on this thread, or says in `replay` why
/// the replay is not run.
void prepare_replay(const std::string& scene_path, const std::vector<std::string>& overrides,
                    double run_dt, const std::vector<std::string>& checks,
                    const std::vector<SensitivityVariant>& variants, ReplayJob& job,
                    WallReplay& replay) {
  for (const std::string& name : checks)
    if (is_concrete_check(name)) replay.checks.push_back(name);
  if (replay.checks.empty()) {
    replay.status = "not run";
    replay.message = "no concrete checks";
  } else if (variants[1].status != "ok") {
    replay.status = "not run";
    replay.message = variants[1].message;
  } else {
    try {
      std::vector<std::string> set = overrides;
      for (const std::string& o : variants[1].overrides)
        if (o.rfind(kDtKey, 0) != 0) set.push_back(o);
      job.scene = load_scene_file(scene_path, overrides);
      job.mesh = std::make_shared<const FeMesh>(mesh_scene_body(job.scene));
      job.discs = scene_discs(job.scene);
      job.scene = resolve_accuracy(job.scene, *job.mesh, job.discs);
      job.scene.transient.dt = run_dt;
      job.scene_h2 = load_scene_file(scene_path, set);
      job.mesh_h2 = std::make_shared<const FeMesh>(mesh_scene_body(job.scene_h2));
    } catch (const InputError& e) {
      replay.status = "failed";
      replay.message = e.what();
    }
  }
}

/// The log of the tasks that run at once: one line at a time.
struct TaskLog {
  const std::function<void(const std::string&)>& log;
  std::mutex mutex;
  void operator()(const std::string& line) {
    if (!log) return;
    std::lock_guard<std::mutex> lock(mutex);
    log(line);
  }
};

/// The replay task: runs it (when prepared) and logs its outcome.
void replay_task(const ReplayJob& job, double run_dt, const CancelFlag* cancel,
                 WallReplay& replay, TaskLog& log) {
  if (replay.status != "ok") return;
  try {
    run_replay(job, run_dt, cancel, replay);
  } catch (const SolverError& e) {
    replay.status = "failed";
    replay.message = e.what();
  } catch (const InputError& e) {
    replay.status = "failed";
    replay.message = e.what();
  }
  char buf[64];
  std::snprintf(buf, sizeof buf, ", %.1f s", replay.wall_time_s);
  log("the wall under the run's loads (DT/2; DT/2, h/2)  " + replay.status + buf +
      (replay.message.empty() ? "" : ": " + replay.message));
}

/// One rerun's task: the coupled run of its scene and the design code's checks on it, the
/// value of each of `checks` (NaN where the rerun has no such check), and its log line.
void variant_task(const VariantJob& job, const std::vector<std::string>& checks,
                  const CancelFlag* cancel, SensitivityVariant& var, TaskLog& log) {
  if (var.status != "ok") return;
  if (cancel_requested(cancel)) {
    var.status = "not run";
    var.message = "stopped";
    return;
  }
  const auto start = std::chrono::steady_clock::now();
  try {
    CoupledAnalysis analysis(job.scene, *job.mesh, job.discs);
    analysis.set_cancel_flag(cancel);
    const CoupledRunResult run = analysis.run(nullptr);
    if (run.cancelled) {
      var.status = "cancelled";
    } else {
      const standards::DesignInputs in = design_inputs(job.scene);
      const auto code = standards::make_design_code(in.code);
      const std::vector<standards::Check> found =
          code->checks(in, design_results(job.scene, *job.mesh, run));
      for (const std::string& name : checks) {
        const auto c = std::find_if(found.begin(), found.end(),
                                    [&](const standards::Check& k) { return k.name == name; });
        var.values.push_back(c == found.end() ? std::numeric_limits<double>::quiet_NaN()
                                              : sensitivity_value(*c));
      }
      var.steps = run.fe.steps;
    }
  } catch (const SolverError& e) {
    var.status = "failed";
    var.message = e.what();
  } catch (const InputError& e) {
    var.status = "failed";
    var.message = e.what();
  }
  var.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  char buf[64];
  std::snprintf(buf, sizeof buf, ", %.1f s", var.wall_time_s);
  log(var.name + "  " + var.status + buf + (var.message.empty() ? "" : ": " + var.message));
}

/// Runs task(0) .. task(tasks - 1) on up to `threads` threads (each task's own loops on one),
/// taking the next one as each finishes.
void run_tasks(std::size_t tasks, int threads, const std::function<void(std::size_t)>& task) {
  std::atomic<std::size_t> next{0};
  auto worker = [&] {
    for (std::size_t k = next++; k < tasks; k = next++) task(k);
  };
  const int n = std::max(1, std::min<int>(threads, static_cast<int>(tasks)));
  if (n <= 1) {
    worker();
  } else {
    std::vector<std::thread> pool;
    for (int t = 0; t < n; ++t)
      pool.emplace_back([&worker] {
        set_thread_count(1);
        worker();
      });
    for (auto& t : pool) t.join();
  }
}

}  // namespace

DesignSensitivity run_design_sensitivity(const std::string& scene_path,
                                         const std::vector<std::string>& overrides,
                                         const DesignOutcome& design, double run_dt,
                                         double run_wall_time_s, int threads,
                                         const CancelFlag* cancel,
                                         const std::function<void(const std::string&)>& log) {
  const auto t0 = std::chrono::steady_clock::now();
  DesignSensitivity s;
  s.run_wall_time_s = run_wall_time_s;
  for (const standards::Check& c : design.checks) {
    std::string quantity;
    s.checks.push_back(c.name);
    s.run.push_back(sensitivity_value(c, &quantity));
    s.quantity.push_back(quantity);
  }
  const Scene base = load_scene_file(scene_path, overrides);
  s.variants = sensitivity_variants(base, run_dt);
  const std::vector<VariantJob> jobs = variant_jobs(scene_path, overrides, run_dt, s.variants);
  ReplayJob replay_job;
  WallReplay replay;
  prepare_replay(scene_path, overrides, run_dt, s.checks, s.variants, replay_job, replay);

  // The replay (the longest task) first, then the reruns.
  TaskLog task_log{log, {}};
  run_tasks(s.variants.size() + 1, threads, [&](std::size_t k) {
    if (k == 0)
      replay_task(replay_job, run_dt, cancel, replay, task_log);
    else
      variant_task(jobs[k - 1], s.checks, cancel, s.variants[k - 1], task_log);
  });
  s.replay = replay;
  s.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return s;
}

namespace {

/// A check of an ensemble's verdict, as the sensitivity compares it.
standards::Check ensemble_check(const DesignEnsembleCheck& k) {
  standards::Check c;
  c.name = k.name;
  c.demand = k.demand;
  c.capacity = k.capacity;
  c.utilization = k.utilization;
  c.pass = k.pass;
  return c;
}

}  // namespace

DesignSensitivity run_design_sensitivity_ensemble(
    const std::string& scene_path, const std::vector<std::string>& overrides,
    const DesignEnsemble& base, std::uint64_t seed, double run_dt, int threads,
    const std::string& out_dir, const CancelFlag* cancel,
    const std::function<void(const std::string&)>& log) {
  const auto t0 = std::chrono::steady_clock::now();
  DesignSensitivity s;
  s.ensemble_samples = base.samples;
  s.run_wall_time_s = base.wall_time_s;
  for (const DesignEnsembleCheck& k : base.checks) {
    std::string quantity;
    s.checks.push_back(k.name);
    s.run.push_back(sensitivity_value(ensemble_check(k), &quantity));
    s.quantity.push_back(quantity);
    // The percentile's own uncertainty, for reading a change against it.
    double half = std::numeric_limits<double>::quiet_NaN();
    if (k.utilization_low && k.utilization_high && std::isfinite(*k.utilization_high) &&
        k.utilization != 0.0 && std::isfinite(k.utilization))
      half = 0.5 * (*k.utilization_high - *k.utilization_low) / std::abs(k.utilization);
    s.sampling.push_back(half);
  }
  const Scene scene = load_scene_file(scene_path, overrides);
  s.variants = sensitivity_variants(scene, run_dt);
  for (std::size_t v = 0; v < s.variants.size(); ++v) {
    SensitivityVariant& var = s.variants[v];
    if (var.status != "ok") continue;
    if (cancel_requested(cancel)) {
      var.status = "not run";
      var.message = "stopped";
      continue;
    }
    std::vector<std::string> set = overrides;
    for (const std::string& o : var.overrides)
      if (o.rfind(kDtKey, 0) != 0) set.push_back(o);
    const auto start = std::chrono::steady_clock::now();
    try {
      if (log) log(var.name + ": an ensemble of " + std::to_string(base.samples) + " rock paths");
      const std::string dir =
          (std::filesystem::path(out_dir) / ("sensitivity_" + std::to_string(v + 1))).string();
      const DesignEnsemble e = run_design_ensemble(scene_path, set, base.samples, seed, threads,
                                                   dir, cancel, log, 0.5 * run_dt);
      var.finished = e.finished;
      if (cancel_requested(cancel)) {
        var.status = "cancelled";
      } else if (e.checks.empty()) {
        var.status = "failed";
        var.message = std::to_string(e.failed) + " of " + std::to_string(e.samples) +
                      " samples failed: no percentiles";
      } else {
        for (const std::string& name : s.checks) {
          const auto c = std::find_if(e.checks.begin(), e.checks.end(),
                                      [&](const DesignEnsembleCheck& k) { return k.name == name; });
          var.values.push_back(c == e.checks.end() ? std::numeric_limits<double>::quiet_NaN()
                                                   : sensitivity_value(ensemble_check(*c)));
        }
      }
    } catch (const InputError& e) {
      var.status = "failed";
      var.message = e.what();
    }
    var.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }
  s.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return s;
}

}  // namespace iw
