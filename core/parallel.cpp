// Threads of the parallel loops (see parallel.h).
#include "core/parallel.h"

#include <algorithm>
#include <thread>

#ifdef IW_HAVE_OPENMP
#include <omp.h>
#endif

namespace iw {

bool parallel_available() {
#ifdef IW_HAVE_OPENMP
  return true;
#else
  return false;
#endif
}

int thread_count() {
#ifdef IW_HAVE_OPENMP
  return std::max(1, omp_get_max_threads());
#else
  return 1;
#endif
}

void set_thread_count(int n) {
#ifdef IW_HAVE_OPENMP
  omp_set_num_threads(std::max(1, n));
#else
  (void)n;
#endif
}

int default_thread_count() {
  return std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
}

}  // namespace iw
