// The `mdem render` command: pictures of a finished run as in the paper's figures. It reads
// the run directory (VTK frames, cracks.csv, timeseries.csv, scenario.toml for the box),
// draws the chosen views at the frames nearest to the chosen times, the time-series charts
// on request, and with --animate an MP4 per view (ffmpeg). The drawing is mdem_render; this
// file parses, checks, picks the frames and names the files.
#pragma once

#include "mdem/scenario.hpp"
#include "render/renderer.hpp"

#include <string>

namespace CLI {
class App;
}

namespace mdem::app {

// Registers the subcommand `render` on cli and returns it. Its callback does the work and
// stores the exit code in exit_code, which must outlive the parse: 0 done; 1 failed while
// writing (or ffmpeg missing or failing); 2 bad input (nothing written).
CLI::App *add_render_command(CLI::App &cli, int &exit_code);

} // namespace mdem::app
