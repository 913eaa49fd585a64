// The stabilising stage ([stabilise]) of a run, before its t = 0: the world built from the
// scenario is stepped with the schedule held (no wall removed, the base at rest, bonds
// unbreakable unless stabilise.breakable) until it is at rest or the stage's duration is
// over; then the bonds are made passive at the state reached (unless not rereference) and
// the clock restarts at zero. It reports what it did (mdem/records.hpp).
#pragma once

#include "core/world.hpp"
#include "mdem/records.hpp"
#include "mdem/scenario.hpp"
#include "parallel/transport.hpp"
#include "scenario/builder.hpp"

namespace mdem {

// Runs the stage on `w` (nothing when stabilise.duration is 0); `progress` is told the
// stage's time and largest disk speed every check. With a transport (mpirun), every rank
// holding the same `w`: the stage steps it cut among the ranks (parallel/piece.hpp), and
// every rank has the whole state again at its end.
StabiliseReport stabilise(const Scenario &s, World &w, const BuildProgress &progress = {},
                          Transport *ranks = nullptr);

} // namespace mdem
