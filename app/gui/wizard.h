// The design wizard: project and code, site, rocks, wall, accuracy, run, results, report. The
// input pages edit a SceneForm (every field is checked by the scene loader as it is typed);
// the run page runs the saved scene in a worker thread; the results and report pages show and
// export what the run produced.
#pragma once

#include "app/gui/run_worker.h"
#include "app/gui/scene_form.h"
#include "app/gui/views.h"
#include "core/sim/accuracy.h"

#include <QWizard>
#include <QStringList>
#include <QWizardPage>

#include <functional>
#include <memory>
#include <string>
#include <thread>
#include <vector>

class QBoxLayout;
class QCheckBox;
class QCloseEvent;
class QComboBox;
class QFormLayout;
class QGroupBox;
class QLabel;
class QLineEdit;
class QPlainTextEdit;
class QProgressBar;
class QPushButton;
class QRadioButton;
class QSlider;
class QTableWidget;
class QTimer;
class QVBoxLayout;

namespace iw::gui {

class DesignWizard;

enum PageId { kProjectPage, kSitePage, kRocksPage, kWallPage, kAccuracyPage, kRunPage,
              kResultsPage, kReportPage };

/// A wizard page whose fields are form keys: each widget is named after its key path
/// (objectName), shows the scene's value, and sends what is typed to the form. The page shows
/// the loader's message when it names one of its keys, and Next stays disabled while it does.
class FormPage : public QWizardPage {
  Q_OBJECT

 public:
  FormPage(DesignWizard* wizard, int id, const QString& title, const QString& subtitle);
  bool isComplete() const override;

 protected:
  using Reader = std::function<std::string(const Scene&)>;
  QLineEdit* line(const std::string& key, Reader read, const QString& unit_hint = {});
  /// Two line edits written as one `[a, b]` value.
  std::pair<QLineEdit*, QLineEdit*> pair(const std::string& key,
                                         std::function<Eigen::Vector2d(const Scene&)> read);
  QComboBox* choice(const std::string& key, const std::vector<std::pair<QString, std::string>>& items,
                    Reader read);
  /// A table of (x, y) points written as `[[x, y], ...]`, with add and remove buttons.
  /// `headers` names the two columns; `format` writes the cells (row by row, as typed) as the
  /// field's TOML value instead of the list of points.
  using CellFormat = std::function<std::string(const std::vector<std::pair<std::string, std::string>>&)>;
  QWidget* points(const std::string& key,
                  std::function<std::vector<Eigen::Vector2d>(const Scene&)> read,
                  QTableWidget** table_out = nullptr, const QStringList& headers = {},
                  CellFormat format = {});
  /// Re-reads the widgets of the field `key` from the scene.
  void reload_key(const std::string& key);
  /// A "typical values" menu button beside a line edit.
  QWidget* with_typical(QLineEdit* edit, const std::vector<std::pair<QString, QString>>& values);
  /// The page's message line (the loader's error when it concerns this page).
  QLabel* error_label() const { return error_; }
  /// Extra condition for Next besides the form (e.g. a packing that fails).
  virtual bool extra_complete() const { return true; }
  /// Called after every validation and after a new base scene.
  virtual void refresh() {}

  SceneForm& form() const;
  DesignWizard* wizard_;
  int id_;

 private:
  void on_validated();
  void reload();
  struct Binding {
    std::string key;
    std::vector<QWidget*> widgets;
    std::function<void()> reload;
  };
  std::vector<Binding> bindings_;
  QLabel* error_ = nullptr;
  bool loading_ = false;

 protected:
  bool loading() const { return loading_; }
  void add_error_label(QBoxLayout* layout);
};

class ProjectPage : public FormPage {
  Q_OBJECT
 public:
  explicit ProjectPage(DesignWizard* w);

 protected:
  void refresh() override;

