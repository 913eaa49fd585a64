// The mdem command line: parses options with CLI11 and hands them to the commands.
#include "mdem/version.hpp"
#include "newmark_command.hpp"
#include "parallel/transport.hpp"
#include "params_command.hpp"
#include "render_command.hpp"
#include "run_driver.hpp"

#include <CLI/CLI.hpp>

#include <iostream>

int main(int argc, char **argv) {
    // Started by mpirun: the processes' messaging, for `run` (parallel/transport.hpp).
    const mdem::ProcessGroup processes(argc, argv);
    CLI::App cli{"mdem: Modified Distinct Element Method for the collapse of cliffs, banks and "
                 "slopes.\n"
                 "Disks with frictional contacts, run from a TOML scenario file.\n\n"
                 "  mdem pack examples/cliff_packing.toml -o cliff.csv   make a packing once\n"
                 "  mdem run examples/cliff_conventional.toml            run a scenario\n"
                 "  mdem run cliff.toml --set contact.friction_deg=20 --set run.duration=2\n\n"
                 "The scenario keys are listed in docs/scenario.md.",
                 "mdem"};
    cli.set_version_flag("--version",
                         std::string("mdem ") + mdem::version + " (" + mdem::git_hash + ")");
    cli.require_subcommand(1);

    mdem::app::RunOptions run;
    auto *run_cmd = cli.add_subcommand("run", "Run a scenario and write its results directory");
    auto *scenario_opt = run_cmd->add_option("scenario", run.scenario, "Scenario file (TOML)");
    run_cmd
        ->add_option("--resume", run.resume,
                     "Continue an interrupted run from the checkpoint in its directory")
        ->excludes(scenario_opt);
    run_cmd
        ->add_option("--stop-at", run.stop_at,
                     "Stop at this simulated time (s) as if interrupted, leaving a checkpoint")
        ->group("");
    run_cmd->add_option("-o,--out", run.out_dir,
                        "Results directory (default: output.dir, else runs/<scenario name>)");
    run_cmd->add_option("--set", run.sets,
                        "Override a scenario key, e.g. --set contact.friction_deg=20 "
                        "(repeatable)");
    run_cmd->add_flag("--force", run.force,
                      "Run even if run.dt is above the stability limit, or the estimated "
                      "memory or output does not fit");
    run_cmd->add_flag("--overwrite", run.overwrite, "Replace an existing results directory");
    run_cmd->add_flag("--profile", run.profile, "Print the time spent in each stage of a step");
    run_cmd
        ->add_option("--threads", run.threads,
                     "Threads (default: all cores); results are the same for any number")
        ->check(CLI::NonNegativeNumber);
    run_cmd
        ->add_option("--processors", run.processors,
                     "Under mpirun: the pieces PX,PZ of the domain along x and z (PX * PZ = the "
                     "processes; default: slabs along x, a grid where the domain is tall)")
        ->delimiter(',')
        ->expected(2)
        ->check(CLI::PositiveNumber);
    run_cmd->add_flag("-q,--quiet", run.quiet, "Print nothing but warnings and errors");

    mdem::app::PackOptions pack;
    auto *pack_cmd = cli.add_subcommand(
        "pack", "Build the scenario's packing (deposit and settle) and save it as CSV");
    pack_cmd->add_option("scenario", pack.scenario,
                         "Scenario file (TOML); with --settle, the defaults if none");
    pack_cmd->add_option("--settle", pack.settle,
                         "Settle this assembly CSV under gravity in the scenario's closed box "
                         "(packing.relax), instead of building the scenario's packing");
    pack_cmd->add_option("-o,--out", pack.out_file, "Assembly CSV to write (x,z,r,vx,vz,omega)")
        ->required();
    pack_cmd->add_option("--set", pack.sets, "Override a scenario key (repeatable)");
    pack_cmd->add_flag("--force", pack.force,
                       "Deposit even if run.dt is above the stability estimate");
    pack_cmd->add_flag("--overwrite", pack.overwrite, "Replace an existing file");
    pack_cmd->add_flag("-q,--quiet", pack.quiet, "Print nothing but errors");

    int params_exit = 0; // set by the params subcommand's callback during parse
    auto *params_cmd = mdem::app::add_params_command(cli, params_exit);
    int render_exit = 0; // set by the render subcommand's callback during parse
    auto *render_cmd = mdem::app::add_render_command(cli, render_exit);
    int newmark_exit = 0; // set by the newmark subcommand's callback during parse
    auto *newmark_cmd = mdem::app::add_newmark_command(cli, newmark_exit);

    try {
        cli.parse(argc, argv);
    } catch (const CLI::ParseError &e) {
        const int code = cli.exit(e);
        return code == 0 ? 0 : 2;
    }
    if (params_cmd->parsed())
        return params_exit;
    if (render_cmd->parsed())
        return render_exit;
    if (newmark_cmd->parsed())
        return newmark_exit;
    if (run_cmd->parsed()) {
        if (run.scenario.empty() && run.resume.empty()) {
            std::cerr << "mdem: error: run: give a scenario file, or --resume RUN_DIR\n";
            return 2;
        }
        return mdem::app::run_command(run);
    }
    if (pack.scenario.empty() && pack.settle.empty()) {
        std::cerr << "mdem: error: pack: give a scenario file, or --settle FILE\n";
        return 2;
    }
    return mdem::app::pack_command(pack);
}
