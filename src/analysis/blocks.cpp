#include "analysis/blocks.hpp"

#include <algorithm>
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
    std::vector<std::size_t> size(n, 0);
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
    std::vector<std::int64_t> rank(n, -1);
    for (std::size_t k = 0; k < roots.size(); ++k)
        rank[roots[k]] = static_cast<std::int64_t>(k);
    BlockStats out;
    out.block_of.assign(n, -1);
    for (std::size_t i = 0; i < n; ++i)
        if (!p.fixed[i] && p.active[i])
            out.block_of[i] = rank[root(parent, static_cast<std::uint32_t>(i))];
    out.blocks = roots.size();
    out.largest = roots.empty() ? 0 : size[roots[0]];
    out.largest_fraction =
        mobile ? static_cast<double>(out.largest) / static_cast<double>(mobile) : 0.0;
    return out;
}

} // namespace mdem
