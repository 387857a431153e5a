// One OpenMP thread for a test's networks: ctest runs two test processes at
// once, and OpenMP's spinning threads on shared cores cost ten times the work.
#ifndef ARIADNE_TESTS_TRAINER_ONE_OPENMP_THREAD_H_
#define ARIADNE_TESTS_TRAINER_ONE_OPENMP_THREAD_H_

#include <omp.h>

namespace ariadne::testing {

class OneOpenMpThread {
 public:
  OneOpenMpThread() : threads_(omp_get_max_threads()) { omp_set_num_threads(1); }
  ~OneOpenMpThread() { omp_set_num_threads(threads_); }
  OneOpenMpThread(const OneOpenMpThread&) = delete;
  OneOpenMpThread& operator=(const OneOpenMpThread&) = delete;

 private:
  int threads_;
};

}  // namespace ariadne::testing

#endif  // ARIADNE_TESTS_TRAINER_ONE_OPENMP_THREAD_H_
