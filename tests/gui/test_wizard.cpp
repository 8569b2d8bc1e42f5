// The design wizard driven as a user would (QTest, offscreen): the scene writer reads back
// every sample, the loader's messages stop Next, a walk-through with the paper's impact-wall
// values saves a scene equal to samples/impact_wall.toml, and a run stopped midway leaves a
// valid partial results.h5 that the results and report pages show; the rocks page takes a
// volume and a grading curve, opens and saves them, and stops on a grading the loader refuses.
#include "workflows/design.h"
#include "core/io/scene_writer.h"
#include "app/gui/wizard.h"
#include "workflows/pipeline.h"
#include "core/io/scene_loader.h"
#include "core/scene/scene_fields.h"

#include <hdf5.h>

#include <QAbstractButton>
#include <QComboBox>
#include <QFile>
#include <QFileInfo>
#include <QJsonDocument>
#include <QJsonObject>
#include <QLabel>
#include <QLineEdit>
#include <QProgressBar>
#include <QPushButton>
#include <QRadioButton>
#include <QSignalSpy>
#include <QSlider>
#include <QTableWidget>
#include <QTemporaryDir>
#include <QTest>

#include <filesystem>

using iw::gui::DesignWizard;

namespace {

const std::string kSamples = std::string(IW_SOURCE_DIR) + "/samples";

/// Replaces the text of the line edit named `name` on `page` by typing `text`.
bool type(QWidget* page, const QString& name, const QString& text) {
  auto* e = page->findChild<QLineEdit*>(name);
  if (!e) {
    qWarning() << "no field" << name;
    return false;
  }
  e->setFocus();
  e->selectAll();
  QTest::keyClick(e, Qt::Key_Backspace);
  QTest::keyClicks(e, text);
  if (e->text() != text) {
    qWarning() << name << "reads" << e->text() << "after typing" << text;
    return false;
  }
  return true;
}

bool pick(QWidget* page, const QString& name, const QString& toml_value) {
  auto* c = page->findChild<QComboBox*>(name);
  if (!c) return false;
  const int i = c->findData(toml_value);
  if (i < 0) return false;
  c->setCurrentIndex(i);
  return true;
}

/// Sets the points table `name` to `pts`, adding and removing rows with its buttons.
bool set_points(QWidget* page, const QString& name, const std::vector<std::pair<double, double>>& pts) {
  auto* t = page->findChild<QTableWidget*>(name);
  auto* add = page->findChild<QPushButton*>(name + ".add");
  auto* remove = page->findChild<QPushButton*>(name + ".remove");
  if (!t || !add || !remove) return false;
  t->setCurrentCell(-1, -1);
  while (t->rowCount() > static_cast<int>(pts.size())) QTest::mouseClick(remove, Qt::LeftButton);
  while (t->rowCount() < static_cast<int>(pts.size())) QTest::mouseClick(add, Qt::LeftButton);
  for (int r = 0; r < t->rowCount(); ++r) {
    t->item(r, 0)->setText(QString::number(pts[static_cast<std::size_t>(r)].first));
    t->item(r, 1)->setText(QString::number(pts[static_cast<std::size_t>(r)].second));
  }
  return true;
}

QString page_error(DesignWizard& w) {
  auto* l = w.currentPage()->findChild<QLabel*>(QStringLiteral("error"));
  return l ? l->text() : QString();
}

/// Goes from the first page to the rocks page.
bool to_rocks(DesignWizard& w) {
  w.confirm = [](const QString&) { return true; };
  w.show();
  if (!QTest::qWaitForWindowExposed(&w)) return false;
  while (w.currentId() < int(iw::gui::kRocksPage))
    if (!w.button(QWizard::NextButton)->isEnabled()) return false;
    else QTest::mouseClick(w.button(QWizard::NextButton), Qt::LeftButton);
  return w.currentId() == int(iw::gui::kRocksPage);
}

/// The sample with `target_fraction = 0.3` and a three-point grading in place of its count
/// and radius range, written to `dir`.
QString volume_grading_scene(const QString& dir) {
  QFile in(QString::fromStdString(kSamples + "/impact_wall.toml"));
  if (!in.open(QIODevice::ReadOnly)) return {};
  QString text = QString::fromUtf8(in.readAll());
  text.replace("count = 138", "target_fraction = 0.3");
  text.replace("radius = [0.05, 0.15]",
               "grading = { radius = [0.06, 0.1, 0.15], passing = [0.0, 0.4, 1.0] }");
  const QString path = dir + "/volume_grading.toml";
  QFile out(path);
  if (!out.open(QIODevice::WriteOnly)) return {};
  out.write(text.toUtf8());
  return path;
}

bool next(DesignWizard& w) {
  QAbstractButton* b = w.button(QWizard::NextButton);
  if (!b->isEnabled()) {
    qWarning() << "Next is disabled on page" << w.currentId() << ":" << page_error(w);
    return false;
  }
  const int before = w.currentId();
  QTest::mouseClick(b, Qt::LeftButton);
  return w.currentId() == before + 1;
}

// Opens samples/impact_wall.toml, shortens its run to `duration` with `snapshots`, and goes on
// to the run page with the results folder `out`: the run page, or null (with a warning) when a
// step fails.
iw::gui::RunPage* sample_at_run_page(DesignWizard& w, const QString& duration,
                                     const QString& snapshots, const QString& out) {
  w.confirm = [](const QString&) { return true; };
  QString error;
  if (!w.open_scene(QString::fromStdString(kSamples + "/impact_wall.toml"), &error)) {
    qWarning() << "open:" << error;
    return nullptr;
  }
  w.show();
  if (!QTest::qWaitForWindowExposed(&w)) return nullptr;
  for (int k = 0; k < 4; ++k)
    if (!next(w)) return nullptr;
  QWidget* p = w.currentPage();
  if (!type(p, "analysis.transient.duration", duration) || !type(p, "output.snapshots", snapshots) ||
      !next(w))
    return nullptr;
  auto* run = w.page_as<iw::gui::RunPage>(iw::gui::kRunPage);
  run->out_dir()->setText(out);
  return run;
}

/// Reads a 1D or 2D float64 dataset; false when it is missing or unreadable.
bool read_h5(hid_t file, const std::string& path, std::vector<double>& out, hsize_t& rows) {
  if (H5Lexists(file, path.c_str(), H5P_DEFAULT) <= 0) return false;
  const hid_t ds = H5Dopen2(file, path.c_str(), H5P_DEFAULT);
  if (ds < 0) return false;
  const hid_t space = H5Dget_space(ds);
  hsize_t dims[2] = {0, 1};
  H5Sget_simple_extent_dims(space, dims, nullptr);
  rows = dims[0];
  out.resize(static_cast<std::size_t>(H5Sget_simple_extent_npoints(space)));
  const herr_t st = out.empty() ? 0 : H5Dread(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data());
  H5Sclose(space);
  H5Dclose(ds);
  return st >= 0;
}

QJsonObject read_json(const QString& path) {
  QFile f(path);
  if (!f.open(QIODevice::ReadOnly)) return {};
  return QJsonDocument::fromJson(f.readAll()).object();
}

/// Opens `dir` through the wizard's Open results action and waits for the outcome; the
/// message boxes go to `warnings`.
bool open_results(DesignWizard& w, const QString& dir, QStringList& warnings) {
  w.warn = [&warnings](const QString&, const QString& text) { warnings << text; };
  QSignalSpy done(&w, &DesignWizard::results_opened);
  QString error;
  if (!w.open_results(dir, &error)) {
    qWarning() << "open_results refused:" << error;
    return false;
  }
  if (!done.wait(60000)) return false;
  return done.at(0).at(0).toBool();
}

}  // namespace

