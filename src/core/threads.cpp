#include "core/threads.hpp"

namespace mdem {

#if defined(_OPENMP)
namespace {
// The default of the process (the cores of the machine, or OMP_NUM_THREADS), read once.
const int g_default_threads = omp_get_max_threads();
} // namespace

void set_thread_count(int n) {
    omp_set_num_threads(n > 0 ? n : g_default_threads);
}
int thread_count() {
    return omp_get_max_threads();
}
#else
void set_thread_count(int) {}
int thread_count() {
    return 1;
}
#endif

} // namespace mdem
