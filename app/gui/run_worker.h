// Work off the interface thread: the design run (run_scene + the design checks, as
// `impactwall design` does them) with progress, live frames and cancellation, and the short
// calibration runs that measure the cost of a step for the accuracy presets. Each job runs on a
// std::thread and reports back through queued calls on the controller's (interface) thread.
#pragma once

#include "workflows/design.h"
#include "app/gui/views.h"
#include "workflows/pipeline.h"

#include <QObject>

#include <atomic>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

namespace iw::gui {

/// The rocks and the wall's von Mises at the last snapshot written to results.h5.
struct LiveFrame {
  double t = 0.0;                   ///< [s]
  DiscCloud discs;
  Eigen::VectorXd von_mises;        ///< nodal [Pa]; empty when no FE snapshot yet
};

/// Reads the last disc snapshot (and the last FE snapshot) of a results.h5 that may still be
/// open for writing in this process. `seen` is the number of disc snapshots already returned;
/// nothing is read when there is no new one.
std::optional<LiveFrame> read_last_snapshot(const std::string& results_h5, std::size_t& seen);

/// What a design run produced.
struct RunProducts {
  std::string scene_path, out_dir;
  Scene scene;
  RunOutcome outcome;
  std::optional<DesignOutcome> design;
  std::string error;                ///< the run failed with this message (nothing else is set)
  std::string design_error;         ///< the run finished but the checks could not be made
  double wall_time_s = 0.0;
  /// Opened from an existing results folder (load_design_run) rather than run here: the
  /// program that ran it, when (ISO 8601 UTC), and the verdict summary.json stored.
  bool opened = false;
  std::string program_version, created, stored_verdict, stored_governing;
};

/// Reads a results folder written by `impactwall design` (or by the wizard) into the products
/// a run gives: load_design_run, then the design checks recomputed from it (as `impactwall
/// report` does). Throws InputError with the loader's message when the folder cannot be read.
std::shared_ptr<RunProducts> load_run_products(const std::string& dir);

class RunController : public QObject {
  Q_OBJECT

 public:
  explicit RunController(QObject* parent = nullptr);
  ~RunController() override;

  /// Runs the scene file `scene_path` into `out_dir` (loaded with load_scene_file, exactly as
  /// `impactwall design` would). A stop (cancel()) writes out_dir/checkpoint.iwck beside the
  /// partial results. With `resume`, continues instead the run stopped in `out_dir` from that
  /// checkpoint (resume_point(); the scene is the checkpoint's, `scene_path` only names it),
  /// as `impactwall design --resume out_dir` would. False when a run is already going.
  bool start(const std::string& scene_path, const std::string& out_dir, bool resume = false);
  /// Reads the results folder `dir` on the worker thread (load_run_products); then emits
  /// opened() with products() replaced, or open_failed() with the loader's message and
  /// products() unchanged. False when a run or a load is already going.
  bool open(const std::string& dir);
  bool opening() const { return opening_; }
  /// Asks the run to stop at its next step; it then writes its partial results and finishes.
  void cancel();
  bool running() const { return running_; }
  /// Blocks until the worker has ended (after cancel(), one step); products() is then set.
  void wait();
  std::shared_ptr<const RunProducts> products() const { return products_; }

 signals:
  void progress(double fraction);
  void frame(double t);             ///< a new live frame (live_frame())
  void finished();                  ///< products() holds the outcome
  void opened();                    ///< products() holds the folder open() read
  void open_failed(QString message);

 public:
  const LiveFrame& live_frame() const { return frame_; }

 private:
  /// Hands the worker's products to the interface thread (once; no-op when already done).
  void deliver();

  std::thread thread_;
  CancelFlag cancel_{false};
  bool running_ = false;
  bool opening_ = false;
  std::mutex mutex_;
  std::shared_ptr<const RunProducts> pending_;   ///< set by the worker, under mutex_
  std::shared_ptr<const RunProducts> products_;
  LiveFrame frame_;
};

/// Cost of a coupled step measured by a short run of the scene at a given FE step.
struct Calibration {
  double fe_dt = 0.0;               ///< DT [s]
  double seconds_per_step = 0.0;    ///< wall time per FE step (with its DEM substeps) [s]
  int steps_measured = 0;
  int substeps = 0;                 ///< DEM steps per FE step
  double staggered_limit = 0.0;     ///< 2 sqrt(m_node / k_n) [s]
  std::string error;
};

/// Runs the first `steps` FE steps of each scene in turn (nothing written) and measures them.
class CalibrationController : public QObject {
  Q_OBJECT

 public:
  explicit CalibrationController(QObject* parent = nullptr);
  ~CalibrationController() override;
  void start(const std::vector<Scene>& scenes, int steps = 1000);
  void cancel();
  bool running() const { return running_; }
  void wait();

 signals:
  void measured(int index, iw::gui::Calibration result);
  void finished();

 private:
  std::thread thread_;
  CancelFlag cancel_{false};
  bool running_ = false;
};

}  // namespace iw::gui
