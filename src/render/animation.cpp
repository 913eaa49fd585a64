#include "render/animation.hpp"

#include "io/atomic_file.hpp"

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <system_error>
#include <vector>

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

extern char **environ;

namespace fs = std::filesystem;

namespace mdem {

namespace {

// Removes a path (file or directory tree) when it goes out of scope.
class Cleanup {
public:
    explicit Cleanup(fs::path p) : path_(std::move(p)) {}
    Cleanup(const Cleanup &) = delete;
    Cleanup &operator=(const Cleanup &) = delete;
    ~Cleanup() {
        std::error_code ec;
        fs::remove_all(path_, ec);
    }

private:
    fs::path path_;
};

// Runs argv[0] with the arguments, waits, returns its exit status (or -signal).
int run_program(const std::vector<std::string> &args) {
    std::vector<char *> argv;
    argv.reserve(args.size() + 1);
    for (const std::string &a : args)
        argv.push_back(const_cast<char *>(a.c_str()));
    argv.push_back(nullptr);
    pid_t pid = 0;
    const int rc = ::posix_spawn(&pid, argv[0], nullptr, nullptr, argv.data(), environ);
    if (rc != 0)
        throw RenderError("cannot start " + args[0] + ": " + std::generic_category().message(rc));
    int status = 0;
    while (::waitpid(pid, &status, 0) < 0)
        if (errno != EINTR)
            throw RenderError("waiting for " + args[0] + ": " +
                              std::generic_category().message(errno));
    if (WIFEXITED(status))
        return WEXITSTATUS(status);
    return WIFSIGNALED(status) ? -WTERMSIG(status) : -1;
}

std::string number(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.6g", v);
    return buf;
}

} // namespace

std::optional<fs::path> find_on_path(std::string_view program) {
    if (program.empty())
        return std::nullopt;
    if (program.find('/') != std::string_view::npos) {
        if (::access(std::string(program).c_str(), X_OK) == 0)
            return fs::path(program);
        return std::nullopt;
    }
    const char *path = std::getenv("PATH");
    const std::string dirs = path ? path : "/usr/local/bin:/usr/bin:/bin";
    std::size_t start = 0;
    for (;;) {
        const std::size_t colon = dirs.find(':', start);
        std::string dir = dirs.substr(start, colon == std::string::npos ? colon : colon - start);
        if (dir.empty())
            dir = ".";
        const fs::path candidate = fs::path(dir) / program;
        std::error_code ec;
        if (fs::is_regular_file(candidate, ec) && ::access(candidate.c_str(), X_OK) == 0)
            return candidate;
        if (colon == std::string::npos)
            return std::nullopt;
        start = colon + 1;
    }
}

void animate(std::span<const RenderFrame> frames, View view, const RenderScene &scene,
             const RenderOptions &options, const fs::path &out_path, double fps) {
    const std::optional<fs::path> ffmpeg = find_on_path("ffmpeg");
    if (!ffmpeg)
        throw RenderError(std::string(ffmpeg_missing_message));
    if (frames.empty())
        throw RenderError("animate " + out_path.string() + ": no frames to animate");
    if (out_path.filename().empty())
        throw IoError("cannot write '" + out_path.string() + "': not a file name");
    if (!(fps > 0.0)) {
        const double span = frames.back().time - frames.front().time;
        fps =
            frames.size() > 1 && span > 0.0 ? static_cast<double>(frames.size() - 1) / span : 10.0;
    }
    fps = std::clamp(fps, 1.0, 60.0);

    const fs::path parent = out_path.parent_path().empty() ? fs::path(".") : out_path.parent_path();
    const std::string pid = std::to_string(::getpid());
    const std::string name = out_path.filename().string();
    const fs::path dir = parent / ("." + name + ".frames." + pid);
    const fs::path tmp = parent / ("." + name + ".tmp." + pid + ".mp4");
    std::error_code ec;
    fs::remove_all(dir, ec);
    if (!fs::create_directories(dir, ec) || ec)
        throw IoError("cannot create the frame directory '" + dir.string() + "': " + ec.message());
    Cleanup frames_dir(dir);
    Cleanup tmp_file(tmp);

    for (std::size_t k = 0; k < frames.size(); ++k) {
        char file[32];
        std::snprintf(file, sizeof file, "frame_%06zu.png", k);
        render_view(frames[k], view, scene, options, dir / file);
    }
    const std::vector<std::string> args = {ffmpeg->string(),
                                           "-hide_banner",
                                           "-loglevel",
                                           "error",
                                           "-nostdin",
                                           "-y",
                                           "-framerate",
                                           number(fps),
                                           "-i",
                                           (dir / "frame_%06d.png").string(),
                                           "-vf",
                                           "pad=ceil(iw/2)*2:ceil(ih/2)*2",
                                           "-c:v",
                                           "libx264",
                                           "-pix_fmt",
                                           "yuv420p",
                                           "-movflags",
                                           "+faststart",
                                           "-f",
                                           "mp4",
                                           tmp.string()};
    const int status = run_program(args);
    if (status != 0)
        throw RenderError("ffmpeg failed (exit status " + std::to_string(status) + ") making " +
                          out_path.string());
    if (!fs::exists(tmp, ec) || fs::file_size(tmp, ec) == 0)
        throw RenderError("ffmpeg wrote no video for " + out_path.string());
    fs::rename(tmp, out_path, ec);
    if (ec)
        throw IoError("cannot write '" + out_path.string() + "': rename failed: " + ec.message());
}

} // namespace mdem
