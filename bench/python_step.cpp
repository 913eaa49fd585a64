// mdem_bench_python_step: the C++ half of the Python comparison (python_ratio.sh). Builds a
// scenario (a file and `key=value` overrides), then times Simulation::run() to its end, no
// output, and prints one JSON line: disks (mobile), steps, seconds, particle-steps per second.
// python_step.py does the same through the package mdem.
#include "mdem/mdem.hpp"

#include <chrono>
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

int main(int argc, char **argv) {
    if (argc < 2) {
        std::fprintf(stderr, "usage: mdem_bench_python_step SCENARIO [KEY=VALUE...]\n");
        return 2;
    }
    try {
        const std::vector<std::string> sets(argv + 2, argv + argc);
        mdem::Simulation sim(mdem::Scenario::load(argv[1], sets));
        const auto t0 = std::chrono::steady_clock::now();
        sim.run();
        const double s =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        const mdem::Summary f = sim.summary();
        std::printf("{\"disks\": %zu, \"steps\": %llu, \"seconds\": %.6f, \"rate\": %.1f}\n",
                    f.particles, static_cast<unsigned long long>(f.steps), s,
                    static_cast<double>(f.particles) * static_cast<double>(f.steps) / s);
    } catch (const std::exception &e) {
        std::fprintf(stderr, "mdem_bench_python_step: %s\n", e.what());
        return 2;
    }
    return 0;
}
