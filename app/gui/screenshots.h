// Renders every wizard page to PNG (impactwall-gui --screenshots DIR SCENE).
#pragma once

#include <QString>

namespace iw::gui {

/// Opens `scene_path`, goes through the pages (with a run of 1 s) and writes one PNG per page
/// into `dir`. Returns the process exit code.
int write_screenshots(const QString& dir, const QString& scene_path);

}  // namespace iw::gui