class WizardTest : public QObject {
  Q_OBJECT

 private slots:
  void writer_reads_back_every_sample();
  void loader_messages_stop_next();
  void walk_through_with_the_paper_values();
  void stop_midway_keeps_valid_partial_results();
  void stop_then_continue_runs_to_the_end();
  void closing_during_a_run_asks_then_stops();
  void open_results_folder_shows_the_run();
  void volume_and_grading_walk_through();
  void open_scene_with_volume_and_grading();
  void bad_grading_shows_the_loader_message();
  void design_fields_explain_themselves();
};

void WizardTest::writer_reads_back_every_sample() {
  int n = 0;
  for (const auto& entry : std::filesystem::directory_iterator(kSamples)) {
    if (entry.path().extension() != ".toml") continue;
    const iw::Scene a = iw::load_scene_file(entry.path().string());
    const std::string text = iw::write_scene_toml(a, "round trip");
    const iw::Scene b = iw::load_scene_text(text, entry.path().string(), {}, kSamples);
    const std::vector<std::string> diff = iw::scene_differences(a, b);
    QVERIFY2(diff.empty(), (entry.path().filename().string() + ": " + (diff.empty() ? "" : diff[0])).c_str());
    ++n;
  }
  QVERIFY(n >= 4);
  // A scene with an accuracy preset comes back with the preset and without the keys it sets.
  {
    QFile in(QString::fromStdString(kSamples + "/impact_wall.toml"));
    QVERIFY(in.open(QIODevice::ReadOnly));
    std::string text;
    for (const QByteArray& line : in.readAll().split('\n'))
      if (!line.startsWith("dt = ") && !line.startsWith("safety = ")) text += line.toStdString() + "\n";
    const iw::Scene a = iw::load_scene_text(text, "preset.toml", {"accuracy=fine"}, kSamples);
    const std::string written = iw::write_scene_toml(a, "round trip");
    QVERIFY(written.find("accuracy = \"fine\"") != std::string::npos);
    QVERIFY(written.find("\nsafety = ") == std::string::npos);
    const iw::Scene b = iw::load_scene_text(written, "preset.toml", {}, kSamples);
    QCOMPARE(b.accuracy, std::string("fine"));
    const std::vector<std::string> diff = iw::scene_differences(a, b);
    QVERIFY2(diff.empty(), diff.empty() ? "" : diff[0].c_str());
    iw::Scene c = b;
    c.accuracy = "fast";
    QCOMPARE(iw::scene_differences(b, c).size(), std::size_t(1));
  }
  // The sleep rule and its thresholds come back (they are written only with the rule on).
  {
    const iw::Scene a = iw::load_scene_file(
        kSamples + "/pile.toml", {"dem.sleep=true", "dem.sleep_time=0.2", "dem.wake_speed=0.05"});
    const std::string written = iw::write_scene_toml(a, "round trip");
    QVERIFY(written.find("sleep = true") != std::string::npos);
    const iw::Scene b = iw::load_scene_text(written, "sleep.toml", {}, kSamples);
    QVERIFY(b.dem.sleep);
    const std::vector<std::string> diff = iw::scene_differences(a, b);
    QVERIFY2(diff.empty(), diff.empty() ? "" : diff[0].c_str());
    iw::Scene c = b;
    c.dem.sleep_time = 0.3;
    QCOMPARE(iw::scene_differences(b, c).size(), std::size_t(1));
  }
  // The comparison itself sees a change.
  iw::Scene a = iw::load_scene_file(kSamples + "/impact_wall.toml"), b = a;
  b.dem.sources[0].polygon[2].y() += 1e-9;
  QCOMPARE(iw::scene_differences(a, b).size(), std::size_t(1));
}

