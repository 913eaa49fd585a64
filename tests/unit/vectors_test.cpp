#include "core/particle_store.hpp"
#include "core/vectors.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <set>
#include <vector>

namespace mdem {
namespace {

std::uintptr_t in_page(const void *q) {
    return reinterpret_cast<std::uintptr_t>(q) % 4096;
}

TEST(Staggered, SixteenArraysInTurnStartAtSixteenPlacesInAPage) {
    std::vector<Array<double>> arrays;
    arrays.reserve(16);
    std::set<std::uintptr_t> places;
    for (int a = 0; a < 16; ++a) {
        arrays.emplace_back(100000, static_cast<double>(a));
        places.insert(in_page(arrays.back().data()));
    }
    EXPECT_EQ(places.size(), 16U);
    for (const std::uintptr_t at : places)
        EXPECT_EQ(at % 256, 0U);
    // Each holds its own values, end to end.
    for (int a = 0; a < 16; ++a) {
        const auto &v = arrays[static_cast<std::size_t>(a)];
        EXPECT_EQ(v.front(), static_cast<double>(a));
        EXPECT_EQ(v.back(), static_cast<double>(a));
    }
}

TEST(Staggered, GrowsShrinksAndCopiesLikeAVector) {
    Array<double> v;
    for (int k = 0; k < 5000; ++k)
        v.push_back(0.5 * k);
    ASSERT_EQ(v.size(), 5000U);
    EXPECT_EQ(v[4999], 2499.5);
    Array<double> w = v;
    v.clear();
    v.shrink_to_fit();
    EXPECT_EQ(w.size(), 5000U);
    EXPECT_EQ(w[1234], 617.0);
    Array<std::uint32_t> e(0);
    EXPECT_TRUE(e.empty());
    EXPECT_TRUE(Staggered<double>{} == Staggered<std::uint32_t>{}); // any two are equal
}

TEST(Staggered, ArraysBelowSixteenKilobytesComeFromThePlainAllocator) {
    const Array<double> small(100, 1.0);  // 800 bytes: wherever the allocator puts it
    const Array<double> large(2048, 1.0); // 16 KB: on a line, at one of the 16 places
    EXPECT_EQ(in_page(large.data()) % 256, 0U);
    EXPECT_EQ(small.back(), 1.0);
    EXPECT_EQ(large.back(), 1.0);
}

TEST(Staggered, TheDiskArraysOfAStoreDoNotShareAPlaceInAPage) {
    ParticleStore p;
    for (int k = 0; k < 20000; ++k)
        p.add(0.1 * k, 0.0, 0.05, 2000.0);
    std::set<std::uintptr_t> places;
    for (const auto *v : {&p.x, &p.z, &p.vx, &p.vz, &p.theta, &p.omega, &p.fx, &p.fz, &p.torque,
                          &p.r, &p.m, &p.inv_m, &p.inv_i})
        places.insert(in_page(v->data()));
    EXPECT_EQ(places.size(), 13U);
}

} // namespace
} // namespace mdem
