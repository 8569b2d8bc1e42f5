// The run, results and report pages of the wizard.
#include "app/gui/wizard.h"

#include "workflows/validation.h"
#include "core/results/summary.h"
#include "reports/report.h"

#include <QAbstractButton>
#include <QBoxLayout>
#include <QCheckBox>
#include <QDateTime>
#include <QDesktopServices>
#include <QDir>
#include <QFileDialog>
#include <QFileInfo>
#include <QHeaderView>
#include <QLabel>
#include <QLineEdit>
#include <QMetaObject>
#include <QPlainTextEdit>
#include <QProgressBar>
#include <QPushButton>
#include <QSlider>
#include <QSplitter>
#include <QTableWidget>
#include <QUrl>

#include <filesystem>
#include <fstream>

#ifndef IW_SOURCE_SAMPLES
#define IW_SOURCE_SAMPLES "samples"
#endif

namespace iw::gui {

// -------------------------------------------------------------------------------------- run

RunPage::RunPage(DesignWizard* w) : wizard_(w) {
  setTitle(tr("Run"));
  setSubTitle(tr("The coupled FE-DEM run of the saved scene, as impactwall design runs it. Stop "
                 "keeps what was computed so far (results.h5 and summary.json up to that time) "
                 "and a checkpoint, from which Continue runs on to the scene's end."));
  auto* layout = new QVBoxLayout(this);
  auto* row = new QHBoxLayout;
  row->addWidget(new QLabel(tr("Results folder"), this));
  out_ = new QLineEdit(this);
  out_->setObjectName(QStringLiteral("run.out_dir"));
  row->addWidget(out_, 1);
  auto* browse = new QPushButton(tr("Browse..."), this);
  connect(browse, &QPushButton::clicked, this, [this]() {
    const QString dir = QFileDialog::getExistingDirectory(this, tr("Results folder"), out_->text());
    if (!dir.isEmpty()) out_->setText(dir);
  });
  row->addWidget(browse);
  start_ = new QPushButton(tr("Start run"), this);
  start_->setObjectName(QStringLiteral("run.start"));
  cancel_ = new QPushButton(tr("Stop run"), this);
  cancel_->setObjectName(QStringLiteral("run.stop"));
  cancel_->setEnabled(false);
  resume_ = new QPushButton(tr("Continue run"), this);
  resume_->setObjectName(QStringLiteral("run.continue"));
  resume_->setEnabled(false);
  resume_->setToolTip(tr("Continue the run stopped in the results folder from its checkpoint "
                         "(same as impactwall design --resume FOLDER)"));
  row->addWidget(start_);
  row->addWidget(cancel_);
  row->addWidget(resume_);
  layout->addLayout(row);
  bar_ = new QProgressBar(this);
  bar_->setObjectName(QStringLiteral("run.progress"));
  bar_->setRange(0, 1000);
  bar_->setValue(0);
  layout->addWidget(bar_);
  status_ = new QLabel(tr("Not started."), this);
  status_->setObjectName(QStringLiteral("run.status"));
  status_->setWordWrap(true);
  layout->addWidget(status_);
  auto* views = new QHBoxLayout;
  view_ = new SceneView(this);
  view_->setObjectName(QStringLiteral("run.view"));
  views->addWidget(view_, 3);
  closeup_ = new SceneView(this);
  closeup_->setObjectName(QStringLiteral("run.closeup"));
  views->addWidget(closeup_, 2);
  layout->addLayout(views, 3);
  log_ = new QPlainTextEdit(this);
  log_->setObjectName(QStringLiteral("run.log"));
  log_->setReadOnly(true);
  log_->setMaximumHeight(130);
  layout->addWidget(log_, 1);

  connect(start_, &QPushButton::clicked, this, &RunPage::start);
  connect(cancel_, &QPushButton::clicked, this, &RunPage::cancel);
  connect(resume_, &QPushButton::clicked, this, &RunPage::resume);
  connect(out_, &QLineEdit::textChanged, this, [this]() { offer_resume(); });
  RunController* runner = &wizard_->runner();
  connect(runner, &RunController::progress, this, [this](double f) {
    bar_->setValue(static_cast<int>(std::lround(1000.0 * f)));
    const double duration = wizard_->form().scene().transient.duration;
    status_->setText(tr("Running: t = %1 s of %2 s.").arg(f * duration, 0, 'f', 3).arg(duration));
  });
  connect(runner, &RunController::frame, this, [this](double t) {
    const LiveFrame& f = wizard_->runner().live_frame();
    for (SceneView* v : {view_, closeup_}) {
      v->set_discs(f.discs);
      if (f.von_mises.size() > 0) v->set_field(f.von_mises, tr("von Mises"));
    }
    view_->set_caption(tr("t = %1 s (last snapshot written)").arg(t, 0, 'f', 3));
    closeup_->set_caption(tr("the wall, t = %1 s").arg(t, 0, 'f', 3));
  });
  connect(runner, &RunController::finished, this, &RunPage::on_finished);
  connect(runner, &RunController::opened, this, [this]() {
    const auto p = wizard_->runner().products();
    if (!p) return;
    const double reached = p->outcome.coupled ? p->outcome.coupled->time_reached : 0.0;
    status_->setText(tr("Opened %1: a run of %2 (%3)%4; Start runs the scene again into this "
                        "folder.")
                         .arg(QString::fromStdString(p->out_dir),
                              QString::fromStdString(p->created),
                              QString::fromStdString(p->program_version),
                              p->outcome.cancelled
                                  ? tr(", stopped at t = %1 s").arg(reached, 0, 'f', 4)
                                  : QString()));
    bar_->setValue(p->outcome.cancelled && p->scene.transient.duration > 0.0
                       ? static_cast<int>(std::lround(1000.0 * reached / p->scene.transient.duration))
                       : 1000);
    for (SceneView* v : {view_, closeup_}) {
      v->set_field(Eigen::VectorXd(), QString());
      v->set_discs({});
    }
    log_->appendPlainText(tr("%1  opened %2 (results.h5 and summary.json, not rerun)")
                              .arg(QDateTime::currentDateTime().toString(Qt::ISODate),
                                   QString::fromStdString(p->out_dir)));
    offer_resume();
    emit completeChanged();
  });
}

void RunPage::initializePage() {
  if (out_->text().isEmpty()) {
    const QString path = wizard_->scene_path();
    if (!path.isEmpty()) {
      const QFileInfo fi(path);
      out_->setText(fi.absoluteDir().filePath(QStringLiteral("out/") + fi.completeBaseName()));
    } else {
      out_->setText(QDir::home().filePath(QStringLiteral("impactwall-runs/design")));
    }
  }
  const Scene& s = wizard_->form().scene();
  FeMesh mesh;
  try {
    // As on the wall page: very fine meshes are not drawn before the run.
    if (s.bodies[0].geometry.element_count <= 50000) mesh = mesh_scene_body(s);
  } catch (const std::exception&) {
  }
  for (SceneView* v : {view_, closeup_}) {
    v->set_scene(s);
    v->set_mesh(mesh);
  }
  closeup_->set_view_box(wall_box(mesh, 0.4));
}

bool RunPage::isComplete() const {
  const auto p = wizard_->runner().products();
  return !wizard_->runner().running() && p && p->error.empty();
}

void RunPage::start() {
  SceneForm& form = wizard_->form();
  if (wizard_->runner().running()) return;
  if (!form.valid()) {
    status_->setText(tr("The scene is not valid: ") + QString::fromStdString(form.error()));
    return;
  }
  const std::string out = out_->text().trimmed().toStdString();
  std::error_code ec;
  std::filesystem::create_directories(out, ec);
  if (out.empty() || ec) {
    status_->setText(tr("Cannot create the results folder %1").arg(out_->text()));
    return;
  }
  // The run reads the scene from a file, as `impactwall design` does; the file stays beside
  // the results.
  const std::string scene_path = (std::filesystem::path(out) / "scene.toml").string();
  {
    std::ofstream f(scene_path, std::ios::binary | std::ios::trunc);
    f << form.toml();
    if (!f) {
      status_->setText(tr("Cannot write %1").arg(QString::fromStdString(scene_path)));
      return;
    }
  }
  for (SceneView* v : {view_, closeup_}) {
    v->set_field(Eigen::VectorXd(), QString());
    v->set_discs({});
  }
  bar_->setValue(0);
  log_->appendPlainText(tr("%1  run %2 -> %3")
                            .arg(QDateTime::currentDateTime().toString(Qt::ISODate),
                                 QString::fromStdString(scene_path), out_->text()));
  log_->appendPlainText(tr("          same as: impactwall design %1 -o %2")
                            .arg(QString::fromStdString(scene_path), out_->text()));
  wizard_->runner().start(scene_path, out);
  status_->setText(tr("Starting: packing the rocks, meshing the wall, static start..."));
  lock_for_run();
}

void RunPage::lock_for_run() {
  start_->setEnabled(false);
  cancel_->setEnabled(true);
  resume_->setEnabled(false);
  out_->setEnabled(false);
  emit completeChanged();
  if (QAbstractButton* b = wizard_->button(QWizard::BackButton)) b->setEnabled(false);
}

void RunPage::cancel() {
  if (!wizard_->runner().running()) return;
  wizard_->runner().cancel();
  cancel_->setEnabled(false);
  status_->setText(tr("Stopping at the next step; the results so far are being written..."));
}

void RunPage::offer_resume() {
  const std::string out = out_->text().trimmed().toStdString();
  std::error_code ec;
  resume_->setEnabled(!wizard_->runner().running() && !out.empty() &&
                      std::filesystem::exists(std::filesystem::path(out) / kCheckpointFile, ec));
}

void RunPage::resume() {
  if (wizard_->runner().running()) return;
  const std::string out = out_->text().trimmed().toStdString();
  std::error_code ec;
  if (out.empty() || !std::filesystem::exists(std::filesystem::path(out) / kCheckpointFile, ec)) {
    status_->setText(tr("%1 holds no checkpoint of a stopped run to continue.").arg(out_->text()));
    resume_->setEnabled(false);
    return;
  }
  const std::string scene_path = (std::filesystem::path(out) / "scene.toml").string();
  log_->appendPlainText(tr("%1  continue %2 from %3")
                            .arg(QDateTime::currentDateTime().toString(Qt::ISODate),
                                 QString::fromStdString(out),
                                 QString::fromStdString(kCheckpointFile)));
  log_->appendPlainText(tr("          same as: impactwall design --resume %1").arg(out_->text()));
  wizard_->runner().start(scene_path, out, true);
  status_->setText(tr("Continuing from the checkpoint..."));
  lock_for_run();
}

void RunPage::on_finished() {
  start_->setEnabled(true);
  cancel_->setEnabled(false);
  out_->setEnabled(true);
  offer_resume();
  const auto p = wizard_->runner().products();
  if (!p) return;
  if (!p->error.empty()) {
    status_->setText(tr("The run failed: ") + QString::fromStdString(p->error));
    log_->appendPlainText(tr("          failed: ") + QString::fromStdString(p->error));
  } else {
    const RunOutcome& o = p->outcome;
    const double reached = o.coupled ? o.coupled->time_reached : 0.0;
    if (o.cancelled) {
      status_->setText(o.checkpoint_path.empty()
                           ? tr("Stopped at t = %1 s; results so far in %2.")
                                 .arg(reached, 0, 'f', 4)
                                 .arg(QString::fromStdString(p->out_dir))
                           : tr("Stopped at t = %1 s; results so far in %2, with a checkpoint: "
                                "Continue run goes on to the end.")
                                 .arg(reached, 0, 'f', 4)
                                 .arg(QString::fromStdString(p->out_dir)));
      bar_->setValue(static_cast<int>(std::lround(1000.0 * reached / p->scene.transient.duration)));
    } else {
      status_->setText(tr("Finished in %1 s; results in %2.")
                           .arg(p->wall_time_s, 0, 'f', 1)
                           .arg(QString::fromStdString(p->out_dir)));
      bar_->setValue(1000);
    }
    log_->appendPlainText(tr("          %1: %2, %3")
                              .arg(o.cancelled ? tr("stopped") : tr("finished"),
                                   QString::fromStdString(o.results_path),
                                   QString::fromStdString(o.summary_path)));
    if (o.coupled) {
      const CoupledRunResult& c = *o.coupled;
      log_->appendPlainText(tr("          rocks: %1 retained, %2 passed; coupled energy ledger "
                               "error %3 %")
                                .arg(c.retained)
                                .arg(c.passed)
                                .arg(100.0 * c.max_relative_energy_error, 0, 'g', 3));
      for (const std::string& w : c.warnings)
        log_->appendPlainText(tr("          warning: ") + QString::fromStdString(w));
    }
    if (p->design)
      log_->appendPlainText(tr("          design %1: %2 (governing: %3)")
                                .arg(QString::fromStdString(p->design->code_name),
                                     p->design->pass ? tr("PASS") : tr("FAIL"),
                                     QString::fromStdString(p->design->governing)));
    if (!p->design_error.empty())
      log_->appendPlainText(tr("          design checks not made: ") +
                            QString::fromStdString(p->design_error));
  }
  emit completeChanged();
}

// ---------------------------------------------------------------------------------- results

ResultsPage::ResultsPage(DesignWizard* w) : wizard_(w) {
  setTitle(tr("Results"));
  setSubTitle(tr("The wall coloured by nodal von Mises stress at each snapshot, the stress "
                 "histories at the probes and critical nodes, and the design checks."));
  auto* layout = new QVBoxLayout(this);
  verdict_ = new QLabel(this);
  verdict_->setObjectName(QStringLiteral("results.verdict"));
  verdict_->setWordWrap(true);
  layout->addWidget(verdict_);
  auto* split = new QHBoxLayout;
  view_ = new SceneView(this);
  view_->setObjectName(QStringLiteral("results.view"));
  split->addWidget(view_, 3);
  closeup_ = new SceneView(this);
  closeup_->setObjectName(QStringLiteral("results.closeup"));
  split->addWidget(closeup_, 2);
  plot_ = new PlotWidget(this);
  plot_->setObjectName(QStringLiteral("results.plot"));
  plot_->set_labels(tr("t [s]"), tr("von Mises [MPa]"));
  split->addWidget(plot_, 3);
  layout->addLayout(split, 3);
  auto* row = new QHBoxLayout;
  slider_ = new QSlider(Qt::Horizontal, this);
  slider_->setObjectName(QStringLiteral("results.time"));
  time_ = new QLabel(this);
  row->addWidget(new QLabel(tr("Snapshot"), this));
  row->addWidget(slider_, 1);
  row->addWidget(time_);
  layout->addLayout(row);
  checks_ = new QTableWidget(0, 7, this);
  checks_->setObjectName(QStringLiteral("results.checks"));
  checks_->setHorizontalHeaderLabels({tr("check"), tr("result"), tr("demand"), tr("capacity"),
                                      tr("unit"), tr("utilization"), tr("clause")});
  checks_->horizontalHeader()->setSectionResizeMode(QHeaderView::ResizeToContents);
  checks_->horizontalHeader()->setStretchLastSection(true);
  checks_->verticalHeader()->hide();
  checks_->setEditTriggers(QAbstractItemView::NoEditTriggers);
  layout->addWidget(checks_, 2);
  connect(slider_, &QSlider::valueChanged, this, &ResultsPage::show_snapshot);
}

void ResultsPage::initializePage() {
  const auto p = wizard_->runner().products();
  checks_->setRowCount(0);
  plot_->clear();
  if (!p || !p->outcome.coupled) {
    verdict_->setText(tr("No results: run the design first."));
    slider_->setRange(0, 0);
    return;
  }
  const CoupledRunResult& c = *p->outcome.coupled;
  for (SceneView* v : {view_, closeup_}) {
    v->set_scene(p->scene);
    v->set_mesh(p->outcome.mesh);
  }
  closeup_->set_view_box(wall_box(p->outcome.mesh, 0.4));
  vm_max_ = 0.0;
  for (const CoupledSnapshot& s : c.snapshots)
    if (s.von_mises.size() > 0) vm_max_ = std::max(vm_max_, s.von_mises.maxCoeff());
  auto mpa = [](const std::vector<double>& v) {
    std::vector<double> out(v.size());
    for (std::size_t i = 0; i < v.size(); ++i) out[i] = v[i] / 1e6;
    return out;
  };
  for (const ProbeHistory& h : c.fe.probes)
    plot_->add_series(QString::fromStdString(h.name), h.t, mpa(h.von_mises));
  for (std::size_t k = 0; k < c.critical.size(); ++k)
    plot_->add_series(tr("critical %1 (node %2)").arg(k + 1).arg(c.critical[k].node), c.critical[k].t,
                      mpa(c.critical[k].von_mises));

  QString verdict;
  if (p->design) {
    const DesignOutcome& d = *p->design;
    verdict = tr("<b>%1: %2</b> (governing: %3, utilization %4)")
                  .arg(QString::fromStdString(d.code_name), d.pass ? tr("PASS") : tr("FAIL"),
                       QString::fromStdString(d.governing))
                  .arg(d.governing_utilization, 0, 'g', 3);
    checks_->setRowCount(static_cast<int>(d.checks.size()));
    for (std::size_t i = 0; i < d.checks.size(); ++i) {
      const standards::Check& ch = d.checks[i];
      const int r = static_cast<int>(i);
      auto set = [&](int col, const QString& text) { checks_->setItem(r, col, new QTableWidgetItem(text)); };
      set(0, QString::fromStdString(ch.name));
      set(1, ch.pass ? tr("ok") : tr("FAIL"));
      set(2, QString::number(ch.demand, 'g', 4));
      set(3, QString::number(ch.capacity, 'g', 4));
      set(4, QString::fromStdString(ch.unit));
      set(5, QString::number(ch.utilization, 'g', 3));
      set(6, QString::fromStdString(ch.clause) + (ch.unconfirmed ? tr(" [unconfirmed default]") : QString()));
      checks_->item(r, 1)->setForeground(ch.pass ? QColor(27, 94, 32) : QColor(183, 28, 28));
    }
  } else {
    verdict = tr("No design checks: ") + QString::fromStdString(p->design_error);
  }
  if (p->opened) {
    verdict += tr("<br>Opened from %1 (run on %2 by %3; the checks recomputed from its files).")
                   .arg(QString::fromStdString(p->out_dir).toHtmlEscaped(),
                        QString::fromStdString(p->created),
                        QString::fromStdString(p->program_version).toHtmlEscaped());
    if (p->design && ((p->design->pass ? "pass" : "fail") != p->stored_verdict ||
                      p->design->governing != p->stored_governing))
      verdict += tr("<br>summary.json has %1 (governing %2): this program's checks differ from "
                    "those of the run's.")
                     .arg(QString::fromStdString(p->stored_verdict).toUpper(),
                          QString::fromStdString(p->stored_governing));
  }
  if (p->outcome.cancelled)
    verdict += tr("<br>Partial run: stopped at t = %1 s of %2 s; every figure covers that time only.")
                   .arg(c.time_reached, 0, 'f', 4)
                   .arg(p->scene.transient.duration);
  verdict_->setText(verdict);
  const int n = static_cast<int>(c.snapshots.size());
  slider_->setRange(0, std::max(0, n - 1));
  slider_->setValue(std::max(0, n - 1));
  show_snapshot(slider_->value());
}

void ResultsPage::show_snapshot(int index) {
  const auto p = wizard_->runner().products();
  if (!p || !p->outcome.coupled) return;
  const auto& snaps = p->outcome.coupled->snapshots;
  if (index < 0 || index >= static_cast<int>(snaps.size())) return;
  const CoupledSnapshot& s = snaps[static_cast<std::size_t>(index)];
  for (SceneView* v : {view_, closeup_}) {
    v->set_discs({s.x, s.y, s.radius});
    v->set_field(s.von_mises, tr("von Mises"), vm_max_);
  }
  view_->set_caption(tr("t = %1 s").arg(s.t, 0, 'f', 3));
  closeup_->set_caption(tr("the wall"));
  time_->setText(tr("t = %1 s").arg(s.t, 0, 'f', 3));
  plot_->set_marker(s.t);
}

// ----------------------------------------------------------------------------------- report

ReportPage::ReportPage(DesignWizard* w) : wizard_(w) {
  setTitle(tr("Report"));
  setSubTitle(tr("The PDF design report of this run (the same report impactwall design writes)."));
  auto* layout = new QVBoxLayout(this);
  auto* row = new QHBoxLayout;
  row->addWidget(new QLabel(tr("PDF file"), this));
  path_ = new QLineEdit(this);
  path_->setObjectName(QStringLiteral("report.path"));
  row->addWidget(path_, 1);
  layout->addLayout(row);
  validation_ = new QCheckBox(
      tr("Include the validation appendix (runs the quick validation suite first, which takes a "
         "while)"),
      this);
  validation_->setObjectName(QStringLiteral("report.validation"));
  layout->addWidget(validation_);
  auto* buttons = new QHBoxLayout;
  export_ = new QPushButton(tr("Export PDF"), this);
  export_->setObjectName(QStringLiteral("report.export"));
  open_ = new QPushButton(tr("Open results folder"), this);
  open_->setObjectName(QStringLiteral("report.open"));
  buttons->addWidget(export_);
  buttons->addWidget(open_);
  buttons->addStretch();
  layout->addLayout(buttons);
  status_ = new QLabel(this);
  status_->setObjectName(QStringLiteral("report.status"));
  status_->setWordWrap(true);
  layout->addWidget(status_);
  files_ = new QLabel(this);
  files_->setObjectName(QStringLiteral("report.files"));
  files_->setTextInteractionFlags(Qt::TextSelectableByMouse);
  layout->addWidget(files_);
  layout->addStretch();
  connect(export_, &QPushButton::clicked, this, &ReportPage::export_pdf);
  connect(open_, &QPushButton::clicked, this, [this]() {
    const auto p = wizard_->runner().products();
    if (p) QDesktopServices::openUrl(QUrl::fromLocalFile(QString::fromStdString(p->out_dir)));
  });
  connect(this, &ReportPage::exported, this, [this](bool ok, const QString& message) {
    exporting_ = false;
    export_->setEnabled(true);
    status_->setText(message);
    status_->setStyleSheet(ok ? QString() : QStringLiteral("color: #b71c1c;"));
    list_files();
  });
}

void ReportPage::list_files() {
  const auto p = wizard_->runner().products();
  if (!p) {
    files_->clear();
    return;
  }
  QString text = tr("In %1:").arg(QString::fromStdString(p->out_dir));
  const std::pair<const char*, QString> files[] = {
      {"scene.toml", tr("the scene run (impactwall design reads it as it is)")},
      {"results.h5", tr("mesh, snapshots, probe, section and energy series (docs/results-format.md)")},
      {"results.xdmf", tr("the wall for ParaView")},
      {"results_discs.xdmf", tr("the rocks for ParaView")},
      {"summary.json", tr("run figures, warnings and the design block")},
      {"probes.csv", tr("every probe history")},
      {"report.pdf", tr("the design report")}};
  for (const auto& [name, what] : files) {
    const QFileInfo fi(QDir(QString::fromStdString(p->out_dir)).filePath(QString::fromLatin1(name)));
    if (fi.exists())
      text += tr("<br>&nbsp;&nbsp;<b>%1</b> (%2 kB): %3").arg(QString::fromLatin1(name)).arg(fi.size() / 1024).arg(what);
  }
  files_->setText(text);
}

ReportPage::~ReportPage() {
  if (thread_.joinable()) thread_.join();
}

void ReportPage::initializePage() {
  const auto p = wizard_->runner().products();
  const bool ok = p && p->outcome.coupled && p->design;
  export_->setEnabled(ok && !exporting_);
  open_->setEnabled(p != nullptr);
  // The PDF goes into the results folder shown, unless the user chose another path for it.
  if (p && (path_->text().isEmpty() || path_dir_ != QString::fromStdString(p->out_dir))) {
    path_dir_ = QString::fromStdString(p->out_dir);
    path_->setText(QString::fromStdString((std::filesystem::path(p->out_dir) / "report.pdf").string()));
  }
  list_files();
  status_->setText(ok ? (p->outcome.cancelled ? tr("The run was stopped early: the report covers "
                                                   "the time it reached.")
                                              : QString())
                      : tr("No design results to report: run the design first."));
}

void ReportPage::export_pdf() {
  const auto p = wizard_->runner().products();
  if (!p || !p->outcome.coupled || !p->design || exporting_) return;
  if (thread_.joinable()) thread_.join();
  exporting_ = true;
  export_->setEnabled(false);
  status_->setText(validation_->isChecked() ? tr("Running the validation suite, then writing the PDF...")
                                            : tr("Writing the PDF..."));
  const std::string path = path_->text().trimmed().toStdString();
  const bool with_validation = validation_->isChecked();
  thread_ = std::thread([this, p, path, with_validation]() {
    bool ok = true;
    QString message;
    try {
      std::optional<ValidationReport> validation;
      if (with_validation) {
        ValidationOptions vo;
        vo.quick = true;
        vo.samples_dir = IW_SOURCE_SAMPLES;
        validation = run_validation(vo);
      }
      ReportInputs ri;
      ri.scene = &p->scene;
      ri.mesh = &p->outcome.mesh;
      ri.run = &*p->outcome.coupled;
      ri.design = &*p->design;
      ri.validation = validation ? &*validation : nullptr;
      const QString now =
          QDateTime::currentDateTimeUtc().toString(QStringLiteral("yyyy-MM-dd HH:mm 'UTC'"));
      ri.program_version = program_version();
      ri.date = now.toStdString();
      ri.results_dir = p->out_dir;
      if (p->opened) {
        // As `impactwall report` does: the run's program and date, and how it was rebuilt.
        ri.program_version = p->program_version;
        const QDateTime created = QDateTime::fromString(QString::fromStdString(p->created), Qt::ISODate);
        ri.date = created.isValid()
                      ? created.toUTC().toString(QStringLiteral("yyyy-MM-dd HH:mm 'UTC'")).toStdString()
                      : p->created;
        ri.rebuilt = "by " + program_version() + " (impactwall-gui) on " + now.toStdString() +
                     " from results.h5 and summary.json, without rerunning";
      }
      write_report_pdf(path, ri);
      message = tr("Written: %1").arg(QString::fromStdString(path));
    } catch (const std::exception& e) {
      ok = false;
      message = tr("The report could not be written: ") + QString::fromStdString(e.what());
    }
    QMetaObject::invokeMethod(this, [this, ok, message]() { emit exported(ok, message); },
                              Qt::QueuedConnection);
  });
}

}  // namespace iw::gui
