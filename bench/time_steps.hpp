// The `time` subcommand of mdem_bench_case (export_lammps.cpp): mdem stepped on a benchmark
// packing, timed, and one JSON line of what the window held. Alone, the whole world in this
// process; started by mpirun on more than one process, the world cut among them (slabs along
// x, parallel/piece.hpp) with each rank's exchange counted and timed, the line printed by
// rank 0 alone. It builds and prints; it writes no file.
#pragma once

#include "packing.hpp"

#include <cstdint>

namespace mdem::bench {

struct TimeOptions {
    StepKind kind = StepKind::bonded;
    std::uint64_t steps = 0; // timed
    std::uint64_t after = 0; // stepped first, untimed
    bool profile = false;    // the time per stage
    double rolling_friction = 0.0;
};

// Steps the packing and prints the JSON line (on rank 0 when cut among processes). Returns
// the exit code.
int time_steps(const TiledPacking &p, const TimeOptions &o);

} // namespace mdem::bench
