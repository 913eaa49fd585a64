#include "core/chunk_queue.hpp"

#include <algorithm>

namespace mdem {

std::size_t ChunkQueue::chunk_for(std::size_t n, int threads) {
    const std::size_t g = WorkSplit::grain;
    const std::size_t per = n / (32 * static_cast<std::size_t>(std::max(threads, 1)));
    return std::clamp(per / g * g, std::size_t{64}, std::size_t{1024});
}

void ChunkQueue::reset(const WorkSplit &split, std::size_t chunk) {
    const auto t = static_cast<std::size_t>(split.threads());
    if (t > capacity_) {
        ranges_ = std::make_unique<Range[]>(t);
        capacity_ = t;
    }
    count_ = t;
    chunk_ = t == 1 ? std::max<std::size_t>(split.end(0) - split.begin(0), 1) : chunk;
    for (std::size_t k = 0; k < t; ++k) {
        Range &r = ranges_[k];
        r.begin = split.begin(static_cast<int>(k));
        r.end = split.end(static_cast<int>(k));
        r.stolen = 0;
        const std::size_t chunks = (r.end - r.begin + chunk_ - 1) / chunk_;
        r.left.store(std::uint64_t{chunks} << 32U, std::memory_order_relaxed);
    }
}

bool ChunkQueue::take(std::size_t t, bool front, std::size_t &chunk) {
    std::atomic<std::uint64_t> &left = ranges_[t].left;
    std::uint64_t v = left.load(std::memory_order_relaxed);
    std::uint64_t next;
    do {
        const std::uint64_t first = v & 0xffffffffU, back = v >> 32U;
        if (first >= back)
            return false;
        chunk = static_cast<std::size_t>(front ? first : back - 1);
        next = front ? v + 1 : v - (std::uint64_t{1} << 32U);
    } while (!left.compare_exchange_weak(v, next, std::memory_order_relaxed));
    return true;
}

std::size_t ChunkQueue::stolen() const {
    std::size_t s = 0;
    for (std::size_t k = 0; k < count_; ++k)
        s += ranges_[k].stolen;
    return s;
}

} // namespace mdem
