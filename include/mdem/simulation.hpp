// Simulation is a run of a scenario, from its packing to its end: it builds the world (the
// packing, the cut, the stabilising stage), steps it, records what the run produces besides
// the state (the crack events, the probes' samples, the time-series rows), calls its observers
// at the output times, guards against a state that blew up, writes checkpoints and resumes
// from one, and stops at the end of a step when asked (request_stop may be called from a
// signal handler or another thread). It prints nothing; what it refuses it throws
// (ScenarioError, BuildError, IoError, CheckpointError: mdem/errors.hpp), naming the file and
// the key. Part of the public API (docs/api.md).
#pragma once

#include "mdem/assembly.hpp"
#include "mdem/errors.hpp"
#include "mdem/records.hpp"
#include "mdem/scenario.hpp"

#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace mdem {

class Simulation;

// Called by a Simulation: `start` once when added to a new run (not on resume), `output` at
// every output time (each multiple of output.every and of output.timeseries_every), `finish`
// when the run reaches its end (run.duration), `interrupted` when run() stops before it
// (asked to, or blown up). An observer with state of its own keeps it in checkpoints through
// save_state and restore_state.
class Observer {
public:
    virtual ~Observer() = default;
    virtual void start(const Simulation &) {}
    // `frame`: a VTK frame is due (output.every); `row`: a time-series row is due.
    virtual void output(const Simulation &, bool /*frame*/, bool /*row*/) {}
    virtual void finish(const Simulation &) {}
    virtual void interrupted(const Simulation &) {}
    virtual std::string save_state() const { return {}; }
    virtual void restore_state(const std::string &) {}
};

// How a build reports its progress (packing, stabilising): the stage's time and largest
// disk speed.
using SettleProgress = std::function<void(std::string_view stage, double t, double speed)>;

struct SimulationOptions {
    bool force = false; // build and run even above the stability limit
    SettleProgress progress;
};

// Why a call that steps returned: it took the steps asked (`finished`), a stop was requested,
// the stop step of RunControl came, or the state blew up (blowup() says what was seen).
enum class RunEnd { finished, stop_requested, stop_at, blew_up };

// What a blown-up state showed.
struct BlowupReport {
    std::uint64_t step = 0;
    double time = 0.0;
    std::int64_t disk_id = 0; // stable id
    std::string what;         // what was seen
    std::string cause;        // the likely cause, in words

    // In a sentence: "the run blew up at step 812 (t = 0.1624 s): disk 17 has ... . Likely
    // cause: ...".
    std::string text() const;
};

struct RunControl {
    std::filesystem::path checkpoint; // empty: no checkpoints
    std::uint64_t stop_at_step = 0;   // stop there as if asked (0: never)
    // Called every 256 steps with the steps per second of this run so far.
    std::function<void(const Simulation &, double steps_per_second)> progress;
};

// A run to continue from its checkpoint, with its resolved scenario (a run directory's
// scenario.toml and checkpoint.bin).
struct ResumeFrom {
    std::filesystem::path scenario_toml, checkpoint;
};

// The threads every Simulation of the process steps with, from the next step; n <= 0 restores
// the default (the machine's cores, or OMP_NUM_THREADS). Results are bit for bit the same
// whatever the count.
void set_thread_count(int n);
int thread_count();

// An intact bond: the storage indices of its disks, i < j.
struct BondPair {
    std::uint32_t i, j;
};

class Simulation {
public:
    // A new run: packs (or loads) the assembly, builds the world, runs any stabilising stage.
    explicit Simulation(Scenario s, const SimulationOptions &opt = {});
    // The same from an assembly already made (the scenario's packing is not made again).
    Simulation(Scenario s, const Assembly &assembly, const SimulationOptions &opt = {});
    // A run continued from its checkpoint; its observers, added again in the same order, take
    // back their state.
    explicit Simulation(const ResumeFrom &from);
    Simulation(Simulation &&) noexcept;
    Simulation &operator=(Simulation &&) noexcept;
    Simulation(const Simulation &) = delete;
    Simulation &operator=(const Simulation &) = delete;
    ~Simulation();

    const Scenario &scenario() const;
    double time() const;               // s
    std::uint64_t steps() const;       // steps since t = 0
    double dt() const;                 // s, run.dt
    std::uint64_t total_steps() const; // the run's end: round(run.duration / run.dt)
    // The stability limit of the time step at the start of the run (docs/physics.md).
    double stability_limit() const;
    const StabiliseReport &stabilised() const;
    // What the build noticed (a dt near the limit, ...), in words.
    const std::vector<std::string> &warnings() const;

