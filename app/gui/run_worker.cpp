// Background jobs of the wizard (see run_worker.h).
#include "app/gui/run_worker.h"

#include "core/error.h"
#include "core/io/hdf5.h"
#include "core/io/scene_loader.h"
#include "core/sim/accuracy.h"


#include <QMetaObject>

#include <chrono>
#include <optional>
#include <filesystem>
#include <string>

namespace iw::gui {

std::optional<LiveFrame> read_last_snapshot(const std::string& results_h5, std::size_t& seen) {
  std::error_code ec;
  if (!std::filesystem::exists(results_h5, ec)) return std::nullopt;
  // The run writes the file as the view reads it: a dataset not there yet, or a file not yet
  // complete, is a frame to wait for, not an error.
  try {
    const h5::ReadFile file(results_h5);
    const std::size_t n = file.rows("/disc_time");
    if (n == 0 || n == seen) return std::nullopt;
    const std::string group = "/disc_snapshots/" + std::to_string(n - 1);
    LiveFrame f;
    const std::vector<double> times = file.doubles("/disc_time");
    f.t = times.empty() ? 0.0 : times.back();
    std::vector<std::size_t> dims;
    const std::vector<double> pos = file.array(group + "/position", -1, dims);
    f.discs.radius = file.doubles(group + "/radius");
    if (pos.size() != 2 * f.discs.radius.size()) return std::nullopt;
    for (std::size_t i = 0; i < f.discs.radius.size(); ++i) {
      f.discs.x.push_back(pos[2 * i]);
      f.discs.y.push_back(pos[2 * i + 1]);
    }
    const std::size_t s = file.rows("/time");
    const std::string vm_path =
        s > 0 ? "/snapshots/" + std::to_string(s - 1) + "/von_mises_nodal" : std::string();
    if (!vm_path.empty() && file.exists(vm_path)) {
      const std::vector<double> vm = file.array(vm_path, -1, dims);
      f.von_mises =
          Eigen::Map<const Eigen::VectorXd>(vm.data(), static_cast<Eigen::Index>(vm.size()));
    }
    seen = n;
    return f;
  } catch (const InputError&) {
    return std::nullopt;
  }
}

// ------------------------------------------------------------------------------- design run

RunController::RunController(QObject* parent) : QObject(parent) {}

RunController::~RunController() {
  cancel();
  wait();
}

bool RunController::start(const std::string& scene_path, const std::string& out_dir,
                          bool resume) {
  if (running_) return false;
  wait();
  cancel_.store(false);
  running_ = true;
  products_.reset();
  thread_ = std::thread([this, scene_path, out_dir, resume]() {
    auto products = std::make_shared<RunProducts>();
    products->scene_path = scene_path;
    products->out_dir = out_dir;
    const auto start = std::chrono::steady_clock::now();
    try {
      std::optional<ResumePoint> point;
      if (resume) {
        point.emplace(resume_point(out_dir));
        products->scene = point->scene;
      } else {
        products->scene = load_scene_file(scene_path);
      }
      const std::string h5 = (std::filesystem::path(out_dir) / "results.h5").string();
      std::size_t seen = 0;
      RunOptions options;
      options.out_dir = out_dir;
      options.cancel = &cancel_;
      options.checkpoint = true;
      double last = -1.0;
      options.progress = [this, &seen, &last, h5](double fraction) {
        if (fraction - last < 0.002 && fraction < 1.0) return;
        last = fraction;
        QMetaObject::invokeMethod(this, [this, fraction]() { emit progress(fraction); },
                                  Qt::QueuedConnection);
        // results.h5 is flushed at every snapshot; this thread is the one writing it, so reading
        // it here never overlaps a write.
        if (std::optional<LiveFrame> f = read_last_snapshot(h5, seen)) {
          auto shared = std::make_shared<LiveFrame>(std::move(*f));
          QMetaObject::invokeMethod(
              this,
              [this, shared]() {
                frame_ = *shared;
                emit frame(frame_.t);
              },
              Qt::QueuedConnection);
        }
      };
      products->outcome = run_scene(products->scene, options, point ? &*point : nullptr);
      if (products->outcome.coupled) {
        try {
          DesignOutcome d =
              evaluate_design(products->scene, products->outcome.mesh, *products->outcome.coupled);
          add_design_to_summary(products->outcome.summary_path, d);
          write_probe_csv((std::filesystem::path(out_dir) / "probes.csv").string(),
                          *products->outcome.coupled);
          products->design = std::move(d);
        } catch (const std::exception& e) {
          products->design_error = e.what();
        }
      }
    } catch (const std::exception& e) {
      products->error = e.what();
    }
    products->wall_time_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    {
      std::lock_guard<std::mutex> lock(mutex_);
      pending_ = std::move(products);
    }
    QMetaObject::invokeMethod(this, [this]() { deliver(); }, Qt::QueuedConnection);
  });
  return true;
}

std::shared_ptr<RunProducts> load_run_products(const std::string& dir) {
  StoredDesignRun stored = load_design_run(dir);
  auto p = std::make_shared<RunProducts>();
  p->opened = true;
  p->out_dir = dir;
  const std::string scene_toml = (std::filesystem::path(dir) / "scene.toml").string();
  std::error_code ec;
  p->scene_path = std::filesystem::exists(scene_toml, ec) ? scene_toml : stored.scene.source_path;
  p->scene = std::move(stored.scene);
  p->outcome.mesh = std::move(stored.mesh);
  p->outcome.results_path = stored.results_path;
  p->outcome.summary_path = stored.summary_path;
  p->outcome.cancelled = stored.run.cancelled;
  p->wall_time_s = stored.run.wall_time_s;
  p->outcome.coupled = std::move(stored.run);
  p->program_version = stored.program_version;
  p->created = stored.created;
  p->stored_verdict = stored.stored_verdict;
  p->stored_governing = stored.stored_governing;
  try {
    p->design = evaluate_design(p->scene, p->outcome.mesh, *p->outcome.coupled);
  } catch (const std::exception& e) {
    p->design_error = e.what();
  }
  return p;
}

bool RunController::open(const std::string& dir) {
  if (running_) return false;
  wait();
  running_ = true;
  opening_ = true;
  thread_ = std::thread([this, dir]() {
    std::shared_ptr<RunProducts> products;
    try {
      products = load_run_products(dir);
    } catch (const std::exception& e) {
      products = std::make_shared<RunProducts>();
      products->opened = true;
      products->out_dir = dir;
      products->error = e.what();
    }
    {
      std::lock_guard<std::mutex> lock(mutex_);
      pending_ = std::move(products);
    }
    QMetaObject::invokeMethod(this, [this]() { deliver(); }, Qt::QueuedConnection);
  });
  return true;
}

void RunController::deliver() {
  std::shared_ptr<const RunProducts> done;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    done = std::move(pending_);
    pending_.reset();
  }
  if (!done) return;
  running_ = false;
  if (opening_) {
    opening_ = false;
    // A folder that cannot be read leaves what was shown before.
    if (!done->error.empty()) {
      emit open_failed(QString::fromStdString(done->error));
      return;
    }
    products_ = std::move(done);
    emit opened();
    return;
  }
  products_ = std::move(done);
  emit finished();
}

