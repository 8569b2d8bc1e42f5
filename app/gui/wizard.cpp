// The wizard window and the form-page machinery (see wizard.h).
#include "app/gui/wizard.h"

#include "core/io/scene_writer.h"
#include "core/error.h"
#include "core/io/scene_loader.h"
#include "core/scene/scene_fields.h"

#include <QBoxLayout>
#include <QCloseEvent>
#include <QComboBox>
#include <QFileDialog>
#include <QFileInfo>
#include <QHeaderView>
#include <QLabel>
#include <QLineEdit>
#include <QMenu>
#include <QMessageBox>
#include <QPushButton>
#include <QTableWidget>
#include <QToolButton>

#include <filesystem>
#include <fstream>
#include <variant>

namespace iw::gui {

namespace {

const char* kErrorStyle = "border: 1px solid #c62828; background: #fff3f3;";

// What a key means, from the scene's field lists (core/scene/scene_fields.h): its meaning, unit,
// accepted values and default, as docs/scene-format.md gives them; empty for a key no list
// holds yet.
QString field_help(const std::string& key) {
  const std::string prefix = "design.";
  if (key.rfind(prefix, 0) != 0) return {};
  for (const auto& f : design_fields()) {
    if (key.substr(prefix.size()) != f.key) continue;
    QString text = QString::fromUtf8(f.help.data(), static_cast<qsizetype>(f.help.size()));
    if (!f.unit.empty())
      text += QStringLiteral(" [") +
              QString::fromUtf8(f.unit.data(), static_cast<qsizetype>(f.unit.size())) + "]";
    if (std::holds_alternative<double DesignSpec::*>(f.member)) {
      const FieldRange& r = f.range;
      text += QObject::tr("\nAllowed: %1%2, %3%4; default %5")
                  .arg(r.lo_open ? "(" : "[")
                  .arg(r.lo)
                  .arg(r.hi)
                  .arg(r.hi_open ? ")" : "]")
                  .arg(f.default_number);
      if (!f.default_note.empty())
        text += " (" + QString::fromUtf8(f.default_note.data(),
                                         static_cast<qsizetype>(f.default_note.size())) + ")";
    }
    return text;
  }
  return {};
}

std::string cell_text(QTableWidget* t, int r, int c) {
  const QTableWidgetItem* it = t->item(r, c);
  return it ? it->text().toStdString() : std::string();
}

}  // namespace

// ------------------------------------------------------------------------------- FormPage

FormPage::FormPage(DesignWizard* wizard, int id, const QString& title, const QString& subtitle)
    : wizard_(wizard), id_(id) {
  setTitle(title);
  setSubTitle(subtitle);
  connect(&form(), &SceneForm::validated, this, &FormPage::on_validated);
  connect(&form(), &SceneForm::base_changed, this, &FormPage::reload);
}

SceneForm& FormPage::form() const { return wizard_->form(); }

bool FormPage::isComplete() const { return !form().blocks(id_) && extra_complete(); }

void FormPage::add_error_label(QBoxLayout* layout) {
  error_ = new QLabel(this);
  error_->setObjectName(QStringLiteral("error"));
  error_->setWordWrap(true);
  error_->setStyleSheet(QStringLiteral("color: #b71c1c;"));
  error_->setTextInteractionFlags(Qt::TextSelectableByMouse);
  layout->addWidget(error_);
}

QLineEdit* FormPage::line(const std::string& key, Reader read, const QString& unit_hint) {
  auto* e = new QLineEdit(this);
  e->setObjectName(QString::fromStdString(key));
  const QString help = field_help(key);
  e->setToolTip(QString::fromStdString(key) +
                (unit_hint.isEmpty() ? QString() : QStringLiteral(" [") + unit_hint + "]") +
                (help.isEmpty() ? QString() : QStringLiteral("\n") + help) +
                tr("\nA number in SI units, or a value with a unit such as \"15 cm\"."));
  if (!unit_hint.isEmpty()) e->setPlaceholderText(unit_hint);
  form().own(key, id_);
  const bool quoted = key == "title";
  connect(e, &QLineEdit::textEdited, this, [this, key, e, quoted]() {
    if (loading_) return;
    const std::string text = e->text().toStdString();
    form().set_field(key, quoted ? toml_string(text) : toml_value_text(text));
  });
  bindings_.push_back({key, {e}, [this, e, read]() {
                         e->setText(QString::fromStdString(read(form().scene())));
                       }});
  bindings_.back().reload();
  return e;
}

std::pair<QLineEdit*, QLineEdit*> FormPage::pair(
    const std::string& key, std::function<Eigen::Vector2d(const Scene&)> read) {
  auto* a = new QLineEdit(this);
  auto* b = new QLineEdit(this);
  a->setObjectName(QString::fromStdString(key + "[0]"));
  b->setObjectName(QString::fromStdString(key + "[1]"));
  form().own(key, id_);
  auto send = [this, key, a, b]() {
    if (loading_) return;
    form().set_field(key, std::string("[")
                              .append(toml_value_text(a->text().toStdString()))
                              .append(", ")
                              .append(toml_value_text(b->text().toStdString()))
                              .append("]"));
  };
  connect(a, &QLineEdit::textEdited, this, send);
  connect(b, &QLineEdit::textEdited, this, send);
  bindings_.push_back({key, {a, b}, [this, a, b, read]() {
                         const Eigen::Vector2d v = read(form().scene());
                         a->setText(QString::fromStdString(display_number(v.x())));
                         b->setText(QString::fromStdString(display_number(v.y())));
                       }});
  bindings_.back().reload();
  return {a, b};
}

QComboBox* FormPage::choice(const std::string& key,
                            const std::vector<std::pair<QString, std::string>>& items, Reader read) {
  auto* c = new QComboBox(this);
  c->setObjectName(QString::fromStdString(key));
  if (const QString help = field_help(key); !help.isEmpty())
    c->setToolTip(QString::fromStdString(key) + QStringLiteral("\n") + help);
  for (const auto& [label, value] : items) c->addItem(label, QString::fromStdString(value));
  form().own(key, id_);
  connect(c, &QComboBox::currentIndexChanged, this, [this, key, c](int index) {
    if (loading_ || index < 0) return;
    form().set_field(key, c->itemData(index).toString().toStdString());
  });
  bindings_.push_back({key, {c}, [this, c, read]() {
                         const int i = c->findData(QString::fromStdString(read(form().scene())));
                         if (i >= 0) c->setCurrentIndex(i);
                       }});
  loading_ = true;
  bindings_.back().reload();
  loading_ = false;
  return c;
}

QWidget* FormPage::points(const std::string& key,
                          std::function<std::vector<Eigen::Vector2d>(const Scene&)> read,
                          QTableWidget** table_out, const QStringList& headers,
                          CellFormat format) {
  auto* box = new QWidget(this);
  auto* layout = new QVBoxLayout(box);
  layout->setContentsMargins(0, 0, 0, 0);
  auto* t = new QTableWidget(0, 2, box);
  t->setObjectName(QString::fromStdString(key));
  t->setHorizontalHeaderLabels(headers.size() == 2 ? headers : QStringList{tr("x [m]"), tr("y [m]")});
  t->horizontalHeader()->setSectionResizeMode(QHeaderView::Stretch);
  t->verticalHeader()->setDefaultSectionSize(22);
  layout->addWidget(t);
  auto* buttons = new QHBoxLayout;
  auto* add = new QPushButton(tr("Add point"), box);
  auto* remove = new QPushButton(tr("Remove point"), box);
  add->setObjectName(QString::fromStdString(key + ".add"));
  remove->setObjectName(QString::fromStdString(key + ".remove"));
  buttons->addWidget(add);
  buttons->addWidget(remove);
  buttons->addStretch();
  layout->addLayout(buttons);
  form().own(key, id_);
  auto send = [this, key, t, format]() {
    if (loading_) return;
    if (format) {
      std::vector<std::pair<std::string, std::string>> rows;
      for (int r = 0; r < t->rowCount(); ++r) rows.emplace_back(cell_text(t, r, 0), cell_text(t, r, 1));
      form().set_field(key, format(rows));
      return;
    }
    std::string v = "[";
    for (int r = 0; r < t->rowCount(); ++r)
      v.append(r ? ", " : "").append("[").append(toml_value_text(cell_text(t, r, 0))).append(", ")
          .append(toml_value_text(cell_text(t, r, 1))).append("]");
    form().set_field(key, v + "]");
  };
  connect(t, &QTableWidget::cellChanged, this, send);
  connect(add, &QPushButton::clicked, this, [this, t, send]() {
    const int at = t->currentRow() >= 0 ? t->currentRow() + 1 : t->rowCount();
    loading_ = true;
    t->insertRow(at);
    // A new point halfway to the next one (or a step beyond the last).
    auto num = [&](int r, int c) { return QString::fromStdString(cell_text(t, r, c)).toDouble(); };
    for (int c = 0; c < 2; ++c) {
      double v = 0.0;
      if (at > 0 && at + 1 < t->rowCount()) v = 0.5 * (num(at - 1, c) + num(at + 1, c));
      else if (at > 0) v = num(at - 1, c) + (c == 0 ? 1.0 : 0.0);
      t->setItem(at, c, new QTableWidgetItem(QString::fromStdString(display_number(v))));
    }
    loading_ = false;
    send();
  });
  connect(remove, &QPushButton::clicked, this, [this, t, send]() {
    if (t->rowCount() == 0) return;
    t->removeRow(t->currentRow() >= 0 ? t->currentRow() : t->rowCount() - 1);
    send();
  });
  bindings_.push_back({key, {t}, [this, t, read]() {
                         const auto pts = read(form().scene());
                         const bool was = loading_;
                         loading_ = true;
                         t->setRowCount(static_cast<int>(pts.size()));
                         for (int r = 0; r < t->rowCount(); ++r) {
                           const auto& p = pts[static_cast<std::size_t>(r)];
                           t->setItem(r, 0, new QTableWidgetItem(QString::fromStdString(display_number(p.x()))));
                           t->setItem(r, 1, new QTableWidgetItem(QString::fromStdString(display_number(p.y()))));
                         }
                         loading_ = was;
                       }});
  bindings_.back().reload();
  if (table_out) *table_out = t;
  return box;
}

QWidget* FormPage::with_typical(QLineEdit* edit, const std::vector<std::pair<QString, QString>>& values) {
  auto* box = new QWidget(this);
  auto* layout = new QHBoxLayout(box);
  layout->setContentsMargins(0, 0, 0, 0);
  layout->addWidget(edit, 1);
  auto* button = new QToolButton(box);
  button->setText(tr("typical"));
  button->setPopupMode(QToolButton::InstantPopup);
  button->setObjectName(edit->objectName() + ".typical");
  auto* menu = new QMenu(button);
  for (const auto& [value, why] : values) {
    QAction* a = menu->addAction(value + QStringLiteral("  ") + why);
    connect(a, &QAction::triggered, edit, [edit, value]() {
      edit->setText(value);
      emit edit->textEdited(value);
    });
  }
  button->setMenu(menu);
  layout->addWidget(button);
  return box;
}

void FormPage::reload_key(const std::string& key) {
  const bool was = loading_;
  loading_ = true;
  for (const Binding& b : bindings_)
    if (b.key == key) b.reload();
  loading_ = was;
}

void FormPage::on_validated() {
  for (const Binding& b : bindings_)
    for (QWidget* w : b.widgets) w->setStyleSheet(form().error_on(b.key) ? kErrorStyle : "");
  if (error_) {
    const int owner = form().error_page();
    const bool show = !form().valid() && (owner == id_ || owner < 0 || owner < id_);
    QString text;
    if (show) {
      text = QString::fromStdString(form().error());
      if (owner >= 0 && owner < id_) text = tr("On an earlier page: ") + text;
    }
    error_->setText(text);
  }
  refresh();
  emit completeChanged();
}

void FormPage::reload() {
  loading_ = true;
  for (const Binding& b : bindings_) b.reload();
  loading_ = false;
  on_validated();
}

// ---------------------------------------------------------------------------- DesignWizard

DesignWizard::DesignWizard(QWidget* parent)
    : QWizard(parent), form_(new SceneForm(this)), runner_(new RunController(this)) {
  setWindowTitle(tr("impactwall: rockfall impact wall design"));
  setWizardStyle(QWizard::ModernStyle);
  setOption(QWizard::HaveCustomButton1);
  setOption(QWizard::HaveCustomButton2);
  setOption(QWizard::HaveCustomButton3);
  setOption(QWizard::NoBackButtonOnStartPage);
  setOption(QWizard::NoCancelButtonOnLastPage);
  setButtonText(QWizard::CustomButton1, tr("Open scene..."));
  setButtonText(QWizard::CustomButton2, tr("Save scene..."));
  setButtonText(QWizard::CustomButton3, tr("Open results..."));
  button(QWizard::CustomButton3)->setToolTip(
      tr("Open a results folder written by impactwall design (or by a run here): its scene, "
         "results and report, without rerunning."));
  setButtonText(QWizard::CancelButton, tr("Close"));
  setButtonText(QWizard::FinishButton, tr("Finish"));
  confirm = [this](const QString& question) {
    return QMessageBox::question(this, tr("impactwall"), question) == QMessageBox::Yes;
  };
  warn = [this](const QString& title, const QString& text) {
    QMessageBox::warning(this, title, text);
  };
  setPage(kProjectPage, new ProjectPage(this));
  setPage(kSitePage, new SitePage(this));
  setPage(kRocksPage, new RocksPage(this));
  setPage(kWallPage, new WallPage(this));
  setPage(kAccuracyPage, new AccuracyPage(this));
  setPage(kRunPage, new RunPage(this));
  setPage(kResultsPage, new ResultsPage(this));
  setPage(kReportPage, new ReportPage(this));
  connect(this, &QWizard::customButtonClicked, this, [this](int which) {
    if (which == QWizard::CustomButton1) open_dialog();
    if (which == QWizard::CustomButton2) save_dialog();
    if (which == QWizard::CustomButton3) open_results_dialog();
  });
  connect(runner_, &RunController::opened, this, &DesignWizard::on_results_opened);
  connect(runner_, &RunController::open_failed, this, [this](const QString& message) {
    for (auto b : {QWizard::CustomButton1, QWizard::CustomButton3}) button(b)->setEnabled(true);
    warn(tr("Open results"), message);
    emit results_opened(false, message);
  });
  connect(form_, &SceneForm::validated, this,
          [this]() { button(QWizard::CustomButton2)->setEnabled(form_->valid()); });
  resize(1040, 760);
}

DesignWizard::~DesignWizard() {
  runner_->cancel();
  runner_->wait();
}

bool DesignWizard::open_scene(const QString& path, QString* error) {
  try {
    const Scene loaded = load_scene_file(path.toStdString());
    const std::string why = wizard_limits(loaded);
    if (!why.empty()) throw InputError(path.toStdString() + ": " + why);
    const std::string dir = std::filesystem::path(path.toStdString()).parent_path().string();
    form_->set_base(prepare_for_wizard(loaded), dir);
    scene_path_ = path;
    return true;
  } catch (const std::exception& e) {
    if (error) *error = QString::fromStdString(e.what());
    return false;
  }
}

bool DesignWizard::save_scene(const QString& path, QString* error) {
  auto fail = [error](const QString& m) {
    if (error) *error = m;
    return false;
  };
  if (!form_->valid()) return fail(tr("the scene is not valid: ") + QString::fromStdString(form_->error()));
  const std::string text = form_->toml();
  const std::string p = path.toStdString(), tmp = p + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out << text;
    if (!out) return fail(path + tr(": cannot write the file"));
  }
  std::error_code ec;
  std::filesystem::rename(tmp, p, ec);
  if (ec) return fail(path + ": " + QString::fromStdString(ec.message()));
  // The file must read back as the scene on screen.
  try {
    const std::vector<std::string> diff = scene_differences(load_scene_file(p), form_->scene());
    if (!diff.empty())
      return fail(path + tr(": the saved file reads back differently: ") + QString::fromStdString(diff.front()));
  } catch (const std::exception& e) {
    return fail(QString::fromStdString(e.what()));
  }
  form_->mark_saved();
  scene_path_ = path;
  return true;
}

