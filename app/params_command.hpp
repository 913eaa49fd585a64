// The `mdem params` command: the paper's section 3 as a tool. From the ground's density,
// wave speeds, friction coefficient, cohesion, particle radius and void ratio it prints the
// bond parameters (k_cn, k_cs, phi, C_DEM) with their units and equations, the wave speeds
// the springs give back as a check, and on request writes them as a scenario's [bonds]
// table. The arithmetic is core/parameters.hpp; this file parses, checks, prints, writes.
#pragma once

namespace CLI {
class App;
}

namespace mdem::app {

// Registers the subcommand `params` on cli and returns it. The subcommand's callback does
// the work when it was given, and stores its exit code in exit_code, which must outlive
// the parse: 0 done; 1 the TOML file could not be written; 2 bad input (nothing written).
CLI::App *add_params_command(CLI::App &cli, int &exit_code);

} // namespace mdem::app