void RunController::cancel() { cancel_.store(true); }

void RunController::wait() {
  if (thread_.joinable()) thread_.join();
  deliver();
}

// ------------------------------------------------------------------------------ calibration

CalibrationController::CalibrationController(QObject* parent) : QObject(parent) {}

CalibrationController::~CalibrationController() {
  cancel();
  wait();
}

void CalibrationController::start(const std::vector<Scene>& scenes, int steps) {
  cancel();
  wait();
  cancel_.store(false);
  running_ = true;
  thread_ = std::thread([this, scenes, steps]() {
    for (std::size_t k = 0; k < scenes.size() && !cancel_.load(); ++k) {
      Calibration c;
      try {
        // A preset's DT comes from the mesh (the staggered contact limit).
        Scene s = scenes[k].accuracy.empty()
                      ? scenes[k]
                      : resolve_accuracy(scenes[k], mesh_scene_body(scenes[k]), scene_discs(scenes[k]));
        c.fe_dt = s.transient.dt;
        s.transient.duration = steps * s.transient.dt;
        s.output.snapshots.clear();
        using clock = std::chrono::steady_clock;
        std::optional<clock::time_point> first;
        clock::time_point last;
        double f_first = 0.0, f_last = 0.0;
        RunOptions options;
        options.cancel = &cancel_;
        options.progress = [&](double fraction) {
          const auto now = clock::now();
          if (!first) {
            first = now;
            f_first = fraction;
          }
          last = now;
          f_last = fraction;
        };
        const RunOutcome out = run_scene(s, options);
        const double measured = (f_last - f_first) * steps;
        if (first && measured >= 1.0) {
          c.seconds_per_step = std::chrono::duration<double>(last - *first).count() / measured;
          c.steps_measured = static_cast<int>(std::lround(measured));
        }
        if (out.coupled) {
          c.substeps = out.coupled->substeps;
          c.staggered_limit = out.coupled->staggered_limit;
        }
      } catch (const std::exception& e) {
        c.error = e.what();
      }
      if (cancel_.load()) break;
      QMetaObject::invokeMethod(this, [this, k, c]() { emit measured(static_cast<int>(k), c); },
                                Qt::QueuedConnection);
    }
    QMetaObject::invokeMethod(
        this,
        [this]() {
          running_ = false;
          emit finished();
        },
        Qt::QueuedConnection);
  });
}

void CalibrationController::cancel() { cancel_.store(true); }

void CalibrationController::wait() {
  if (thread_.joinable()) thread_.join();
}

}  // namespace iw::gui
