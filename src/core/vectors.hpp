// Small helpers for the arrays the step keeps from step to step.
#pragma once

#include <cstddef>
#include <vector>

namespace mdem {

// Resizes v to n, keeping room for a quarter more when it must grow: lists whose lengths
// move by a few entries from one neighbour rebuild to the next then do not reallocate (and
// touch fresh pages, which costs here as much as a rebuild) during a run.
template <class T> void resize_with_room(std::vector<T> &v, std::size_t n) {
    if (v.capacity() < n)
        v.reserve(n + n / 4);
    v.resize(n);
}

} // namespace mdem