void WizardTest::loader_messages_stop_next() {
  DesignWizard w;
  w.confirm = [](const QString&) { return true; };
  w.show();
  QVERIFY(QTest::qWaitForWindowExposed(&w));
  QVERIFY(next(w));
  QVERIFY(next(w));
  QCOMPARE(w.currentId(), int(iw::gui::kRocksPage));
  QWidget* page = w.currentPage();
  QVERIFY(type(page, "dem.sources[0].count", "12.5"));
  QVERIFY2(!w.button(QWizard::NextButton)->isEnabled(), qPrintable(page_error(w)));
  QVERIFY2(page_error(w).startsWith("dem.sources[0].count: "), qPrintable(page_error(w)));
  QVERIFY(type(page, "dem.sources[0].count", "40"));
  QVERIFY(page_error(w).isEmpty());
  // Cross-field rule from the loader: r_min <= r_max.
  QVERIFY(type(page, "dem.sources[0].radius[0]", "0.5"));
  QVERIFY(!w.button(QWizard::NextButton)->isEnabled());
  QVERIFY2(page_error(w).contains("dem.sources[0].radius"), qPrintable(page_error(w)));
  QVERIFY(type(page, "dem.sources[0].radius[0]", "5 cm"));   // a unit string, as in the file
  QVERIFY2(w.button(QWizard::NextButton)->isEnabled(), qPrintable(page_error(w)));
  QCOMPARE(w.form().scene().dem.sources[0].r_min, 0.05);
}

void WizardTest::walk_through_with_the_paper_values() {
  QTemporaryDir tmp;
  DesignWizard w;
  w.confirm = [](const QString&) { return true; };
  w.show();
  QVERIFY(QTest::qWaitForWindowExposed(&w));

  // Project and code.
  QWidget* p = w.currentPage();
  QVERIFY(type(p, "title", "Impact wall, paper section 5.2"));
  QVERIFY(pick(p, "design.code", "\"uni11211-4\""));
  QVERIFY(pick(p, "design.code", "\"nbr11682\""));
  QVERIFY(pick(p, "design.risk_life", "\"high\""));
  QVERIFY(pick(p, "design.risk_property", "\"high\""));
  QVERIFY(type(p, "design.service_life", "50"));
  QVERIFY(next(w));

  // Site: the slope, the ground and the accumulation zone.
  p = w.currentPage();
  QVERIFY(set_points(p, "dem.boundaries[0].points", {{1.0, 8.0}, {1.0, 5.0}, {3.0, 2.5}, {5.0, 0.0}, {14.0, 0.0}}));
  QVERIFY(set_points(p, "dem.boundaries[0].points", {{1.0, 8.0}, {1.0, 5.0}, {5.0, 0.0}, {14.0, 0.0}}));
  QVERIFY(type(p, "dem.boundaries[0].e_n", "0.5"));
  QVERIFY(type(p, "dem.boundaries[0].e_t", "0.9"));
  QVERIFY(type(p, "dem.boundaries[0].mu", "0.8"));
  QVERIFY(type(p, "design.design_volume", "3.0"));
  QVERIFY(type(p, "design.storage_factor", "1.2"));
  QVERIFY(next(w));

  // Rocks.
  p = w.currentPage();
  QVERIFY(type(p, "dem.sources[0].count", "138"));
  QVERIFY(type(p, "dem.sources[0].radius[0]", "0.05"));
  QVERIFY(type(p, "dem.sources[0].radius[1]", "0.15"));
  QVERIFY(type(p, "dem.sources[0].seed", "3"));
  QVERIFY(type(p, "dem.materials[0].rho", "2600"));
  QVERIFY(type(p, "dem.materials[0].e_n", "0.5"));
  QVERIFY(type(p, "dem.materials[0].e_t", "0.9"));
  QVERIFY(type(p, "dem.materials[0].mu", "0.8"));
  QVERIFY(type(p, "coupling.e_n", "0.5"));
  QVERIFY(type(p, "coupling.e_t", "0.9"));
  QVERIFY(type(p, "coupling.mu", "0.8"));
  QVERIFY(set_points(p, "dem.sources[0].polygon",
                     {{2.0, 4.1}, {4.7, 0.75}, {5.8, 0.75}, {5.8, 5.5}, {2.0, 5.5}}));
  auto* rocks = w.page_as<iw::gui::RocksPage>(iw::gui::kRocksPage);
  rocks->pack_now();
  QCOMPARE(rocks->packed_count(), 138);
  QVERIFY(next(w));

  // Wall.
  p = w.currentPage();
  QVERIFY(type(p, "bodies[0].geometry.origin[0]", "7.0"));
  QVERIFY(type(p, "bodies[0].geometry.origin[1]", "0"));
  QVERIFY(type(p, "bodies[0].geometry.height", "1.0"));
  QVERIFY(type(p, "bodies[0].geometry.top_width", "0.3"));
  QVERIFY(type(p, "bodies[0].geometry.base_width", "0.5"));
  QVERIFY(pick(p, "bodies[0].geometry.vertical", "\"back\""));
  QVERIFY(pick(p, "design.concrete", "\"C30/37\""));
  QVERIFY(type(p, "materials[0].E", "30 GPa"));
  QVERIFY(type(p, "materials[0].nu", "0.2"));
  QVERIFY(type(p, "materials[0].rho", "2400"));
  QVERIFY(type(p, "design.gamma_c", "1.4"));
  QVERIFY(type(p, "design.base_friction", "0.6"));
  QVERIFY(type(p, "design.freeboard", "0.5"));
  QVERIFY(type(p, "bodies[0].geometry.element_count", "240"));
  QVERIFY(pick(p, "bodies[0].order", "1"));
  auto* wall = w.page_as<iw::gui::WallPage>(iw::gui::kWallPage);
  wall->mesh_now();
  QVERIFY2(std::abs(wall->meshed_elements() - 240) <= 24, qPrintable(QString::number(wall->meshed_elements())));
  QVERIFY(next(w));

  // Accuracy: a preset writes `accuracy` (its DT comes from the mesh); the sample's own step is
  // custom (DT = 4e-6 s, about the standard preset's 0.15 x the staggered limit).
  p = w.currentPage();
  QVERIFY(type(p, "analysis.transient.duration", "3.0"));
  QVERIFY(type(p, "output.snapshots", "[0.0, 0.25, 0.5, 1.0, 1.5, 3.0]"));
  auto* fine = p->findChild<QRadioButton*>("preset.fine");
  auto* standard = p->findChild<QRadioButton*>("preset.standard");
  auto* custom = p->findChild<QRadioButton*>("preset.custom");
  QVERIFY(fine && standard && custom);
  QTest::mouseClick(fine, Qt::LeftButton);
  QVERIFY2(w.form().valid(), w.form().error().c_str());
  QCOMPARE(w.form().scene().accuracy, std::string("fine"));
  QCOMPARE(w.form().scene().transient.dt, 0.0);
  QCOMPARE(w.form().scene().dem.safety, iw::find_accuracy_preset("fine")->dem_safety);
  QVERIFY(w.form().toml().find("accuracy = \"fine\"") != std::string::npos);
  QTest::mouseClick(standard, Qt::LeftButton);
  QCOMPARE(w.form().scene().accuracy, std::string("standard"));
  QVERIFY(standard->isChecked() && !custom->isChecked());
  // The calibration resolves each preset's DT on this scene and fills its estimated run time.
  auto* table = p->findChild<QTableWidget*>("accuracy.table");
  QTRY_VERIFY_WITH_TIMEOUT(table->item(1, 5) && table->item(1, 5)->text().contains("us"), 60000);
  QVERIFY(table->item(1, 1)->text().endsWith(" s") || table->item(1, 1)->text().endsWith(" min"));
  QTRY_VERIFY_WITH_TIMEOUT(!w.page_as<iw::gui::AccuracyPage>(iw::gui::kAccuracyPage)->calibrating(), 120000);
  // Custom starts from what standard resolved to, then takes the sample's values.
  QTest::mouseClick(custom, Qt::LeftButton);
  QVERIFY(custom->isChecked());
  QVERIFY(w.form().scene().accuracy.empty());
  QVERIFY(std::abs(w.form().scene().transient.dt / 4e-6 - 1.0) < 0.01);
  QVERIFY(type(p, "analysis.transient.dt", "4e-6"));
  QVERIFY(type(p, "dem.safety", "0.2"));
  QCOMPARE(w.form().scene().transient.dt, 4e-6);
  QVERIFY(next(w));
  QCOMPARE(w.currentId(), int(iw::gui::kRunPage));

  // The saved scene is the paper's.
  const QString saved = tmp.filePath("wall.toml");
  QString error;
  QVERIFY2(w.save_scene(saved, &error), qPrintable(error));
  const iw::Scene mine = iw::load_scene_file(saved.toStdString());
  const iw::Scene paper = iw::load_scene_file(kSamples + "/impact_wall.toml");
  const std::vector<std::string> diff = iw::scene_differences(mine, paper);
  std::string all;
  for (const auto& d : diff) all += d + "\n";
  QVERIFY2(diff.empty(), all.c_str());
  QVERIFY(!w.form().modified());
}

