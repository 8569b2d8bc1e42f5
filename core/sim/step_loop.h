// The step loop the three drivers share (FeAnalysis, DemAnalysis, CoupledAnalysis): steps
// first..last in order, reporting progress every 1/200 of the run and at its last step, and
// reading the cancel flag before each step. When the flag is set before step k it writes the
// checkpoint (the results file's position, then the driver's own state) and lets the driver
// close its series at the state reached.
#pragma once

#include "core/io/results_writer.h"
#include "core/sim/checkpoint.h"
#include "core/sim/fe_analysis.h"

#include <algorithm>
#include <string>

namespace iw {

/// `step(k)` takes step k; `save(out, k)` writes what the driver needs to go on with step k
/// (after the results position, which the loop writes); `stop(k)` closes the run stopped
/// before step k. `checkpoint` (may be null) receives the checkpoint bytes. Returns the step
/// the run stopped before, or last + 1 when it ran to the end.
template <class Step, class Save, class Stop>
long run_steps(long first, long last, const CancelFlag* cancel, std::string* checkpoint,
               ResultsWriter* writer, const ProgressCallback& progress, Step&& step, Save&& save,
               Stop&& stop) {
  const long report_every = std::max<long>(1, last / 200);
  for (long k = first; k <= last; ++k) {
    if (cancel_requested(cancel)) {
      if (checkpoint) {
        CheckpointWriter out;
        if (writer) {
          const ResultsPosition at = writer->position();
          put_position(out, &at);
        } else {
          put_position(out, nullptr);
        }
        save(out, k);
        *checkpoint = out.take();
      }
      stop(k);
      return k;
    }
    step(k);
    if (progress && (k % report_every == 0 || k == last))
      progress(static_cast<double>(k) / static_cast<double>(last));
  }
  return last + 1;
}

}  // namespace iw
