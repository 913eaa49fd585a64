// An estimate, before anything is built, of what a scenario will need: the number of disks,
// the memory of the run and the size of its output files, so that a run too big for the
// machine is refused up front instead of failing hours in.
#pragma once

#include "mdem/scenario.hpp"

#include <cstdint>

namespace mdem {

struct ResourceEstimate {
    double disks = 0.0;        // expected number of disks
    double memory_bytes = 0.0; // peak resident memory of the run
    double output_bytes = 0.0; // everything written to the run directory
};

// Bytes of memory per disk, measured on dense bonded hexagonal packings of 1e5 and 1e6 disks
// (peak resident memory over disks: 720 and 630 B; docs/guarantees.md), with a margin: the
// particle arrays, the neighbour list and its two pair buffers, the bonds, the force and
// incidence arrays, the cell grid. Checkpoints and VTK frames are streamed (1 MiB buffer).
inline constexpr double memory_bytes_per_disk = 800.0;

ResourceEstimate estimate_resources(const Scenario &s);

} // namespace mdem