 private:
  QWidget* uni_ = nullptr;
  QComboBox* code_ = nullptr;
};

class SitePage : public FormPage {
  Q_OBJECT
 public:
  explicit SitePage(DesignWizard* w);

 protected:
  void refresh() override;

 private:
  SceneView* view_ = nullptr;
  QLabel* zone_ = nullptr;
};

class RocksPage : public FormPage {
  Q_OBJECT
 public:
  explicit RocksPage(DesignWizard* w);
  /// Packs the source now (normally on a short timer after a change).
  void pack_now();
  int packed_count() const { return packed_; }

 protected:
  void refresh() override;
  bool extra_complete() const override { return pack_error_.empty(); }

 private:
  /// Sends the choice of the two combo boxes (count or volume, radius range or grading).
  void kind_changed();
  /// Shows the rows of the chosen kinds and the grading curve.
  void show_kind();
  /// The "Blocks" group: how many rocks, their sizes (a radius range or a grading) and the
  /// packing seed.
  QGroupBox* blocks_group();
  /// The grading's row: its table with the typical curves, and the curve.
  QWidget* grading_editor();
  /// The rocks' material: density, restitution and friction.
  QGroupBox* rock_material_group();
  /// The contact of a rock with the wall's concrete.
  QGroupBox* wall_contact_group();
  /// The right column: the source zone's polygon, the scene and the packing's summary.
  QVBoxLayout* source_column();
  QFormLayout* blocks_ = nullptr;
  QComboBox* amount_ = nullptr;    ///< "rocks.amount": count, volume
  QComboBox* sizes_ = nullptr;     ///< "rocks.sizes": uniform, grading
  QWidget *count_row_ = nullptr, *fraction_row_ = nullptr, *radius_row_ = nullptr,
          *grading_row_ = nullptr;
  QLabel* volume_ = nullptr;       ///< "rocks.volume": the target volume in m3 per m
  QTableWidget* grading_ = nullptr;
  PlotWidget* curve_ = nullptr;    ///< "rocks.grading_curve"
  SceneView* view_ = nullptr;
  QLabel* info_ = nullptr;
  QTimer* timer_ = nullptr;
  std::string pack_error_;
  int packed_ = 0;
};

class WallPage : public FormPage {
  Q_OBJECT
 public:
  explicit WallPage(DesignWizard* w);
  void mesh_now();
  int meshed_elements() const { return elements_; }

 protected:
  void refresh() override;
  bool extra_complete() const override { return mesh_error_.empty(); }

 private:
  SceneView* view_ = nullptr;
  QLabel* info_ = nullptr;
  QTimer* timer_ = nullptr;
  std::string mesh_error_;
  int elements_ = 0;
};

/// The accuracy page: the presets of core/sim/accuracy.h (the scene gets `accuracy = "..."`)
/// or a custom DT and DEM safety.
class AccuracyPage : public FormPage {
  Q_OBJECT
 public:
  explicit AccuracyPage(DesignWizard* w);
  void initializePage() override;
  void cleanupPage() override;
  /// Starts the calibration runs (one short run per preset, in the background).
  void calibrate();
  bool calibrating() const;
  void select_preset(int index);
  /// Custom: the per-key DT and safety, starting from the preset's resolved values.
  void select_custom();

 protected:
  void refresh() override;

 private:
  void fill_table();
  void show_step();
  std::vector<QRadioButton*> radios_;
  QRadioButton* custom_ = nullptr;
  QTableWidget* table_ = nullptr;
  QLabel* calib_info_ = nullptr;
  QPushButton* calib_button_ = nullptr;
  std::vector<Calibration> measured_;
  std::unique_ptr<CalibrationController> calibration_;
};

class RunPage : public QWizardPage {
  Q_OBJECT
 public:
  explicit RunPage(DesignWizard* w);
  void initializePage() override;
  bool isComplete() const override;
  void start();
  void cancel();
  /// Continues the run stopped in the results folder from its checkpoint (Continue run).
  void resume();
  QLineEdit* out_dir() const { return out_; }

