// Runs the analyses a scene asks for on one FE body: static, modal, transient (SS22), with
// probes, section resultants, snapshots and the energy ledger. Builds only the contributors
// the scene calls for (listed in effects()).
#pragma once

#include "core/fem/fe_model.h"
#include "core/fem/foundation.h"
#include "core/fem/stress.h"
#include "core/modal/modal.h"
#include "core/scene/scene.h"
#include "core/time/ss22.h"
#include "core/time/time_function.h"

#include <atomic>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace iw {

class ResultsWriter;
class CheckpointWriter;
class CheckpointReader;

struct ProbeHistory {
  std::string name;
  Eigen::Vector2d position;   ///< [m]
  int node = -1;              ///< -1 for a point probe
  std::vector<double> t, sigma_xx, sigma_yy, sigma_xy, von_mises;   ///< [s], [Pa]
  std::vector<double> ux, uy;                                       ///< [m]
  double max_von_mises = 0.0;   ///< [Pa]
  double time_of_max = 0.0;     ///< [s]
};

struct SectionHistory {
  std::string name;
  std::vector<double> t, normal, shear, moment;   ///< [s], [N], [N], [N m]
};

struct FeRunResult {
  std::vector<std::string> effects;
  std::vector<double> modes_hz;
  std::optional<ModalResult> modal;
  std::vector<ProbeHistory> probes;
  std::vector<SectionHistory> sections;
  double duration = 0.0;   ///< [s] simulated (transient), 0 otherwise
  double dt = 0.0;         ///< [s]
  long steps = 0;
  long steps_at_rest = 0;  ///< transient steps not solved: the body at rest, its loads unchanged
  double wall_time_s = 0.0;
  bool cancelled = false;  ///< stopped by the cancel flag before `duration`
  double time_reached = 0.0;   ///< [s] last transient time computed (= duration when complete)
  double max_relative_energy_error = 0.0;   ///< transient energy balance, 0 when none ran
  /// Rayleigh damping from the material's damping_ratio: the ratio, the first two modes of the
  /// supported body it was set at, and the coefficients (absent otherwise).
  struct MaterialDamping {
    double ratio = 0.0, f1_hz = 0.0, f2_hz = 0.0, a0 = 0.0, a1 = 0.0;
  };
  std::optional<MaterialDamping> material_damping;
  /// A body on a frictional base: its motion (absent with fixed supports).
  std::optional<BaseMotionHistory> base_motion;
  std::vector<std::string> warnings;
};

/// The scene's single FE body; throws InputError when the scene has none or several (this
/// version analyses one body).
const BodySpec& single_fe_body(const Scene& scene);

/// The Rayleigh damping of the body's material damping_ratio: the ratio at the first two modes
/// of `supported` (the body's model with the scene's supports fixed). nullopt for a ratio of 0;
/// InputError when the body has no two elastic modes.
std::optional<FeRunResult::MaterialDamping> material_rayleigh(const Scene& scene,
                                                              const FeModel& supported);

/// Progress callback: fraction of the transient done, in [0, 1].
using ProgressCallback = std::function<void(double)>;

/// Cancel flag, set by another thread (the GUI) or a signal handler (the CLI). The analyses read
/// it once per step; when set they stop, flush what they have written and return normally with
/// `cancelled` and `time_reached` set in their result.
using CancelFlag = std::atomic<bool>;
inline bool cancel_requested(const CancelFlag* flag) {
  return flag != nullptr && flag->load(std::memory_order_relaxed);
}

class FeAnalysis {
 public:
  /// Builds the model of the scene's (single) body on `mesh`, its supports, loads and probes.
  /// Throws InputError for sets or points the mesh does not have.
  FeAnalysis(const Scene& scene, FeMesh mesh);
  ~FeAnalysis();

