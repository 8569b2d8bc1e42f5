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

/// f(k) for k in [0, n): on the calling thread's threads (static schedule) when `parallel`, else
/// in a plain loop. The choice is a branch, not an OpenMP `if` clause: a region whose clause is
/// false still calls into the runtime, which costs a few per cent on small scenes stepped
/// millions of times. Each k must write only its own outputs.
template <class F>
void for_range(long n, bool parallel, F&& f) {
  if (parallel) {
#ifdef _OPENMP
#pragma omp parallel for schedule(static)
#endif
    for (long k = 0; k < n; ++k) f(k);
  } else {
    for (long k = 0; k < n; ++k) f(k);
  }
}

}  // namespace iw
