// impactwall-gui --screenshots DIR SCENE: opens SCENE, goes through every page (a shortened
// run included) and writes each page as DIR/wizard-N-NAME.png (used by scripts/screenshots).
#include "app/gui/screenshots.h"

#include "app/gui/wizard.h"

#include <QAbstractButton>
#include <QCoreApplication>
#include <QComboBox>
#include <QDir>
#include <QMenu>
#include <QToolButton>
#include <QElapsedTimer>
#include <QLineEdit>
#include <QPushButton>
#include <QSlider>
#include <QTableWidget>

#include <cstdio>

namespace iw::gui {

namespace {

/// Processes events until `done` holds or `ms` have passed.
bool wait_for(const std::function<bool()>& done, int ms) {
  QElapsedTimer t;
  t.start();
  while (!done()) {
    if (t.elapsed() > ms) return false;
    QCoreApplication::processEvents(QEventLoop::AllEvents, 50);
  }
  return true;
}

void settle() { wait_for([] { return false; }, 400); }

void set_text(QWidget* page, const char* name, const QString& text) {
  if (auto* e = page->findChild<QLineEdit*>(QString::fromLatin1(name))) {
    e->setText(text);
    emit e->textEdited(text);
  }
}

}  // namespace

int write_screenshots(const QString& dir, const QString& scene_path) {
  QDir().mkpath(dir);
  DesignWizard w;
  w.confirm = [](const QString&) { return true; };
  QString error;
  if (!w.open_scene(scene_path, &error)) {
    std::fprintf(stderr, "screenshots: %s\n", qPrintable(error));
    return 2;
  }
  w.resize(1100, 800);
  w.show();
  settle();
  int n = 0;
  auto shot = [&](const char* name) {
    settle();
    const QString file = QDir(dir).filePath(QStringLiteral("wizard-%1-%2.png").arg(++n).arg(name));
    if (!w.grab().save(file)) std::fprintf(stderr, "screenshots: cannot write %s\n", qPrintable(file));
    else std::printf("%s\n", qPrintable(file));
  };
  auto next = [&]() {
    w.next();
    settle();
  };
  shot("project");
  next();
  shot("site");
  next();
  {
    // The rocks page with a volume and a grading curve (the sample has a count and a range),
    // then the sample's source again for the rest of the session.
    const Scene base = w.form().base();
    const std::string base_dir = w.form().base_dir();
    QWidget* rocks = w.currentPage();
    rocks->findChild<QComboBox*>(QStringLiteral("rocks.amount"))->setCurrentIndex(1);
    rocks->findChild<QComboBox*>(QStringLiteral("rocks.sizes"))->setCurrentIndex(1);
    if (auto* typical = rocks->findChild<QToolButton*>(QStringLiteral("dem.sources[0].grading.typical")))
      typical->menu()->actions().at(1)->trigger();
    w.page_as<RocksPage>(kRocksPage)->pack_now();
    shot("rocks");
    w.form().set_base(base, base_dir);
    w.page_as<RocksPage>(kRocksPage)->pack_now();
  }
  next();
  w.page_as<WallPage>(kWallPage)->mesh_now();
  shot("wall");
  next();
  // A shorter run for the pictures: the first rocks reach the wall at about 0.75 s.
  QWidget* acc = w.currentPage();
  set_text(acc, "analysis.transient.duration", QStringLiteral("1.0"));
  set_text(acc, "output.snapshots", QStringLiteral("[0, 0.25, 0.5, 0.7, 0.75, 0.8, 0.85, 0.9, 1.0]"));
  auto* accuracy = w.page_as<AccuracyPage>(kAccuracyPage);
  wait_for([&] { return !accuracy->calibrating(); }, 120000);
  shot("accuracy");
  next();
  auto* run = w.page_as<RunPage>(kRunPage);
  run->out_dir()->setText(QDir::temp().filePath(QStringLiteral("impactwall-screenshots")));
  run->start();
  wait_for([&] { return w.runner().live_frame().t >= 0.8; }, 600000);
  shot("run");
  wait_for([&] { return !w.runner().running(); }, 600000);
  if (!w.runner().products() || !w.runner().products()->error.empty()) {
    std::fprintf(stderr, "screenshots: the run failed: %s\n",
                 w.runner().products() ? w.runner().products()->error.c_str() : "");
    return 1;
  }
  next();
  if (auto* slider = w.currentPage()->findChild<QSlider*>(QStringLiteral("results.time")))
    slider->setValue(5);   // 0.8 s, during the impacts
  shot("results");
  next();
  auto* report = w.page_as<ReportPage>(kReportPage);
  report->export_pdf();
  wait_for([&] { return !report->exporting(); }, 120000);
  shot("report");
  return 0;
}

}  // namespace iw::gui
