// An estimate, before anything is built, of what a scenario will need: the number of disks,
// the memory of the run and the size of its output files, so that a run too big for the
// machine is refused up front instead of failing hours in.
#pragma once

#include "scenario/scenario.hpp"

#include <cstdint>

namespace mdem {

struct ResourceEstimate {
    double disks = 0.0;        // expected number of disks
    double memory_bytes = 0.0; // peak resident memory of the run
    double output_bytes = 0.0; // everything written to the run directory
};

// Bytes of memory per disk, measured on dense bonded hexagonal packings of 1e4, 1e5 and 1e6
// disks (1750, 1830 and 1650 B; docs/guarantees.md): the particle arrays, neighbour and bond
// lists, cell grid, the checkpoint copy and the VTK frame being encoded.
inline constexpr double memory_bytes_per_disk = 1900.0;

ResourceEstimate estimate_resources(const Scenario &s);

} // namespace mdem