    // The disks, one value each, in storage order (fixed, the same for the whole run; ids()
    // gives each its stable id, and a lost disk stays, inactive). Read-only views of the
    // state: valid until the Simulation is stepped, moved or destroyed.
    std::size_t size() const;
    std::span<const double> x() const;                // m, centre
    std::span<const double> z() const;                // m, centre (up)
    std::span<const double> vx() const;               // m/s
    std::span<const double> vz() const;               // m/s
    std::span<const double> rotation() const;         // rad, counter-clockwise
    std::span<const double> angular_velocity() const; // rad/s
    std::span<const double> radius() const;           // m
    std::span<const std::int64_t> ids() const;
    std::span<const std::uint8_t> fixed() const;  // 1: a rough floor's grain
    std::span<const std::uint8_t> active() const; // 0: fell off the end of the floor
    // The intact bonds now (a copy; the network compacts as bonds break).
    std::vector<BondPair> bonds() const;
    // The blocks of the intact bond network now (output.block_min_size).
    BlockStats blocks() const;
    // The summary's figures now (summary.json at the end of a run).
    Summary summary() const;

    // The run's records so far, in order: every crack event (crack_count() is a mark for
    // cracks_since), every probe sample, every time-series row.
    const std::vector<CrackEvent> &cracks() const;
    std::size_t crack_count() const { return cracks().size(); }
    std::span<const CrackEvent> cracks_since(std::size_t mark) const;
    const std::vector<ProbeSample> &probe_samples() const;
    const std::vector<TimeSeriesRow> &timeseries() const;
    // The probes' disks (storage indices), in the scenario's order.
    const std::vector<std::size_t> &probes() const;

    // Steps between VTK frames and between time-series rows (0: none).
    std::uint64_t frame_every() const;
    std::uint64_t row_every() const;
    // Observers are called in the order added; on a resumed run each gets its state back.
    // The Simulation does not own them: an observer must outlive its calls.
    void add_observer(Observer &o);
    // The run directory of the command line for this run (README, docs/guarantees.md), kept
    // by the Simulation. Added at t = 0, it is the directory `mdem run` writes, file for file.
    // From now on it gets the frames at the output times and a checkpoint at
    // output.checkpoint_every; now, the scenario, the tables and a checkpoint, as `mdem run`
    // leaves a run stopped at this time (`mdem run --resume DIR` continues it); at the run's
    // end (or now, if it is past), final.csv and summary.json too. Refuses a directory that is
    // not empty unless `overwrite`, and then one that is not a run directory.
    void write_run(const std::filesystem::path &dir, bool overwrite = false);

    // n steps, stopping early when a stop is requested or the state blows up (checked every
    // 16 steps, and at the run's end). The observers are called at output times, and get
    // finish() when the run reaches its end.
    RunEnd step(std::uint64_t n = 1);
    // Steps until the time is t (the step round(t / dt)); nothing if it is already past.
    RunEnd run_until(double t);
    // Steps to the end of the run (or to control.stop_at_step, or until request_stop()),
    // checkpointing at output.checkpoint_every and when stopped. Observers get finish() or
    // interrupted().
    RunEnd run(const RunControl &control = {});
    // Safe in a signal handler: a store to a lock-free atomic. The stepping call that sees it
    // returns stop_requested at the end of its step and clears it.
    void request_stop();
    bool stop_requested() const;
    // Whether the state blew up (non-finite, or a disk that moved more than half its radius in
    // the last step); blowup() then says what was seen.
    bool check_blowup();
    const std::optional<BlowupReport> &blowup() const;
    // Seconds of wall time run() has stepped, and the steps it took.
    double wall_seconds() const;
    std::uint64_t steps_run() const;

    // The whole state (world, records, observers' states) to `path`, atomically.
    void checkpoint(const std::filesystem::path &path) const;
    // A run continued from `checkpoint`, written by a run of `scenario` (or of its resolved
    // TOML, a run directory's scenario.toml).
    static Simulation resume(const std::filesystem::path &scenario_toml,
                             const std::filesystem::path &checkpoint);

    // The state behind this interface, for mdem's own code (src/run/simulation_impl.hpp).
    struct Impl;
    struct Access;

private:
    void start(const Assembly &assembly, const SimulationOptions &opt);
    void schedule();
    void distribute();
    std::string save_state() const;
    void restore_state(const std::string &bytes, const std::string &source);
    void record_probes();
    void record_row();
    void one_step();
    RunEnd advance(std::uint64_t target, const RunControl *control);
    void write_checkpoints(const RunControl *control) const;
    void reached_end(const RunControl *control);

    std::unique_ptr<Impl> impl_;
};

} // namespace mdem
