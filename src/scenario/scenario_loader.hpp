// Reading, checking and writing scenarios. A scenario starts from the defaults of
// scenario.hpp (Table 1 of the paper), is overridden by a TOML file, then by command-line
// `--set key.path=value` pairs. Every value is checked as it is read; any problem is one
// ScenarioError whose message names the file (or the `--set` pair), the key and the problem.
// The format is described in docs/scenario.md.
#pragma once

#include "mdem/errors.hpp"

#include "mdem/scenario.hpp"

#include <cstddef>
#include <stdexcept>
#include <string>
#include <vector>

namespace mdem {

// Scenario files larger than this are refused.
inline constexpr std::size_t max_scenario_file_bytes = std::size_t{1} << 20;

// Reads the TOML file at `path`, then applies `overrides` ("key.path=value" each) in order.
// Overrides set scalar keys only; probes ([[probe]] entries) come from the file.
// A relative packing.file is resolved against the directory of `path` (against the working
// directory when it comes from an override) and stored as an absolute path.
// Throws ScenarioError.
Scenario load_scenario(const std::string &path, const std::vector<std::string> &overrides = {});

// As load_scenario, from TOML text. `source_name` stands for the file in messages, fills
// Scenario::path and Scenario::name (its stem), and its directory is the base of a relative
// packing.file. Throws ScenarioError.
Scenario scenario_from_string(const std::string &toml_text, const std::string &source_name,
                              const std::vector<std::string> &overrides = {});

// The fully resolved scenario as TOML text: every table and key, defaults filled, then one
// [[probe]] entry per probe in order (with the keys of its form), numbers written so that they
// read back exactly. scenario_from_string of the result gives the same
// values.
std::string scenario_to_toml(const Scenario &s);

} // namespace mdem
