// A program that uses the installed library through its public headers only: it reads a
// scenario, changes a key, runs part of it, reads the state, writes a run directory and runs
// it to its end. It prints what it checked and exits 1 at the first check that fails.
#include <mdem/mdem.hpp>

#include <cmath>
#include <filesystem>
#include <iostream>
#include <set>
#include <string>

namespace {

int failures = 0;

void check(bool ok, const std::string &what) {
    std::cout << (ok ? "ok: " : "FAILED: ") << what << "\n";
    failures += ok ? 0 : 1;
}

} // namespace

int main(int argc, char **argv) {
    if (argc != 3) {
        std::cerr << "usage: consumer SCENARIO.toml OUT_DIR\n";
        return 2;
    }
    check(std::string(mdem::library_version()) ==
              std::string(mdem::version) + " (" + mdem::git_hash + ")",
          "the library's version is the headers' " + std::string(mdem::library_version()));

    mdem::Scenario sc = mdem::Scenario::load(argv[1], {"run.duration=0.04"});
    sc.set("bonds.dcr2", 1.05);
    check(std::get<double>(sc.get("bonds.dcr2")) == 1.05 && sc.bonds.dcr2 == 1.05,
          "set and get bonds.dcr2");
    try {
        sc.set("bonds.dcr2", "abc");
        check(false, "a bad value is refused");
    } catch (const mdem::ScenarioError &e) {
        check(std::string(e.what()) == "--set bonds.dcr2: expected a number, got 'abc'",
              std::string("a bad value is refused: ") + e.what());
    }

    mdem::Simulation sim(sc);
    check(sim.run_until(0.02) == mdem::RunEnd::finished && sim.steps() == 100,
          "run_until(0.02) takes 100 steps of 0.2 ms");
    check(std::abs(sim.time() - 0.02) < 1e-12, "the time is 0.02 s");
    const std::size_t n = sim.size();
    check(n > 0 && sim.x().size() == n && sim.z().size() == n && sim.radius().size() == n,
          std::to_string(n) + " disks in every view");
    const auto ids = sim.ids();
    check(std::set<std::int64_t>(ids.begin(), ids.end()).size() == n, "the ids are distinct");
    const std::size_t bonds = sim.bonds().size();
    check(bonds > 0 && bonds == sim.summary().bonds_intact,
          std::to_string(bonds) + " intact bonds, as the summary says");
    check(sim.timeseries().size() == 3, "a time-series row at 0, 0.01 and 0.02 s");

    const std::filesystem::path dir = argv[2];
    sim.write_run(dir, true);
    check(sim.run() == mdem::RunEnd::finished && sim.steps() == sim.total_steps(),
          "run() to the end, step " + std::to_string(sim.total_steps()));
    for (const char *file : {"scenario.toml", "summary.json", "final.csv", "timeseries.csv",
                             "cracks.csv", "checkpoint.bin", "particles.pvd"})
        check(std::filesystem::exists(dir / file), std::string("the run directory has ") + file);

    const mdem::Simulation again =
        mdem::Simulation::resume(dir / "scenario.toml", dir / "checkpoint.bin");
    check(again.steps() == sim.steps() && again.cracks().size() == sim.cracks().size() &&
              std::equal(again.x().begin(), again.x().end(), sim.x().begin()),
          "resumed from the directory's checkpoint: the same state");
    return failures == 0 ? 0 : 1;
}
