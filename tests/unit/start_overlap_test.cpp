// The warning for a packing file that does not start at rest: two disks pressed into each
// other, or a disk into the floor, by more than start_overlap_warn_fraction of the radius.
#include "scenario/builder.hpp"
#include "scenario/scenario_loader.hpp"

#include "io/atomic_file.hpp"
#include "support/temp_dir.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace mdem {
namespace {

using testing::TempDir;

// The warnings of building the world of a scenario reading `csv` on a flat floor.
std::vector<std::string> start_warnings(const TempDir &dir, const std::string &csv,
                                        const std::vector<std::string> &sets = {}) {
    const auto file = dir / "packing.csv";
    write_file_atomic(file, csv);
    std::vector<std::string> all = {"packing.method=file", "packing.file=" + file.string(),
                                    "packing.width=4", "box.remove=none", "run.dt=1e-5"};
    all.insert(all.end(), sets.begin(), sets.end());
    const Scenario s = scenario_from_string("", "overlap.toml", all);
    return build_world(s, make_assembly(s)).warnings;
}

TEST(StartOverlap, TwoDisksOverlappingByTenPerCentAreNamed) {
    TempDir dir;
    // Radii 0.1 and 0.12, centres 0.21 apart: 10 mm, 10 % of the smaller radius, the middle
    // of the overlap at x = 1.005 + 0.1 - 0.005.
    const auto w = start_warnings(dir, "x,z,r\n2.5,0.5,0.1\n1.005,0.5,0.1\n1.215,0.5,0.12\n");
    ASSERT_EQ(w.size(), 1U);
    EXPECT_EQ(w[0],
              (dir / "packing.csv").string() +
                  ": the disks with ids 1 and 2 overlap by 10 mm, 10 % of the smaller radius, at "
                  "(1.1, 0.5), the deepest overlap of the packing (more than 8 %): the run "
                  "starts with stored elastic energy");
}

TEST(StartOverlap, ADiskSunkIntoTheFlatFloorIsNamed) {
    TempDir dir;
    const auto w = start_warnings(dir, "x,z,r\n1,0.085,0.1\n2,0.1,0.1\n");
    ASSERT_EQ(w.size(), 1U);
    EXPECT_NE(
        w[0].find(
            "the disk with id 0 sinks into the floor by 15 mm, 15 % of its radius, at (1, 0)"),
        std::string::npos)
        << w[0];
}

TEST(StartOverlap, ADiskSunkIntoAGrainOfTheRoughFloorIsNamed) {
    TempDir dir;
    // The grains: radius 0.1, centres at z = 0 and x = 0.1, 0.3, ...
    const auto w = start_warnings(dir, "x,z,r\n0.1,0.18,0.1\n2,0.3,0.1\n",
                                  {"box.floor=rough", "box.floor_grain_radius=0.1"});
    ASSERT_EQ(w.size(), 1U);
    EXPECT_NE(w[0].find("the disk with id 0 sinks into a grain of the rough floor by 20 mm, 20 % "
                        "of the smaller radius, at (0.1, 0.09)"),
              std::string::npos)
        << w[0];
}

TEST(StartOverlap, OverlapsOfAPackingAtRestGiveNoWarning) {
    TempDir dir;
    // 5 % between two disks and 5 % into the floor: below the bound.
    EXPECT_TRUE(start_warnings(dir, "x,z,r\n1,0.095,0.1\n1.195,0.1,0.1\n").empty());
}

TEST(StartOverlap, TheExamplePackingGivesNoWarning) {
    // examples/cliff_packing.csv, settled under gravity on the rough floor: its deepest
    // overlap, 4.8 % of the smaller radius (disks 80 and 111), is that of disks at rest.
    const std::string ex = std::string(MDEM_SOURCE_DIR) + "/examples/";
    for (const char *name : {"cliff_conventional.toml", "bank45.toml"}) {
        const Scenario s = load_scenario(ex + name);
        ASSERT_EQ(s.packing.method, PackingSpec::Method::file) << name;
        EXPECT_TRUE(build_world(s, make_assembly(s)).warnings.empty()) << name;
    }
}

} // namespace
} // namespace mdem
