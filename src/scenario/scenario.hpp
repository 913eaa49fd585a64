// Scenario is a validated description of one run: every value of the paper's Table 1 as a
// default, overridden by a TOML file and by command-line `--set key=value` pairs. It holds
// only data; scenario_loader.hpp reads and checks it, builder.hpp turns it into a World.
#pragma once

#include <cstdint>
#include <string>

namespace mdem {

struct RunSpec {
    double dt = 2.0e-4;    // s (Table 1 says 1e-3, beyond the stability limit: docs/physics.md)
    double duration = 4.0; // s
    double gravity = 9.81; // m/s^2, downwards (-z)
    double skin = 0.025;   // m, neighbour-list skin
};

struct RadiusSpec {
    double mean = 0.10; // m
    double std = 0.015; // m (Table 1's sigma 0.15 read as coefficient of variation)
    double min = 0.05;  // m
    double max = 0.15;  // m
};

struct PackingSpec {
    std::string method = "gravity"; // gravity | square | hex | file
    std::string file;               // assembly CSV for method = file, relative to the scenario
    double width = 10.0;            // m
    double height = 3.0;            // m
    std::int64_t count = 0;         // > 0: fix the number of disks instead of the height
    RadiusSpec radius;
    double density = 2000.0; // kg/m^3
    std::int64_t seed = 1;
    double spacing = 0.0;      // m, lattice spacing for square/hex; 0 = 2 * radius.mean
    double rest_speed = 0.005; // m/s: settled when no disk is faster
    double settle_time = 30.0; // s: longest settling allowed before giving up
};

struct BoxSpec {
    bool left = true, right = true, bottom = true;
    double floor_length = 20.0;      // m beyond the right wall
    std::string floor = "flat";      // flat | rough
    double floor_grain_radius = 0.0; // m, rough floor; 0 = radius.mean
    std::string remove = "right";    // none | left | right
    double remove_at = 0.0;          // s
};

struct ContactSpec {
    double kn = 6.0e6;          // N/m
    double ks = 1.5e6;          // N/m
    double friction_deg = 11.0; // deg
    double restitution = 0.2;   // (0, 1]
    double viscosity = 0.0;     // N s/m, global viscous damping on each disk
};

struct OutputSpec {
    std::string dir;                // empty: runs/<scenario name>
    double every = 0.1;             // s between VTK snapshots; 0 = none
    double timeseries_every = 0.01; // s between rows of timeseries.csv
    bool vtk = true;
    bool timeseries = true;
    bool final_csv = true;
};

struct Scenario {
    std::string path; // the file it was read from ("" when built in code)
    std::string name; // file stem
    RunSpec run;
    PackingSpec packing;
    BoxSpec box;
    ContactSpec contact;
    OutputSpec output;
};

} // namespace mdem