 private:
  void on_finished();
  /// Continue run is offered when the folder holds a stopped run's checkpoint.
  void offer_resume();
  /// While a run goes: only Stop is enabled (and the folder and Back are locked).
  void lock_for_run();
  DesignWizard* wizard_;
  QLineEdit* out_ = nullptr;
  QPushButton *start_ = nullptr, *cancel_ = nullptr, *resume_ = nullptr;
  QProgressBar* bar_ = nullptr;
  QLabel* status_ = nullptr;
  SceneView* view_ = nullptr;
  SceneView* closeup_ = nullptr;   ///< the wall and the rocks near it
  QPlainTextEdit* log_ = nullptr;
};

class ResultsPage : public QWizardPage {
  Q_OBJECT
 public:
  explicit ResultsPage(DesignWizard* w);
  void initializePage() override;
  void show_snapshot(int index);

 private:
  DesignWizard* wizard_;
  QSlider* slider_ = nullptr;
  QLabel* time_ = nullptr;
  QLabel* verdict_ = nullptr;
  SceneView* view_ = nullptr;
  SceneView* closeup_ = nullptr;
  PlotWidget* plot_ = nullptr;
  QTableWidget* checks_ = nullptr;
  double vm_max_ = 0.0;
};

class ReportPage : public QWizardPage {
  Q_OBJECT
 public:
  explicit ReportPage(DesignWizard* w);
  ~ReportPage() override;
  void initializePage() override;
  void export_pdf();
  bool exporting() const { return exporting_; }

 signals:
  void exported(bool ok, QString message);

 private:
  DesignWizard* wizard_;
  QLineEdit* path_ = nullptr;
  QCheckBox* validation_ = nullptr;
  QPushButton *export_ = nullptr, *open_ = nullptr;
  QLabel* status_ = nullptr;
  QLabel* files_ = nullptr;   ///< what the results folder holds
  QString path_dir_;          ///< the results folder path_ was set for
  void list_files();
  std::thread thread_;
  bool exporting_ = false;
};

class DesignWizard : public QWizard {
  Q_OBJECT

 public:
  explicit DesignWizard(QWidget* parent = nullptr);
  ~DesignWizard() override;

  SceneForm& form() { return *form_; }
  RunController& runner() { return *runner_; }
  /// Loads a scene file into the form (false with the message when it cannot).
  bool open_scene(const QString& path, QString* error);
  /// Writes the current scene to `path` (false while the form is invalid, or on a write error).
  bool save_scene(const QString& path, QString* error);
  /// The file the scene was last opened from or saved to (empty for a new one).
  const QString& scene_path() const { return scene_path_; }
  /// Opens a results folder written by `impactwall design` or by a run of the wizard: reads it
  /// on the worker thread (load_design_run), then fills the form from the run's scene and shows
  /// the results page. Returns false at once (with the reason) while a run or a load is going;
  /// otherwise the outcome comes later: results_opened(true, ""), or results_opened(false,
  /// the loader's message) after warn() showed it, with the wizard left as it was.
  bool open_results(const QString& dir, QString* error = nullptr);

  /// Asks a yes/no question (a message box; tests replace it).
  std::function<bool(const QString&)> confirm;
  /// Shows an error (a warning message box; tests replace it).
  std::function<void(const QString& title, const QString& text)> warn;

 signals:
  void results_opened(bool ok, QString message);

 public:

  template <typename Page>
  Page* page_as(int id) const { return qobject_cast<Page*>(page(id)); }

 protected:
  void closeEvent(QCloseEvent* event) override;
  void reject() override;
  void accept() override;

 private:
  bool may_close();
  void open_dialog();
  void open_results_dialog();
  void on_results_opened();
  void save_dialog();
  SceneForm* form_;
  RunController* runner_;
  QString scene_path_;
  QString results_dir_;   ///< the folder last opened (for the folder dialog)
};

}  // namespace iw::gui
