// Animations: every frame of a run drawn in one view, encoded by ffmpeg (found on PATH) as
// an MP4 (H.264, yuv420p, even dimensions). Without ffmpeg it fails with a clear message;
// it never skips silently.
#pragma once

#include "render/renderer.hpp"

#include <filesystem>
#include <optional>
#include <span>
#include <string_view>

namespace mdem {

// The full path of an executable of that name on PATH, if any.
std::optional<std::filesystem::path> find_on_path(std::string_view program);

// The message of the error when ffmpeg is missing.
inline constexpr std::string_view ffmpeg_missing_message =
    "ffmpeg not found: install it (apt-get install ffmpeg) or render stills only";

// Renders frames in `view` to PNGs in a temporary directory beside out_path, runs ffmpeg on
// them and renames its result to out_path; the temporary files are removed in every case.
// fps <= 0: real time (one second of video per simulated second, from the frame spacing),
// clamped to [1, 60] frames per second. Throws RenderError (ffmpeg missing or failing, no
// frames) or IoError.
void animate(std::span<const RenderFrame> frames, View view, const RenderScene &scene,
             const RenderOptions &options, const std::filesystem::path &out_path, double fps = 0.0);

} // namespace mdem