  /// Runs static, modal and transient analyses in that order, as enabled in the scene.
  /// `writer` may be null (nothing written).
  /// `resume` (may be null): continue a stopped run from its checkpoint state (read after the
  /// results position); `writer` is then the reopened file, cut back to the checkpoint.
  FeRunResult run(ResultsWriter* writer, const ProgressCallback& progress = {},
                  CheckpointReader* resume = nullptr);
  /// A flag read once per transient step (null: none); see CancelFlag.
  void set_cancel_flag(const CancelFlag* flag) { cancel_ = flag; }
  /// When the cancel flag stops run(), the checkpoint state (the results position, then the
  /// transient state) goes to `*sink` before the stop is written (null: none).
  void set_checkpoint_sink(std::string* sink) { checkpoint_ = sink; }

  /// The transient state and the histories of `result`, bitwise, for a checkpoint; and back,
  /// after begin_transient() (InputError through CheckpointReader when it does not fit the scene).
  void save_transient(CheckpointWriter& out, const FeRunResult& result) const;
  void restore_transient(CheckpointReader& in, FeRunResult& result);

  const FeModel& model() const { return *model_; }
  /// The body's frictional base ([[supports]] type = "frictional"), null with fixed supports.
  const FrictionalBase* base() const { return base_.get(); }
  const std::vector<std::string>& effects() const { return effects_; }

  /// The static and modal analyses the scene asks for (run() calls it first).
  void run_static_and_modal(FeRunResult& result, ResultsWriter* writer);

  // --- transient stepping, for drivers that add loads of their own (the FE-DEM coupling) ----
  /// Sets up SS22 with the scene's transient dt, the initial state (at rest, or in static
  /// equilibrium under the loads at t = 0 when transient.initial = "static"), the probe and
  /// section series, and records t = 0. run() calls it; a driver calls it instead of run().
  void begin_transient(FeRunResult& result, ResultsWriter* writer);
  /// One SS22 step under the scene's loads averaged over the step plus `extra_average` (a full
  /// nodal vector [N], averaged over the step; may be null). Records, snapshots and checks the
  /// energy ledger as run() does. Throws SolverError on NaN.
  void step_transient(const Eigen::VectorXd* extra_average, FeRunResult& result,
                      ResultsWriter* writer);
  /// Transient state: full displacement and velocity vectors [m], [m/s], time [s], steps.
  [[nodiscard]] Eigen::VectorXd displacement() const;
  [[nodiscard]] Eigen::VectorXd velocity() const;
  /// The same into `out`, resized only when its size differs (no allocation in a loop).
  void displacement(Eigen::VectorXd& out) const;
  void velocity(Eigen::VectorXd& out) const;
  /// Acceleration at the end of the last step, a_{n+1} = 2 alpha - a_n (theta1 = 1/2) [m/s^2].
  [[nodiscard]] Eigen::VectorXd acceleration() const;
  [[nodiscard]] double transient_time() const;
  [[nodiscard]] long transient_steps() const;   ///< steps the scene's duration needs
  /// Energy of the FE body [J]: kinetic + strain - initial strain + Rayleigh and SS22's
  /// numerical dissipation - work of
  /// the scene's loads (constant when the scheme conserves energy), and the work of the extra
  /// loads alone.
  [[nodiscard]] double transient_energy_without_extra() const;
  [[nodiscard]] double extra_work() const;
  /// The full displacement vector at the end of the next transient step under the scene's
  /// loads alone (no extra load): the step is linear, so with an extra step-averaged load f it
  /// ends at this plus load_response(f).
  void predict_free(Eigen::VectorXd& u_full) const;
  /// The change of the end-of-step displacement that a step-averaged load `f_full` adds:
  /// dt^2 / 2 S^-1 f (full vectors; 0 at the supported DOFs).
  void load_response(const Eigen::VectorXd& f_full, Eigen::VectorXd& du_full) const;
  /// SS22's numerical dissipation so far [J]: what theta1, theta2 > 1/2 take out of the body
  /// (a named term of the FE ledger; 0 for theta1 = theta2 = 1/2).
  [[nodiscard]] double numerical_dissipation() const;
  /// Rayleigh (structural) damping's dissipation so far [J].
  [[nodiscard]] double rayleigh_dissipation() const;
  /// Strain energy of the static start [J] (0 without one).
  [[nodiscard]] double initial_strain_energy() const;
  /// v'Mv/2 and u'Ku/2 of the current state, evaluated on first use after a step.
  [[nodiscard]] double kinetic_energy() const;
  [[nodiscard]] double strain_energy() const;
  /// Steps between evaluations of the FE energy ledger (its max relative error) besides the
  /// recorded steps (probe_every and the last); 1 (the default) is every step. The work and
  /// dissipation integrals are accumulated every step whatever the setting, and NaN is caught
  /// every step through them. Set before begin_transient().
  void set_energy_every(long n) { energy_every_ = n < 1 ? 1 : n; }
  /// SS22's implementation (Ss22::Path::blocked by default; reference: the earlier Eigen one,
  /// for comparisons). Set before begin_transient().
  void set_ss22_path(Ss22::Path path) { ss22_path_ = path; }
  /// Ends a transient stopped before its duration (cancelled): records the state reached when
  /// the last step was off the probe_every grid, and writes it as a snapshot unless the step
  /// had one, so the results end where the run stopped.
  void stop_transient(FeRunResult& result, ResultsWriter* writer);

