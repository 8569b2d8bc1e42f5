// The outputs of `impactwall ensemble` painted with Qt (offscreen): the histograms of the four
// quantities the issue names (PNG) and ensemble.pdf, the design check on the 95th-percentile
// actions with the percentile table and the histograms. Built only where Qt 6 is found; nothing
// of Qt leaks through this header.
#pragma once

#include "workflows/ensemble.h"

#include <string>

namespace iw {

struct EnsembleReportInputs {
  const EnsembleOptions* options = nullptr;
  const EnsembleResult* result = nullptr;
  std::string program_version;
  std::string date;
};

/// The names of the quantities drawn as histograms (peak von Mises, base moment, energy at the
/// wall, passing height).
const std::vector<std::string>& ensemble_histogram_quantities();

/// DIR/ensemble_hist_NAME.png for each of those (1000 x 650): 20 equal bins over [min, max],
/// with lines at p50, p95 and p99. Returns the paths written. Throws std::runtime_error when a
/// file cannot be written.
std::vector<std::string> write_ensemble_histograms(const std::string& dir,
                                                   const EnsembleReportInputs& in);

/// ensemble.pdf (A4): settings, percentiles, the design checks on the 95th-percentile actions
/// (standards/ via workflows/design.h), then the histograms. Throws std::runtime_error on failure.
void write_ensemble_pdf(const std::string& path, const EnsembleReportInputs& in);

}  // namespace iw
