// impactwall-gui: the design wizard.
// Usage: impactwall-gui [scene.toml]
//        impactwall-gui --screenshots DIR scene.toml   (each page to DIR/*.png, then exit)
#include "app/gui/screenshots.h"
#include "app/gui/wizard.h"

#include <QApplication>
#include <QMessageBox>

int main(int argc, char** argv) {
  QApplication app(argc, argv);
  QApplication::setApplicationName(QStringLiteral("impactwall-gui"));
  const QStringList args = QApplication::arguments();
  if (args.size() == 4 && args.at(1) == QStringLiteral("--screenshots"))
    return iw::gui::write_screenshots(args.at(2), args.at(3));
  iw::gui::DesignWizard wizard;
  if (args.size() > 1) {
    QString error;
    if (!wizard.open_scene(args.at(1), &error))
      QMessageBox::warning(&wizard, QStringLiteral("impactwall"), error);
  }
  wizard.show();
  return QApplication::exec();
}
