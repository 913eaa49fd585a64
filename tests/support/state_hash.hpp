// The golden hash of a state (tests/regression/golden_hashes.txt): FNV-1a over the disks'
// positions, velocities, rotations and angular velocities, then the intact bonds.
#pragma once

#include "core/bond_network.hpp"
#include "core/particle_store.hpp"

#include <cstddef>
#include <cstdint>
#include <vector>

namespace mdem {

inline std::uint64_t hash_state(const ParticleStore &p, const std::vector<Bond> &bonds) {
    std::uint64_t h = 1469598103934665603ULL;
    const auto mix = [&](const void *data, std::size_t n) {
        const auto *b = static_cast<const unsigned char *>(data);
        for (std::size_t k = 0; k < n; ++k) {
            h ^= b[k];
            h *= 1099511628211ULL;
        }
    };
    for (const auto *v : {&p.x, &p.z, &p.vx, &p.vz, &p.theta, &p.omega})
        mix(v->data(), v->size() * sizeof(double));
    for (const Bond &b : bonds)
        mix(&b, sizeof b);
    return h;
}

} // namespace mdem
