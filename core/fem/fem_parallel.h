// The FE core's parallel element and node loops (assembly, stress recovery) on the engine's
// threads (core/parallel.h). Each index's work writes only its own outputs, so the results do
// not depend on the thread count; sums over shared nodes are gathered per node in a fixed order
// by the caller. Below `kParallelMin` items the loop runs serially through a plain branch: an
// OpenMP region costs a runtime call even when its `if` clause is false.
#pragma once

#include "core/parallel.h"

namespace iw::fem_detail {

/// Items (elements or nodes) below which a loop does not open a parallel region: 4096 T3
/// elements' stresses take far longer than a region's start-up (bench/README.md,
/// bench_fe_threads); the coupled samples' walls (a few hundred elements) stay serial.
constexpr long kParallelMin = 4096;

/// True when a loop over n items should run on threads.
inline bool run_parallel(long n) { return n >= kParallelMin && thread_count() > 1; }


}  // namespace iw::fem_detail
