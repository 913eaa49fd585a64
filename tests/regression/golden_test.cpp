// Golden states: a hash of the final state of fixed scenarios, kept in golden_hashes.txt.
// Any change to the results, on purpose or not, shows here. After a deliberate change of
// the physics or of the order of floating-point sums, regenerate the file with
// tools/regen_golden.sh (it runs this test with MDEM_REGEN_GOLDEN=tools/regen_golden.sh) and
// say so in the commit, with the physics check of docs/validation.md. With MDEM_REGEN_GOLDEN
// set to anything else (left in a shell's environment, say), or under CI, the test fails:
// a run of the suite never rewrites the file, and never passes without comparing.
#include "run/simulation_impl.hpp"
#include "scenario/scenario_loader.hpp"
#include "support/skip.hpp"
#include "support/state_hash.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <string>

namespace mdem {
namespace {

const std::string golden_file =
    std::string(MDEM_SOURCE_DIR) + "/tests/regression/golden_hashes.txt";

std::uint64_t hash_state(const World &w) {
    return hash_state(w.particles, w.bonds().bonds());
}

// The scenarios: an example file with overrides, run by the library's run (the CLI's) to
// its (shortened) end.
std::uint64_t run(const std::string &example, const std::vector<std::string> &sets) {
    Simulation sim(load_scenario(std::string(MDEM_SOURCE_DIR) + "/examples/" + example, sets));
    EXPECT_EQ(sim.run(), RunEnd::finished) << example;
    return hash_state(world_of(sim));
}

std::map<std::string, std::string> read_golden() {
    std::map<std::string, std::string> out;
    std::ifstream in(golden_file);
    std::string line;
    while (std::getline(in, line)) {
        if (line.empty() || line[0] == '#')
            continue;
        std::istringstream fields(line);
        std::string name, value;
        fields >> name >> value;
        out[name] = value;
    }
    return out;
}

std::string hex(std::uint64_t v) {
    std::ostringstream o;
    o << std::hex << v;
    return o.str();
}

TEST(Golden, FixedScenariosEndInTheirRecordedStates) {
    const std::map<std::string, std::uint64_t> got = {
        {"case_a_0.5s", run("cliff_conventional.toml", {"run.duration=0.5"})},
        {"case_b_0.5s", run("cliff_modified.toml", {"run.duration=0.5"})},
        {"case_c_0.5s", run("cliff_earthquake.toml", {"run.duration=0.5", "shaking.frequency=2"})},
    };
    if (const char *regen = std::getenv("MDEM_REGEN_GOLDEN")) {
        ASSERT_EQ(std::string(regen), "tools/regen_golden.sh")
            << "MDEM_REGEN_GOLDEN is set: only tools/regen_golden.sh rewrites " << golden_file
            << "; unset it to run the comparison";
        ASSERT_FALSE(mdem::testing::under_ci())
            << "CI compares the golden hashes, it never rewrites them";
        std::ofstream out(golden_file);
        out << "# name hash: tools/regen_golden.sh writes this file\n";
        for (const auto &[name, h] : got)
            out << name << " " << hex(h) << "\n";
        out.close();
        ASSERT_TRUE(out) << "cannot write " << golden_file;
        std::cout << "regenerated " << golden_file << "\n";
        return;
    }
    const auto golden = read_golden();
    for (const auto &[name, h] : got) {
        ASSERT_TRUE(golden.count(name)) << name << " is not in " << golden_file;
        EXPECT_EQ(hex(h), golden.at(name)) << name;
    }
}

} // namespace
} // namespace mdem
