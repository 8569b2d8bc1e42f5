// Threads of the engine's parallel loops (OpenMP). The loops split their work in chunks whose
// size does not depend on the thread count and join the chunks' sums in order, so a run gives
// the same numbers, bit for bit, on any number of threads. Without OpenMP the build runs on one
// thread and these report 1.
#pragma once

namespace iw {

/// True when the build has OpenMP.
bool parallel_available();
/// Threads the calling thread's parallel loops use (>= 1).
int thread_count();
/// Sets the threads of the calling thread's parallel loops (n >= 1; clamped to 1 without
/// OpenMP). Each thread has its own setting (an ensemble worker sets 1 for its runs).
void set_thread_count(int n);
/// The machine's default: its hardware threads (at least 1).
int default_thread_count();

}  // namespace iw
