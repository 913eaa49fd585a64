// The state of a Simulation (mdem/simulation.hpp) behind its public face: the world and the
// run's records. For mdem's own code (the run directory, the command line, the tests and the
// benchmarks), which reads the world through world_of.
#pragma once

#include "mdem/simulation.hpp"

#include "core/world.hpp"
#include "parallel/piece.hpp"

#include <atomic>
#include <memory>
#include <optional>

namespace mdem {

class RunDirectory;

struct Simulation::Impl {
    Scenario s;
    std::optional<World> world;
    // Run by mpirun on more than one process: this process's piece of the world, which the
    // steps advance; `world` then holds the whole state on rank 0 as last gathered (sync).
    std::unique_ptr<Piece> piece;
    double stability_limit = 0.0;
    StabiliseReport stabilised;
    std::vector<std::string> warnings;
    std::vector<std::size_t> probes;
    std::vector<CrackEvent> cracks;
    std::vector<ProbeSample> samples;
    std::vector<TimeSeriesRow> rows;
    std::vector<Observer *> observers;
    // The run directories of write_run, each with its observer among `observers`.
    std::vector<std::unique_ptr<RunDirectory>> run_dirs;
    bool resumed = false;
    std::vector<std::string> pending_states; // a resumed run's observers' states
    std::uint64_t frame_every = 0, row_every = 0;
    std::atomic<bool> stop{false};
    static_assert(std::atomic<bool>::is_always_lock_free);
    std::optional<BlowupReport> blowup;
    double wall = 0.0;
    std::uint64_t steps_run = 0;

    Impl();
    ~Impl();
    // The whole state gathered into `world` (on rank 0) when the run is cut among processes.
    void sync();
    bool root() const { return !piece || piece->transport().rank() == 0; }
};

struct Simulation::Access {
    static const Impl &impl(const Simulation &sim) { return *sim.impl_; }
    static Impl &impl(Simulation &sim) { return *sim.impl_; }
};

inline const World &world_of(const Simulation &sim) {
    return *Simulation::Access::impl(sim).world;
}
inline World &world_of(Simulation &sim) {
    return *Simulation::Access::impl(sim).world;
}

} // namespace mdem
