// mdem, the Modified Distinct Element Method for the collapse of cliffs, banks and slopes, as a
// library: a Scenario (read, changed and written as TOML), a Simulation of it (stepped,
// observed, checkpointed, its state and records read), and the records a run produces.
// docs/api.md shows the whole interface, with a C++ and a Python example.
#pragma once

#include "mdem/assembly.hpp"
#include "mdem/errors.hpp"
#include "mdem/records.hpp"
#include "mdem/scenario.hpp"
#include "mdem/simulation.hpp"
#include "mdem/version.hpp"
#include "mdem/words.hpp"
