// The design report: a PDF painted headless with Qt (QPdfWriter + QPainter, the offscreen
// platform), from a coupled run, its design checks and the validation table. Built only where
// Qt 6 is found; nothing of Qt leaks through this header.
#pragma once

#include "workflows/design.h"
#include "workflows/validation.h"
#include "core/fem/mesh.h"
#include "core/scene/scene.h"
#include "core/sim/coupled_analysis.h"

#include <string>

namespace iw {

struct ReportInputs {
  const Scene* scene = nullptr;
  const FeMesh* mesh = nullptr;
  const CoupledRunResult* run = nullptr;
  const DesignOutcome* design = nullptr;
  const ValidationReport* validation = nullptr;   ///< may be null (appendix says so)
  std::string program_version;
  std::string date;          ///< ISO date of the run
  std::string results_dir;   ///< where results.h5 and summary.json are
  std::string rebuilt;       ///< set when rebuilt from stored results: by what and when
};

/// Writes the report to `path` (A4, several pages). Peaks that sit at a singular corner of the
/// wall (singular_corners, workflows/design.h) get a note on the checks page with the value one
/// element away. Throws std::runtime_error when the file cannot be written.
void write_report_pdf(const std::string& path, const ReportInputs& in);

}  // namespace iw