  /// Full nodal force vector of all loads at time t, or averaged over [a, b].
  Eigen::VectorXd load_at(double t) const;
  Eigen::VectorXd load_average(double a, double b) const;

 private:
  const CancelFlag* cancel_ = nullptr;
  std::string* checkpoint_ = nullptr;
  struct Load {
    Eigen::VectorXd force;   ///< full-size nodal vector at factor 1 [N]
    TimeFunction time;
  };
  struct Probe {
    ProbeSpec spec;
    StressProbe stress;
    Eigen::MatrixXd weights;   ///< displacement interpolation: (node, weight) rows
  };
  struct Transient;
  void record(double t, const Eigen::VectorXd& u, const Eigen::VectorXd& reactions,
              FeRunResult& result, ResultsWriter* writer) const;
  void snapshot(double t, const Eigen::VectorXd& u, const Eigen::VectorXd& v,
                ResultsWriter* writer) const;
  void start_series(FeRunResult& result, ResultsWriter* writer);
  Eigen::VectorXd transient_reactions(double t) const;
  void refresh_energies() const;
  bool series_started_ = false;
  long energy_every_ = 1;
  Ss22::Path ss22_path_ = Ss22::Path::blocked;
  std::unique_ptr<Transient> tr_;

  const Scene& scene_;
  std::unique_ptr<FeModel> model_;
  std::vector<Load> loads_;
  std::vector<Probe> probes_;
  std::vector<std::pair<SectionSpec, std::vector<int>>> sections_;
  std::vector<std::string> effects_;
  std::optional<FeRunResult::MaterialDamping> material_damping_;
  SparseMatrix damping_full_;   ///< a0 M + a1 K when damping is on
  // A frictional base: its springs (bonded, in model_'s stiffness for the static start and the
  // modes; taken out of the transient's K, where the base forces are explicit).
  std::unique_ptr<FrictionalBase> base_;
  SparseMatrix base_stiffness_;
  void update_base_force();
  // Pieces of the constructor, in its order; each throws InputError naming the scene key.
  /// The supports: fixed nodes, or a frictional base whose springs join model_'s stiffness.
  void add_supports(const Scene& scene);
  /// The scene's loads into loads_, and their effects.
  void add_loads(const Scene& scene);
  /// damping_full_ and material_damping_: given Rayleigh coefficients or the material's ratio.
  void add_damping(const Scene& scene, const BodySpec& body);
  /// The output probes: their stress probe and displacement interpolation.
  void add_probes(const Scene& scene);
  /// The output sections with their node sets.
  void add_sections(const Scene& scene);
};

}  // namespace iw
