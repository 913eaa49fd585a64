#include "analysis/blocks.hpp"

#include <algorithm>
#include <limits>
#include <numeric>

namespace mdem {

namespace {

std::uint32_t root(std::vector<std::uint32_t> &parent, std::uint32_t a) {
    while (parent[a] != a) {
        parent[a] = parent[parent[a]]; // path halving
        a = parent[a];
    }
    return a;
}

} // namespace

BlockStats find_blocks(const ParticleStore &p, const std::vector<Bond> &bonds,
                       std::size_t min_size) {
    const std::size_t n = p.size();
    std::vector<std::uint32_t> parent(n);
    std::iota(parent.begin(), parent.end(), 0U);
    for (const Bond &b : bonds) {
        std::uint32_t a = root(parent, b.i), c = root(parent, b.j);
        if (a == c)
            continue;
        if (c < a)
            std::swap(a, c);
        parent[c] = a; // the lower index is the root: labels do not depend on bond order
    }
    // The disks of each piece, at its root; then, once the pieces are ranked, the rank of
    // each counted piece at its root (none for the others): one array for both.
    constexpr auto none = std::numeric_limits<std::uint32_t>::max();
    std::vector<std::uint32_t> size(n, 0);
    std::size_t mobile = 0;
    for (std::size_t i = 0; i < n; ++i) {
        if (p.fixed[i] || !p.active[i])
            continue;
        ++size[root(parent, static_cast<std::uint32_t>(i))];
        ++mobile;
    }
    std::vector<std::uint32_t> roots;
    for (std::uint32_t i = 0; i < n; ++i)
        if (size[i] >= std::max<std::size_t>(min_size, 1) && parent[i] == i)
            roots.push_back(i);
    std::stable_sort(roots.begin(), roots.end(),
                     [&](std::uint32_t a, std::uint32_t b) { return size[a] > size[b]; });
    BlockStats out;
    out.blocks = roots.size();
    out.largest = roots.empty() ? 0 : size[roots[0]];
    out.largest_fraction =
        mobile ? static_cast<double>(out.largest) / static_cast<double>(mobile) : 0.0;
    std::vector<std::uint32_t> &rank = size;
    std::fill(rank.begin(), rank.end(), none);
    for (std::size_t k = 0; k < roots.size(); ++k)
        rank[roots[k]] = static_cast<std::uint32_t>(k);
    out.block_of.assign(n, -1);
    for (std::size_t i = 0; i < n; ++i) {
        if (p.fixed[i] || !p.active[i])
            continue;
        const std::uint32_t r = rank[root(parent, static_cast<std::uint32_t>(i))];
        if (r != none)
            out.block_of[i] = r;
    }
    return out;
}

} // namespace mdem
