// Background jobs of the wizard (see run_worker.h).
#include "app/gui/run_worker.h"

#include "core/error.h"
#include "core/io/scene_loader.h"
#include "core/sim/accuracy.h"

#include <hdf5.h>

#include <QMetaObject>

#include <chrono>
#include <optional>
#include <filesystem>
#include <string>

namespace iw::gui {

namespace {

/// Closes an HDF5 handle with the matching call when it goes out of scope.
class H5Handle {
 public:
  H5Handle(hid_t id, herr_t (*close)(hid_t)) : id_(id), close_(close) {}
  ~H5Handle() {
    if (id_ >= 0) close_(id_);
  }
  H5Handle(const H5Handle&) = delete;
  H5Handle& operator=(const H5Handle&) = delete;
  hid_t get() const { return id_; }
  bool ok() const { return id_ >= 0; }

 private:
  hid_t id_;
  herr_t (*close_)(hid_t);
};

/// Silences the HDF5 error stack printout for a scope (a missing dataset is expected here).
class QuietHdf5 {
 public:
  QuietHdf5() {
    H5Eget_auto2(H5E_DEFAULT, &func_, &data_);
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  }
  ~QuietHdf5() { H5Eset_auto2(H5E_DEFAULT, func_, data_); }
  QuietHdf5(const QuietHdf5&) = delete;
  QuietHdf5& operator=(const QuietHdf5&) = delete;

 private:
  H5E_auto2_t func_ = nullptr;
  void* data_ = nullptr;
};

/// Number of rows of a dataset (0 when missing).
hsize_t rows(hid_t file, const std::string& path) {
  if (H5Lexists(file, path.c_str(), H5P_DEFAULT) <= 0) return 0;
  H5Handle ds(H5Dopen2(file, path.c_str(), H5P_DEFAULT), H5Dclose);
  if (!ds.ok()) return 0;
  H5Handle space(H5Dget_space(ds.get()), H5Sclose);
  hsize_t dims[2] = {0, 0};
  if (H5Sget_simple_extent_ndims(space.get()) < 1) return 0;
  H5Sget_simple_extent_dims(space.get(), dims, nullptr);
  return dims[0];
}

std::vector<double> read_doubles(hid_t file, const std::string& path) {
  std::vector<double> out;
  if (H5Lexists(file, path.c_str(), H5P_DEFAULT) <= 0) return out;
  H5Handle ds(H5Dopen2(file, path.c_str(), H5P_DEFAULT), H5Dclose);
  if (!ds.ok()) return out;
  H5Handle space(H5Dget_space(ds.get()), H5Sclose);
  const hssize_t n = H5Sget_simple_extent_npoints(space.get());
  if (n <= 0) return out;
  out.resize(static_cast<std::size_t>(n));
  if (H5Dread(ds.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()) < 0)
    out.clear();
  return out;
}

}  // namespace

std::optional<LiveFrame> read_last_snapshot(const std::string& results_h5, std::size_t& seen) {
  QuietHdf5 quiet;
  std::error_code ec;
  if (!std::filesystem::exists(results_h5, ec)) return std::nullopt;
  H5Handle file(H5Fopen(results_h5.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
  if (!file.ok()) return std::nullopt;
  const hsize_t n = rows(file.get(), "/disc_time");
  if (n == 0 || n == seen) return std::nullopt;
  const std::string group = "/disc_snapshots/" + std::to_string(n - 1);
  LiveFrame f;
  const std::vector<double> times = read_doubles(file.get(), "/disc_time");
  f.t = times.empty() ? 0.0 : times.back();
  const std::vector<double> pos = read_doubles(file.get(), group + "/position");
  f.discs.radius = read_doubles(file.get(), group + "/radius");
  if (pos.size() != 2 * f.discs.radius.size()) return std::nullopt;
  for (std::size_t i = 0; i < f.discs.radius.size(); ++i) {
    f.discs.x.push_back(pos[2 * i]);
    f.discs.y.push_back(pos[2 * i + 1]);
  }
  const hsize_t s = rows(file.get(), "/time");
  if (s > 0) {
    const std::vector<double> vm =
        read_doubles(file.get(), "/snapshots/" + std::to_string(s - 1) + "/von_mises_nodal");
    f.von_mises = Eigen::Map<const Eigen::VectorXd>(vm.data(), static_cast<Eigen::Index>(vm.size()));
  }
  seen = n;
  return f;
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
