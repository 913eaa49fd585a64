// The library's interface (mdem/mdem.hpp) as a program uses it: a scenario read, changed and
// written; a simulation stepped in pieces, stopped and continued, observed, read through its
// views; and the run directory it writes, file for file the command line's.
#include "mdem/mdem.hpp"

#include "support/temp_dir.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <thread>

namespace mdem {
namespace {

const std::string examples = std::string(MDEM_SOURCE_DIR) + "/examples/";

std::string read(const std::filesystem::path &p) {
    std::ifstream in(p, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

// summary.json without the two figures of the machine (wall time and speed).
std::string without_timing(const std::string &summary) {
    std::istringstream in(summary);
    std::string out, line;
    while (std::getline(in, line))
        if (line.find("\"wall_seconds\"") == std::string::npos &&
            line.find("\"particle_steps_per_second\"") == std::string::npos)
            out += line + "\n";
    return out;
}

TEST(LibraryScenario, SetChecksAsTheCommandLineDoesAndLeavesItAsItWasOnError) {
    Scenario sc = Scenario::load(examples + "cliff_modified.toml");
    sc.set("bonds.dcr2", 1.05);
    EXPECT_EQ(sc.bonds.dcr2, 1.05);
    EXPECT_EQ(std::get<double>(sc.get("bonds.dcr2")), 1.05);
    sc.set("packing.method", "hex");
    EXPECT_EQ(sc.packing.method, PackingSpec::Method::hex);
    EXPECT_EQ(std::get<std::string>(sc.get("packing.method")), "hex");
    sc.set("bonds.enabled", false);
    EXPECT_FALSE(std::get<bool>(sc.get("bonds.enabled")));
    sc.set("packing.count", 500);
    EXPECT_EQ(std::get<std::int64_t>(sc.get("packing.count")), 500);

    const Scenario before = sc;
    const auto message = [&](auto &&change) {
        try {
            change();
        } catch (const ScenarioError &e) {
            return std::string(e.what());
        }
        return std::string("no error");
    };
    EXPECT_EQ(message([&] { sc.set("bonds.dcr2", "abc"); }),
              "--set bonds.dcr2: expected a number, got 'abc'");
    EXPECT_EQ(message([&] { sc.set("contact.kn", -5.0); }),
              "--set contact.kn: must be > 0 (got -5)");
    // A check across keys: a minimum radius above the maximum.
    EXPECT_EQ(
        message([&] { sc.set("packing.radius.min", 0.2); }).rfind("--set packing.radius.min", 0),
        0U);
    EXPECT_NE(message([&] { sc.set("bonds.nokey", 1.0); }).find("unknown key"), std::string::npos);
    EXPECT_NE(message([&] { (void)sc.get("bonds.nokey"); }).find("unknown key"), std::string::npos);
    EXPECT_EQ(sc, before);
}

TEST(LibraryScenario, KeysAndTomlRoundTrip) {
    const Scenario sc = Scenario::load(examples + "cliff_earthquake.toml", {"bonds.dcr2=1.07"});
    const std::vector<std::string> keys = Scenario::keys();
    EXPECT_NE(std::find(keys.begin(), keys.end(), "shaking.frequency"), keys.end());
    for (const std::string &k : keys)
        EXPECT_NO_THROW((void)sc.get(k)) << k;
    const Scenario back = Scenario::from_toml(sc.toml(), sc.path);
    EXPECT_EQ(back, sc);
}

// Counts what a Simulation calls, and when.
struct Recorder final : Observer {
    int starts = 0, finishes = 0, interruptions = 0;
    std::vector<std::uint64_t> frames, rows;
    void start(const Simulation &) override { ++starts; }
    void output(const Simulation &s, bool frame, bool row) override {
        if (frame)
            frames.push_back(s.steps());
        if (row)
            rows.push_back(s.steps());
    }
    void finish(const Simulation &) override { ++finishes; }
    void interrupted(const Simulation &) override { ++interruptions; }
};

Scenario short_bonded() {
    return Scenario::load(
        examples + "cliff_modified.toml",
        {"run.duration=0.2", "output.every=0.05", "output.timeseries_every=0.02"});
}

TEST(LibrarySimulation, SteppedInPiecesItIsTheSameRunAsInOne) {
    Simulation whole(short_bonded());
    ASSERT_EQ(whole.run(), RunEnd::finished);

    Simulation pieces(short_bonded());
    Recorder rec;
    pieces.add_observer(rec);
    const double *x = pieces.x().data();
    EXPECT_EQ(pieces.step(), RunEnd::finished);
    EXPECT_EQ(pieces.steps(), 1U);
    EXPECT_EQ(pieces.step(99), RunEnd::finished);
    EXPECT_EQ(pieces.run_until(0.1), RunEnd::finished); // step 500
    EXPECT_EQ(pieces.steps(), 500U);
    EXPECT_EQ(pieces.run_until(0.05), RunEnd::finished); // already past: nothing
    EXPECT_EQ(pieces.steps(), 500U);
    const std::size_t mark = pieces.crack_count();
    EXPECT_EQ(rec.finishes, 0);
    EXPECT_EQ(pieces.run_until(0.2), RunEnd::finished);
    EXPECT_EQ(rec.finishes, 1);      // the run's end reached
    EXPECT_EQ(pieces.x().data(), x); // the views are of the state itself

    EXPECT_EQ(rec.starts, 1);
    EXPECT_EQ(rec.frames, (std::vector<std::uint64_t>{250, 500, 750, 1000}));
    EXPECT_EQ(rec.rows.size(), 10U);
    EXPECT_EQ(pieces.timeseries().size(), 11U); // with the row of t = 0
    const auto a = whole.x(), b = pieces.x();
    EXPECT_TRUE(std::equal(a.begin(), a.end(), b.begin()));
    EXPECT_EQ(whole.cracks().size(), pieces.cracks().size());
    EXPECT_EQ(pieces.cracks_since(mark).size(), pieces.cracks().size() - mark);
    EXPECT_EQ(pieces.summary().bonds_intact, whole.summary().bonds_intact);
    // The steps and the wall time of the stepping, counted before the end wrote its summary.
    EXPECT_EQ(whole.steps_run(), 1000U);
    EXPECT_EQ(pieces.steps_run(), 1000U);
    EXPECT_GT(whole.summary().wall_seconds, 0.0);
    EXPECT_GT(whole.summary().particle_steps_per_second, 0.0);
    EXPECT_EQ(pieces.bonds().size(), whole.summary().bonds_intact);
    EXPECT_GT(pieces.cracks().size(), 0U);
}

TEST(LibrarySimulation, AStopFromAnotherThreadEndsAWholeStepAndTheRunContinues) {
    Simulation whole(short_bonded());
    ASSERT_EQ(whole.run(), RunEnd::finished);

    Simulation sim(short_bonded());
    Recorder rec;
    sim.add_observer(rec);
    std::atomic<bool> stepping{false};
    std::thread stopper([&] {
        while (!stepping.load())
            std::this_thread::yield();
        sim.request_stop();
    });
    // The progress report of step 256 waits for the other thread's request; the run sees it
    // at the end of the next step.
    RunControl control;
    control.progress = [&](const Simulation &s, double) {
        stepping.store(true);
        while (!s.stop_requested())
            std::this_thread::yield();
    };
    const RunEnd end = sim.run(control);
    stopper.join();
    ASSERT_EQ(end, RunEnd::stop_requested);
    EXPECT_EQ(sim.steps(), 257U);
    EXPECT_EQ(rec.interruptions, 1);
    EXPECT_FALSE(sim.stop_requested()); // the stop was taken
    EXPECT_EQ(sim.run(), RunEnd::finished);
    const auto a = whole.x(), b = sim.x();
    EXPECT_TRUE(std::equal(a.begin(), a.end(), b.begin()));
    EXPECT_EQ(rec.finishes, 1);
}

// The files under `dir`, relative to it, sorted.
std::vector<std::string> files_under(const std::filesystem::path &dir) {
    std::vector<std::string> names;
    for (const auto &e : std::filesystem::recursive_directory_iterator(dir))
        if (!e.is_directory())
            names.push_back(std::filesystem::relative(e.path(), dir).string());
    std::sort(names.begin(), names.end());
    return names;
}

// Whether two run directories hold the same files with the same bytes, but for summary.json's
// wall time and speed.
void expect_same_run(const std::filesystem::path &a, const std::filesystem::path &b) {
    const std::vector<std::string> names = files_under(a);
    ASSERT_EQ(names, files_under(b));
    EXPECT_GT(names.size(), 10U);
    for (const std::string &n : names) {
        const std::string fa = read(a / n), fb = read(b / n);
        if (n == "summary.json")
            EXPECT_EQ(without_timing(fa), without_timing(fb));
        else
            EXPECT_TRUE(fa == fb) << n << " differs";
    }
}

const std::vector<std::string> short_sets = {"run.duration=0.2", "output.every=0.1",
                                             "output.checkpoint_every=0.1"};

std::filesystem::path cli_run(const testing::TempDir &tmp, const std::string &name) {
    std::string cmd = std::string(MDEM_BINARY) + " run " + examples + "cliff_modified.toml -q -o " +
                      (tmp / name).string();
    for (const std::string &s : short_sets)
        cmd += " --set " + s;
    EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
    return tmp / name;
}

TEST(LibrarySimulation, WriteRunAtTheStartIsTheCommandLinesDirectory) {
    testing::TempDir tmp;
    const auto cli = cli_run(tmp, "cli");
    Simulation sim(Scenario::load(examples + "cliff_modified.toml", short_sets));
    sim.write_run(tmp / "lib");
    EXPECT_THROW(sim.write_run(tmp / "lib"), ScenarioError); // not over a run without asking
    ASSERT_EQ(sim.run(), RunEnd::finished);
    expect_same_run(cli, tmp / "lib");
    for (const auto &dir : {cli, tmp / "lib"})
        EXPECT_EQ(read(dir / "summary.json").find("\"wall_seconds\": 0.0,"), std::string::npos)
            << dir << ": the summary's wall time was written before it was counted";
}

TEST(LibrarySimulation, ARunDirectoryLeftMidwayIsContinuedByTheCommandLine) {
    testing::TempDir tmp;
    const auto cli = cli_run(tmp, "cli");
    {
        Simulation sim(Scenario::load(examples + "cliff_modified.toml", short_sets));
        sim.write_run(tmp / "lib");
        ASSERT_EQ(sim.run_until(0.15), RunEnd::finished); // its checkpoint of t = 0.1 stays
    }
    const std::string cmd = std::string(MDEM_BINARY) + " run -q --resume " + (tmp / "lib").string();
    ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
    expect_same_run(cli, tmp / "lib");
}

} // namespace
} // namespace mdem