void DesignWizard::open_dialog() {
  if (runner_->running()) return;
  const QString path = QFileDialog::getOpenFileName(this, tr("Open a scene"), scene_path_,
                                                    tr("Scenes (*.toml);;All files (*)"));
  if (path.isEmpty()) return;
  QString error;
  if (!open_scene(path, &error)) QMessageBox::warning(this, tr("Open scene"), error);
  else restart();
}

bool DesignWizard::open_results(const QString& dir, QString* error) {
  if (runner_->running()) {
    if (error)
      *error = runner_->opening() ? tr("a results folder is being opened")
                                  : tr("a design run is going: stop it first");
    return false;
  }
  results_dir_ = dir;
  for (auto b : {QWizard::CustomButton1, QWizard::CustomButton3}) button(b)->setEnabled(false);
  runner_->open(dir.toStdString());
  return true;
}

void DesignWizard::on_results_opened() {
  for (auto b : {QWizard::CustomButton1, QWizard::CustomButton3}) button(b)->setEnabled(true);
  const auto p = runner_->products();
  if (!p) return;
  // The form takes the run's scene when the wizard can edit it; the results are shown anyway.
  QString note;
  const std::string why = wizard_limits(p->scene);
  if (why.empty()) {
    const std::string base = std::filesystem::path(p->scene.source_path).parent_path().string();
    form_->set_base(prepare_for_wizard(p->scene), base.empty() ? p->out_dir : base);
    scene_path_ = QString::fromStdString(p->scene_path);
  } else {
    note = tr("The results are shown, but the input pages keep their scene: the run's scene "
              "cannot be edited here (%1).")
               .arg(QString::fromStdString(why));
  }
  if (auto* run = page_as<RunPage>(kRunPage)) run->out_dir()->setText(QString::fromStdString(p->out_dir));
  restart();
  setCurrentId(kResultsPage);
  if (!note.isEmpty()) warn(tr("Open results"), note);
  emit results_opened(true, note);
}

