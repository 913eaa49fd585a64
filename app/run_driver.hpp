// The `mdem run` and `mdem pack` commands: load and check a scenario, build its world, step
// it to the end, and write the run directory (scenario.toml, summary.json, timeseries.csv,
// VTK snapshots with their .pvd, final.csv). Everything that can be refused is refused
// before the first file is written.
#pragma once

#include <string>
#include <vector>

namespace mdem::app {

struct RunOptions {
    std::string scenario;
    std::string out_dir;           // empty: output.dir, else runs/<name>
    std::vector<std::string> sets; // --set key=value
    bool force = false;            // run above the stability limit
    bool overwrite = false;        // replace an existing run directory
    bool profile = false;          // print the time spent in each stage
    bool quiet = false;
    std::string resume;          // a run directory to continue from its checkpoint
    double stop_at = 0.0;        // s: stop there as if interrupted (for tests); 0: never
    int threads = 0;             // 0: all cores (or OMP_NUM_THREADS)
    std::vector<int> processors; // under mpirun: PX, PZ pieces along x and z; empty: chosen
};

struct PackOptions {
    std::string scenario; // may be empty with `settle`: the default scenario (Table 1)
    std::string settle;   // an assembly CSV to settle instead of the scenario's packing
    std::string out_file;
    std::vector<std::string> sets;
    bool force = false; // deposit with a dt above the stability estimate
    bool overwrite = false;
    bool quiet = false;
};

// Exit codes: 0 done; 1 failed while running (an I/O error); 2 bad input (nothing
// written); 3 the state blew up; 4 stopped at --stop-at; 128 + signal when interrupted.
int run_command(const RunOptions &opt);
int pack_command(const PackOptions &opt);

} // namespace mdem::app
