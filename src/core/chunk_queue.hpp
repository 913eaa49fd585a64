// ChunkQueue hands out the disks of a WorkSplit's ranges in chunks while the threads run: each
// thread takes its own range's chunks from the front and, when they are done, the chunks still
// untaken at the back of the other ranges. A thread held up for a while (an interrupt, a core
// slowed by its neighbour) then does not keep the others waiting at the next barrier: they
// take over the end of its range. The split's shares, learnt from the threads' speeds, still
// give each thread most of its own disks, whose data its cache holds, and chunks move only
// when a thread is late. A chunk's result does not depend on the thread that computes it, so
// the hand-out changes the speed only, never a result.
#pragma once

#include "core/work_split.hpp"

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>

namespace mdem {

class ChunkQueue {
public:
    // What it holds lasts one pass (from reset): a copy, like a new queue, holds nothing yet.
    ChunkQueue() = default;
    ChunkQueue(const ChunkQueue &) {}
    ChunkQueue &operator=(const ChunkQueue &) { return *this; }

    // The chunk length for n disks on `threads` threads: about 32 chunks a range, between 64
    // and 1024 disks (a multiple of the split's grain, so that chunks share no cache line of
    // the disks' arrays).
    static std::size_t chunk_for(std::size_t n, int threads);

    // Before the threads start: the ranges of `split` (as it is cut now) in chunks of `chunk`
    // disks (a multiple of WorkSplit::grain). With one range there is one chunk, the range.
    void reset(const WorkSplit &split, std::size_t chunk);

    // On the thread of range t, once: body(a, b) for each chunk [a, b) it takes, its own first.
    // Returns the disks it did (of its own range and of others').
    template <class Body> std::size_t run(std::size_t t, Body &&body) {
        std::size_t done = 0;
        const auto chunk = [&](std::size_t v, std::size_t c) {
            const Range &r = ranges_[v];
            const std::size_t a = r.begin + c * chunk_;
            const std::size_t b = a + chunk_ < r.end ? a + chunk_ : r.end;
            body(a, b);
            done += b - a;
        };
        for (std::size_t c; take(t, true, c);)
            chunk(t, c);
        for (std::size_t k = 1; k < count_; ++k) {
            const std::size_t v = (t + k) % count_;
            for (std::size_t c; take(v, false, c);) {
                chunk(v, c);
                ++ranges_[t].stolen;
            }
        }
        return done;
    }

    // The chunks taken from another thread's range since reset (read after the threads end).
    std::size_t stolen() const;

private:
    // A range's chunks not yet taken, [front, back), in one word (front in the low half), so
    // that its owner and a thief taking from either end never take the same chunk. A cache
    // line of its own: the owner's counter stays in its cache until a thief comes.
    struct alignas(64) Range {
        std::atomic<std::uint64_t> left{0};
        std::size_t begin = 0, end = 0;
        std::size_t stolen = 0; // by this range's thread, from others
    };
    // Takes range t's first untaken chunk (front) or its last; false when none is left.
    bool take(std::size_t t, bool front, std::size_t &chunk);
    std::unique_ptr<Range[]> ranges_;
    std::size_t count_ = 0, capacity_ = 0, chunk_ = 1;
};

} // namespace mdem