void DesignWizard::open_results_dialog() {
  if (runner_->running()) return;
  if (form_->modified() &&
      !confirm(tr("The scene has changes that are not saved. Replace it by the scene of a "
                  "results folder?")))
    return;
  const QString dir = QFileDialog::getExistingDirectory(
      this, tr("Open a results folder (results.h5 and summary.json)"),
      results_dir_.isEmpty() ? QFileInfo(scene_path_).absolutePath() : results_dir_);
  if (dir.isEmpty()) return;
  QString error;
  if (!open_results(dir, &error)) warn(tr("Open results"), error);
}

void DesignWizard::save_dialog() {
  const QString path = QFileDialog::getSaveFileName(
      this, tr("Save the scene"), scene_path_.isEmpty() ? QStringLiteral("scene.toml") : scene_path_,
      tr("Scenes (*.toml)"));
  if (path.isEmpty()) return;
  QString error;
  if (!save_scene(path, &error)) QMessageBox::warning(this, tr("Save scene"), error);
}

bool DesignWizard::may_close() {
  if (runner_->opening()) {
    runner_->wait();   // reading a folder: short, nothing to stop
  } else if (runner_->running()) {
    if (!confirm(tr("A design run is going. Stop it and close? What it has computed so far is "
                    "kept in its results folder.")))
      return false;
    runner_->cancel();
    runner_->wait();
  }
  if (form_->modified() &&
      !confirm(tr("The scene has changes that are not saved. Close without saving?")))
    return false;
  return true;
}

void DesignWizard::closeEvent(QCloseEvent* event) {
  if (may_close()) event->accept();
  else event->ignore();
}

void DesignWizard::reject() {
  if (may_close()) QWizard::reject();
}

void DesignWizard::accept() {
  if (may_close()) QWizard::accept();
}

}  // namespace iw::gui
