// Loops written without branches, so that the compiler vectorises them, come in two versions:
// one for any processor and, on x86-64, one for processors with AVX2 (4 doubles at a time),
// which runs where the processor has it. Their operations are the same IEEE ones (no fused
// multiply-add: -ffp-contract=off), so both versions give the same bits; a test compares them.
#pragma once

#include <bit>
#include <cstdint>

// The attribute of a function's AVX2 version (none off x86-64, where both are the same).
#if defined(__x86_64__)
#define MDEM_AVX2 [[gnu::target("avx2")]]
#else
#define MDEM_AVX2
#endif

namespace mdem {

// All ones when b, else zero: a mask for masked() and select().
inline std::uint64_t mask_if(bool b) {
    return -static_cast<std::uint64_t>(b);
}
// v where the mask is all ones, +0.0 where it is zero.
inline double masked(double v, std::uint64_t mask) {
    return std::bit_cast<double>(std::bit_cast<std::uint64_t>(v) & mask);
}
// a where the mask is all ones, b where it is zero.
inline double select(std::uint64_t mask, double a, double b) {
    return std::bit_cast<double>((std::bit_cast<std::uint64_t>(a) & mask) |
                                 (std::bit_cast<std::uint64_t>(b) & ~mask));
}

// Whether the AVX2 versions run.
bool avx2_in_use();
// use_avx2(false): the portable versions run everywhere (tests, comparisons); use_avx2(true):
// the AVX2 ones where the processor has AVX2. Returns avx2_in_use(). Not while a step runs.
bool use_avx2(bool on);

} // namespace mdem
