#include "core/simd.hpp"

#include <atomic>

namespace mdem {
namespace {

bool has_avx2() {
#if defined(__x86_64__)
    __builtin_cpu_init();
    return __builtin_cpu_supports("avx2") != 0;
#else
    return false;
#endif
}

std::atomic<bool> &avx2_on() {
    static std::atomic<bool> on{has_avx2()};
    return on;
}

} // namespace

bool avx2_in_use() {
    return avx2_on().load(std::memory_order_relaxed);
}

bool use_avx2(bool on) {
    avx2_on().store(on && has_avx2(), std::memory_order_relaxed);
    return avx2_in_use();
}

} // namespace mdem
