// The plot of `impactwall study`: relative error against wall time, log-log, one series per
// quantity, painted headless with Qt (QImage + QPainter, the offscreen platform) into a PNG.
// Built only where Qt 6 is found; nothing of Qt leaks through this header.
#pragma once

#include <string>
#include <vector>

namespace iw {

struct StudyPlotSeries {
  std::string name;            ///< legend, e.g. "f1"
  std::vector<double> x, y;    ///< wall time [s], relative error [-]; points <= 0 are not drawn
  std::vector<std::string> labels;   ///< per point, drawn beside it (e.g. the variant number); may be empty
};

/// Writes a PNG (1200 x 800). Throws std::runtime_error when the file cannot be written.
void write_study_plot(const std::string& path, const std::string& title,
                      const std::vector<StudyPlotSeries>& series);

}  // namespace iw