void WizardTest::stop_midway_keeps_valid_partial_results() {
  QTemporaryDir tmp;
  DesignWizard w;
  // A shorter run, with snapshots early enough to be written before the stop.
  const QString out = tmp.filePath("out");
  auto* run = sample_at_run_page(w, "0.4", "[0, 0.004, 0.008, 0.02, 0.4]", out);
  QVERIFY(run);
  QSignalSpy frames(&w.runner(), &iw::gui::RunController::frame);
  QTest::mouseClick(run->findChild<QPushButton*>("run.start"), Qt::LeftButton);
  QVERIFY(w.runner().running());
  QVERIFY(!w.button(QWizard::NextButton)->isEnabled());
  auto* bar = run->findChild<QProgressBar*>("run.progress");
  QTRY_VERIFY_WITH_TIMEOUT(bar->value() >= 80, 60000);   // 8 %: past the 0.02 s snapshot
  QTest::mouseClick(run->findChild<QPushButton*>("run.stop"), Qt::LeftButton);
  QTRY_VERIFY_WITH_TIMEOUT(!w.runner().running(), 30000);
  QVERIFY(frames.count() >= 1);   // the live view had something to show
  QVERIFY(!w.runner().live_frame().discs.x.empty());

  const auto products = w.runner().products();
  QVERIFY(products);
  QVERIFY2(products->error.empty(), products->error.c_str());
  QVERIFY(products->outcome.cancelled);
  const double reached = products->outcome.coupled->time_reached;
  QVERIFY2(reached > 0.02 && reached < 0.4, qPrintable(QString::number(reached)));

  // results.h5: valid, every snapshot readable, the last at the time reached.
  const std::string h5 = (out + "/results.h5").toStdString();
  const hid_t f = H5Fopen(h5.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  QVERIFY(f >= 0);
  std::vector<double> disc_time, times, v;
  hsize_t rows = 0, nodes = 0;
  QVERIFY(read_h5(f, "/disc_time", disc_time, rows));
  QVERIFY(read_h5(f, "/time", times, rows));
  QVERIFY(read_h5(f, "/mesh/nodes", v, nodes));
  QVERIFY(disc_time.size() >= 5);   // 0, 4 ms, 8 ms, 20 ms and the stop
  QVERIFY(times.size() == disc_time.size());
  QVERIFY(std::abs(disc_time.back() - reached) < 1e-9);
  for (std::size_t k = 0; k < disc_time.size(); ++k) {
    const std::string g = "/disc_snapshots/" + std::to_string(k);
    hsize_t m = 0, m2 = 0;
    QVERIFY(read_h5(f, g + "/position", v, m));
    QVERIFY(read_h5(f, g + "/radius", v, m2));
    QCOMPARE(m, m2);
    QVERIFY(m > 100);
    QVERIFY(read_h5(f, "/snapshots/" + std::to_string(k) + "/von_mises_nodal", v, m));
    QCOMPARE(m, nodes);
  }
  QVERIFY(read_h5(f, "/probes/bottom_right/t", v, rows));
  QVERIFY(!v.empty() && v.back() <= reached + 1e-12);
  H5Fclose(f);
  QFile summary(out + "/summary.json");
  QVERIFY(summary.open(QIODevice::ReadOnly));
  const QJsonObject j = QJsonDocument::fromJson(summary.readAll()).object();
  QVERIFY(j["run"].toObject()["cancelled"].toBool());
  QVERIFY(j.contains("design"));

  // Results page: the slider runs over the snapshots, the checks are listed.
  QVERIFY(w.button(QWizard::NextButton)->isEnabled());
  QVERIFY(next(w));
  auto* slider = w.currentPage()->findChild<QSlider*>("results.time");
  QCOMPARE(slider->maximum(), static_cast<int>(disc_time.size()) - 1);
  slider->setValue(0);
  auto* checks = w.currentPage()->findChild<QTableWidget*>("results.checks");
  QVERIFY(checks->rowCount() >= 3);
  QVERIFY(w.currentPage()->findChild<QLabel*>("results.verdict")->text().contains("Partial run"));

  // Report page: the PDF of the partial run.
  QVERIFY(next(w));
  auto* report = w.page_as<iw::gui::ReportPage>(iw::gui::kReportPage);
  QTest::mouseClick(report->findChild<QPushButton*>("report.export"), Qt::LeftButton);
  QTRY_VERIFY_WITH_TIMEOUT(!report->exporting(), 60000);
  QVERIFY2(QFile(out + "/report.pdf").size() > 10000,
           qPrintable(report->findChild<QLabel*>("report.status")->text()));

  // The stopped run's folder opens in another wizard, marked partial.
  DesignWizard w2;
  w2.show();
  QVERIFY(QTest::qWaitForWindowExposed(&w2));
  QStringList warnings;
  QVERIFY2(open_results(w2, out, warnings), qPrintable(warnings.join("; ")));
  QCOMPARE(w2.currentId(), int(iw::gui::kResultsPage));
  QVERIFY(w2.runner().products()->outcome.cancelled);
  QVERIFY(std::abs(w2.runner().products()->outcome.coupled->time_reached - reached) < 1e-9);
  QCOMPARE(w2.currentPage()->findChild<QSlider*>("results.time")->maximum(),
           static_cast<int>(disc_time.size()) - 1);
  QVERIFY(w2.currentPage()->findChild<QLabel*>("results.verdict")->text().contains("Partial run"));
}

void WizardTest::stop_then_continue_runs_to_the_end() {
  QTemporaryDir tmp;
  DesignWizard w;
  const QString out = tmp.filePath("out");
  auto* run = sample_at_run_page(w, "0.3", "[0, 0.004, 0.1, 0.3]", out);
  QVERIFY(run);
  auto* resume = run->findChild<QPushButton*>("run.continue");
  QVERIFY(!resume->isEnabled());   // nothing stopped in that folder yet
  QTest::mouseClick(run->findChild<QPushButton*>("run.start"), Qt::LeftButton);
  QVERIFY(w.runner().running());
  QVERIFY(!resume->isEnabled());
  auto* bar = run->findChild<QProgressBar*>("run.progress");
  QTRY_VERIFY_WITH_TIMEOUT(bar->value() >= 50, 60000);
  QTest::mouseClick(run->findChild<QPushButton*>("run.stop"), Qt::LeftButton);
  QTRY_VERIFY_WITH_TIMEOUT(!w.runner().running(), 30000);
  const auto stopped = w.runner().products();
  QVERIFY(stopped);
  QVERIFY2(stopped->error.empty(), stopped->error.c_str());
  QVERIFY(stopped->outcome.cancelled);
  const double reached = stopped->outcome.coupled->time_reached;
  QVERIFY2(reached > 0.0 && reached < 0.3, qPrintable(QString::number(reached)));
  // The stop left a checkpoint, and Continue is offered.
  const std::string checkpoint = (out + "/checkpoint.iwck").toStdString();
  QVERIFY(std::filesystem::exists(checkpoint));
  QVERIFY(resume->isEnabled());
  QVERIFY(run->findChild<QLabel*>("run.status")->text().contains("Continue"));

  QTest::mouseClick(resume, Qt::LeftButton);
  QVERIFY(w.runner().running());
  QTRY_VERIFY_WITH_TIMEOUT(!w.runner().running(), 120000);
  const auto done = w.runner().products();
  QVERIFY(done);
  QVERIFY2(done->error.empty(), done->error.c_str());
  QVERIFY(!done->outcome.cancelled);
  QVERIFY(std::abs(done->outcome.coupled->time_reached - 0.3) < 1e-9);
  QVERIFY(!std::filesystem::exists(checkpoint));   // used up
  QVERIFY(!resume->isEnabled());
  QFile resumed_file(out + "/summary.json");
  QVERIFY(resumed_file.open(QIODevice::ReadOnly));
  const QJsonObject resumed = QJsonDocument::fromJson(resumed_file.readAll()).object();
  QVERIFY(std::abs(resumed["run"].toObject()["resumed_from_s"].toDouble() - reached) < 1e-9);
  QVERIFY(!resumed["run"].toObject()["cancelled"].toBool());

  // The same scene run straight through: the continued run is the same run, bit for bit.
  iw::RunOptions options;
  options.out_dir = tmp.filePath("straight").toStdString();
  (void)iw::run_scene(iw::load_scene_file((out + "/scene.toml").toStdString()), options);
  QFile straight_file(tmp.filePath("straight/summary.json"));
  QVERIFY(straight_file.open(QIODevice::ReadOnly));
  const QJsonObject straight = QJsonDocument::fromJson(straight_file.readAll()).object();
  for (const char* key : {"probes", "critical_nodes", "discs", "sections", "energy"}) {
    QVERIFY2(straight.contains(key), key);
    QVERIFY2(resumed[key] == straight[key], key);
  }
}

void WizardTest::closing_during_a_run_asks_then_stops() {
  QTemporaryDir tmp;
  auto w = std::make_unique<DesignWizard>();
  QString error;
  QVERIFY(w->open_scene(QString::fromStdString(kSamples + "/impact_wall.toml"), &error));
  w->show();
  QVERIFY(QTest::qWaitForWindowExposed(w.get()));
  for (int k = 0; k < 5; ++k) QVERIFY(next(*w));
  auto* run = w->page_as<iw::gui::RunPage>(iw::gui::kRunPage);
  run->out_dir()->setText(tmp.filePath("out"));
  run->start();
  QVERIFY(w->runner().running());
  QStringList asked;
  w->confirm = [&asked](const QString& q) {
    asked << q;
    return false;
  };
  QVERIFY(!w->close());   // the user said no: still open, still running
  QCOMPARE(asked.size(), 1);
  QVERIFY(w->runner().running());
  w->confirm = [&asked](const QString& q) {
    asked << q;
    return true;
  };
  QVERIFY(w->close());
  QVERIFY(!w->runner().running());
  QVERIFY(std::filesystem::exists((tmp.filePath("out") + "/summary.json").toStdString()));
}

void WizardTest::open_results_folder_shows_the_run() {
  // A results folder as `impactwall design` writes it: the sample's first 50 ms.
  QTemporaryDir tmp;
  const QString out = tmp.filePath("design");
  const std::string sample = kSamples + "/impact_wall.toml";
  const std::vector<std::string> overrides = {"analysis.transient.duration=0.05",
                                              "output.snapshots=[0, 0.01, 0.02, 0.05]"};
  const iw::Scene scene = iw::load_scene_file(sample, overrides);
  iw::RunOptions options;
  options.out_dir = out.toStdString();
  const iw::RunOutcome run = iw::run_scene(scene, options);
  QVERIFY(run.coupled);
  const iw::DesignOutcome d = iw::evaluate_design(scene, run.mesh, *run.coupled);
  iw::add_design_to_summary(run.summary_path, d);
  const QJsonObject summary = read_json(out + "/summary.json");
  const QString stored_verdict = summary["design"].toObject()["verdict"].toString();
  QVERIFY2(stored_verdict == "pass" || stored_verdict == "fail", qPrintable(stored_verdict));
  hsize_t snapshots = 0;
  {
    const hid_t f = H5Fopen((out + "/results.h5").toStdString().c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    QVERIFY(f >= 0);
    std::vector<double> t;
    QVERIFY(read_h5(f, "/disc_time", t, snapshots));
    H5Fclose(f);
  }
  QVERIFY(snapshots >= 4);

  DesignWizard w;
  w.confirm = [](const QString&) { return true; };
  w.show();
  QVERIFY(QTest::qWaitForWindowExposed(&w));
  QStringList warnings;
  QVERIFY2(open_results(w, out, warnings), qPrintable(warnings.join("; ")));
  QVERIFY2(warnings.isEmpty(), qPrintable(warnings.join("; ")));

  // The form holds the run's scene; the results page shows the run.
  QCOMPARE(w.form().scene().transient.duration, 0.05);
  QCOMPARE(w.form().scene().title, scene.title);
  QCOMPARE(w.currentId(), int(iw::gui::kResultsPage));
  QWidget* page = w.currentPage();
  auto* slider = page->findChild<QSlider*>("results.time");
  QCOMPARE(slider->maximum() + 1, static_cast<int>(snapshots));
  slider->setValue(1);
  const QString verdict = page->findChild<QLabel*>("results.verdict")->text();
  QVERIFY2(verdict.contains(stored_verdict == "pass" ? "PASS" : "FAIL"), qPrintable(verdict));
  QVERIFY2(!verdict.contains("differ") && !verdict.contains("Partial"), qPrintable(verdict));
  QCOMPARE(page->findChild<QTableWidget*>("results.checks")->rowCount(), static_cast<int>(d.checks.size()));

  // The report page exports the PDF again, into the folder.
  QVERIFY(next(w));
  auto* report = w.page_as<iw::gui::ReportPage>(iw::gui::kReportPage);
  auto* path = report->findChild<QLineEdit*>("report.path");
  QCOMPARE(QFileInfo(path->text()).absoluteFilePath(), QFileInfo(out + "/report.pdf").absoluteFilePath());
  QTest::mouseClick(report->findChild<QPushButton*>("report.export"), Qt::LeftButton);
  QTRY_VERIFY_WITH_TIMEOUT(!report->exporting(), 60000);
  QVERIFY2(QFile(out + "/report.pdf").size() > 10000,
           qPrintable(report->findChild<QLabel*>("report.status")->text()));

  // A damaged folder: results.h5 cut short. The loader's message, nothing else changes.
  const QString bad = tmp.filePath("damaged");
  std::filesystem::create_directories(bad.toStdString());
  for (const char* name : {"results.h5", "summary.json"})
    std::filesystem::copy_file((out + "/" + name).toStdString(), (bad + "/" + name).toStdString());
  std::filesystem::resize_file((bad + "/results.h5").toStdString(),
                               std::filesystem::file_size((bad + "/results.h5").toStdString()) / 3);
  const auto before = w.runner().products();
  w.back();
  const int page_before = w.currentId();
  warnings.clear();
  QVERIFY(!open_results(w, bad, warnings));
  QCOMPARE(warnings.size(), 1);
  QVERIFY2(warnings[0].contains("results.h5"), qPrintable(warnings[0]));
  QCOMPARE(w.runner().products(), before);
  QCOMPARE(w.currentId(), page_before);
  QVERIFY(w.button(QWizard::CustomButton3)->isEnabled());
  // summary.json missing: the reader's message too.
  std::filesystem::remove((bad + "/summary.json").toStdString());
  std::filesystem::copy_file((out + "/results.h5").toStdString(), (bad + "/results.h5").toStdString(),
                             std::filesystem::copy_options::overwrite_existing);
  warnings.clear();
  QVERIFY(!open_results(w, bad, warnings));
  QCOMPARE(warnings.size(), 1);
  QVERIFY2(warnings[0].contains("summary.json"), qPrintable(warnings[0]));
  // Still usable: the good folder opens again.
  warnings.clear();
  QVERIFY2(open_results(w, out, warnings), qPrintable(warnings.join("; ")));
  QCOMPARE(w.currentId(), int(iw::gui::kResultsPage));
}


void WizardTest::volume_and_grading_walk_through() {
  QTemporaryDir tmp;
  DesignWizard w;
  QVERIFY(to_rocks(w));
  QWidget* p = w.currentPage();
  auto* rocks = w.page_as<iw::gui::RocksPage>(iw::gui::kRocksPage);
  auto* count = p->findChild<QLineEdit*>("dem.sources[0].count");
  auto* fraction = p->findChild<QLineEdit*>("dem.sources[0].target_fraction");
  auto* grading = p->findChild<QTableWidget*>("dem.sources[0].grading");
  QVERIFY(count && fraction && grading);
  QVERIFY(count->isVisibleTo(p) && !fraction->isVisibleTo(p) && !grading->isVisibleTo(p));

  // A volume: the packed fraction of the zone.
  QVERIFY(pick(p, "rocks.amount", "volume"));
  QVERIFY(!count->isVisibleTo(p) && fraction->isVisibleTo(p));
  QVERIFY(type(p, "dem.sources[0].target_fraction", "0.4"));
  QCOMPARE(w.form().scene().dem.sources[0].target_fraction, 0.4);
  QCOMPARE(w.form().scene().dem.sources[0].count, 0);
  QVERIFY2(p->findChild<QLabel*>("rocks.volume")->text().contains("m3 per m"),
           qPrintable(p->findChild<QLabel*>("rocks.volume")->text()));

  // A grading curve, typed into its table.
  QVERIFY(pick(p, "rocks.sizes", "grading"));
  QVERIFY(grading->isVisibleTo(p));
  QVERIFY(set_points(p, "dem.sources[0].grading", {{0.06, 0.0}, {0.09, 0.3}, {0.12, 0.8}, {0.14, 1.0}}));
  QVERIFY2(w.form().valid(), w.form().error().c_str());
  const iw::RockSourceSpec& src = w.form().scene().dem.sources[0];
  QCOMPARE(src.grading_radius, (std::vector<double>{0.06, 0.09, 0.12, 0.14}));
  QCOMPARE(src.grading_passing, (std::vector<double>{0.0, 0.3, 0.8, 1.0}));
  QCOMPARE(p->findChild<iw::gui::PlotWidget*>("rocks.grading_curve")->series_count(), 1);
  rocks->pack_now();
  QVERIFY(rocks->packed_count() > 0);
  const QString info = p->findChild<QLabel*>("rocks.info")->text();
  QVERIFY2(info.contains(QString("Packed %1 blocks").arg(rocks->packed_count())) &&
               info.contains("Packed fraction"),
           qPrintable(info));
  QVERIFY2(w.button(QWizard::NextButton)->isEnabled(), qPrintable(page_error(w)));

  // Saved, read back with the loader, equal field by field.
  const QString path = tmp.path() + "/volume.toml";
  QString error;
  QVERIFY2(w.save_scene(path, &error), qPrintable(error));
  const iw::Scene back = iw::load_scene_file(path.toStdString());
  const std::vector<std::string> diff = iw::scene_differences(back, w.form().scene());
  QVERIFY2(diff.empty(), diff.empty() ? "" : diff.front().c_str());
  QCOMPARE(back.dem.sources[0].target_fraction, 0.4);
  QCOMPARE(back.dem.sources[0].count, 0);
  QCOMPARE(back.dem.sources[0].grading_radius, src.grading_radius);
  QCOMPARE(back.dem.sources[0].grading_passing, src.grading_passing);

  // Back to a count (what the packer produced) and the grading's range.
  const int packed = rocks->packed_count();
  QVERIFY(pick(p, "rocks.amount", "count"));
  QVERIFY(pick(p, "rocks.sizes", "uniform"));
  QVERIFY2(w.form().valid(), w.form().error().c_str());
  QCOMPARE(w.form().scene().dem.sources[0].count, packed);
  QCOMPARE(count->text(), QString::number(packed));
  QCOMPARE(w.form().scene().dem.sources[0].r_min, 0.06);
  QCOMPARE(w.form().scene().dem.sources[0].r_max, 0.14);
  QVERIFY(w.form().scene().dem.sources[0].grading_radius.empty());
}

void WizardTest::open_scene_with_volume_and_grading() {
  QTemporaryDir tmp;
  const QString path = volume_grading_scene(tmp.path());
  QVERIFY(!path.isEmpty());
  DesignWizard w;
  QString error;
  QVERIFY2(w.open_scene(path, &error), qPrintable(error));
  QVERIFY(to_rocks(w));
  QWidget* p = w.currentPage();
  QCOMPARE(p->findChild<QComboBox*>("rocks.amount")->currentData().toString(), QString("volume"));
  QCOMPARE(p->findChild<QComboBox*>("rocks.sizes")->currentData().toString(), QString("grading"));
  QCOMPARE(p->findChild<QLineEdit*>("dem.sources[0].target_fraction")->text(), QString("0.3"));
  QVERIFY(!p->findChild<QLineEdit*>("dem.sources[0].count")->isVisibleTo(p));
  auto* t = p->findChild<QTableWidget*>("dem.sources[0].grading");
  QVERIFY(t->isVisibleTo(p));
  QVERIFY(!p->findChild<QLineEdit*>("dem.sources[0].radius[0]")->isVisibleTo(p));
  QCOMPARE(t->rowCount(), 3);
  const QStringList radius = {"0.06", "0.1", "0.15"}, passing = {"0", "0.4", "1"};
  for (int r = 0; r < 3; ++r) {
    QCOMPARE(t->item(r, 0)->text(), radius[r]);
    QCOMPARE(t->item(r, 1)->text(), passing[r]);
  }
  QCOMPARE(p->findChild<iw::gui::PlotWidget*>("rocks.grading_curve")->series_count(), 1);
  auto* rocks = w.page_as<iw::gui::RocksPage>(iw::gui::kRocksPage);
  rocks->pack_now();
  QVERIFY(rocks->packed_count() > 0);
  QVERIFY(p->findChild<QLabel*>("rocks.volume")->text().contains("m3 per m"));
  // Saved unchanged: the file reads back as the scene it was opened from.
  QVERIFY2(w.save_scene(tmp.path() + "/again.toml", &error), qPrintable(error));
  const std::vector<std::string> diff = iw::scene_differences(
      iw::load_scene_file((tmp.path() + "/again.toml").toStdString()), iw::load_scene_file(path.toStdString()));
  QVERIFY2(diff.empty(), diff.empty() ? "" : diff.front().c_str());
}

void WizardTest::bad_grading_shows_the_loader_message() {
  QTemporaryDir tmp;
  const QString path = volume_grading_scene(tmp.path());
  DesignWizard w;
  QString error;
  QVERIFY2(w.open_scene(path, &error), qPrintable(error));
  QVERIFY(to_rocks(w));
  QWidget* p = w.currentPage();
  QVERIFY(w.button(QWizard::NextButton)->isEnabled());
  // Passing fractions that decrease: the loader's message, Next disabled.
  QVERIFY(set_points(p, "dem.sources[0].grading", {{0.06, 0.0}, {0.1, 0.6}, {0.15, 0.4}, {0.2, 1.0}}));
  QVERIFY(!w.button(QWizard::NextButton)->isEnabled());
  QVERIFY2(page_error(w).startsWith("dem.sources[0].grading.passing[2]: passing fractions must not decrease"),
           qPrintable(page_error(w)));
  QString expected;
  try {
    iw::load_scene_file(path.toStdString(), {"dem.sources[0].grading={ radius = [0.06, 0.1, 0.15, 0.2], "
                                             "passing = [0, 0.6, 0.4, 1] }"});
  } catch (const std::exception& e) {
    expected = QString::fromStdString(e.what());
  }
  QVERIFY2(expected.endsWith(page_error(w)), qPrintable(expected));
  // The last fraction not 1.
  QVERIFY(set_points(p, "dem.sources[0].grading", {{0.06, 0.0}, {0.1, 0.6}, {0.15, 0.9}}));
  QVERIFY(!w.button(QWizard::NextButton)->isEnabled());
  QVERIFY2(page_error(w).contains("the last passing fraction must be 1"), qPrintable(page_error(w)));
  QVERIFY(set_points(p, "dem.sources[0].grading", {{0.06, 0.0}, {0.1, 0.6}, {0.15, 1.0}}));
  QVERIFY2(w.button(QWizard::NextButton)->isEnabled(), qPrintable(page_error(w)));
  QVERIFY(page_error(w).isEmpty());
}

// The [design] fields' tooltips say what the scene's field list says (core/scene/scene_fields.h):
// meaning, unit, range and default, the same words docs/scene-format.md gives.
void WizardTest::design_fields_explain_themselves() {
  DesignWizard w;
  int seen = 0;
  for (const auto& f : iw::design_fields()) {
    const QString name =
        QStringLiteral("design.") + QString::fromUtf8(f.key.data(), qsizetype(f.key.size()));
    QWidget* field = w.findChild<QLineEdit*>(name);
    if (!field) field = w.findChild<QComboBox*>(name);
    if (!field) continue;   // not every key has a field in the wizard
    ++seen;
    const QString tip = field->toolTip();
    QVERIFY2(tip.contains(QString::fromUtf8(f.help.data(), qsizetype(f.help.size()))),
             qPrintable(name + ": " + tip));
    if (!f.unit.empty())
      QVERIFY2(tip.contains(QString::fromUtf8(f.unit.data(), qsizetype(f.unit.size()))),
               qPrintable(name + ": " + tip));
  }
  QVERIFY(seen >= 10);
  const QString tip = w.findChild<QLineEdit*>("design.gamma_c")->toolTip();
  QVERIFY2(tip.contains("[1, 3]") && tip.contains("default 1.4"), qPrintable(tip));
}

QTEST_MAIN(WizardTest)
#include "test_wizard.moc"
