// Implementation of write_file_atomic with POSIX calls, so that every step (open, each
// write, fsync, close, rename) is checked and reported with errno. Owns no formats.
#include "io/atomic_file.hpp"

#include <cerrno>
#include <string>
#include <system_error>

#include <fcntl.h>
#include <unistd.h>

namespace mdem {

namespace {

[[noreturn]] void fail(const std::filesystem::path &path, std::string_view what, int err) {
    throw IoError("cannot write '" + path.string() + "': " + std::string(what) + ": " +
                  std::generic_category().message(err));
}

// Closes the descriptor and removes the temporary file unless released.
class TempFile {
public:
    explicit TempFile(std::filesystem::path tmp) : path_(std::move(tmp)) {}
    TempFile(const TempFile &) = delete;
    TempFile &operator=(const TempFile &) = delete;
    ~TempFile() {
        if (fd_ >= 0)
            ::close(fd_);
        if (!released_)
            ::unlink(path_.c_str());
    }
    const std::filesystem::path &path() const { return path_; }
    int fd() const { return fd_; }
    void set_fd(int fd) { fd_ = fd; }
    // Closes the descriptor, returning close()'s errno or 0.
    int close() {
        const int rc = ::close(fd_);
        fd_ = -1;
        return rc == 0 ? 0 : errno;
    }
    void release() { released_ = true; }

private:
    std::filesystem::path path_;
    int fd_ = -1;
    bool released_ = false;
};

} // namespace

void write_file_atomic(const std::filesystem::path &path, std::string_view content) {
    const std::filesystem::path name = path.filename();
    if (name.empty() || name == "." || name == "..")
        throw IoError("cannot write '" + path.string() + "': not a file name");
    const std::string tmp_name = "." + name.string() + ".tmp." + std::to_string(::getpid());
    TempFile tmp(path.parent_path() / tmp_name);

    const int fd = ::open(tmp.path().c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd < 0) {
        const int err = errno;
        tmp.release(); // nothing was created, and an existing file of that name is not ours
        fail(path, "cannot create temporary file '" + tmp.path().string() + "'", err);
    }
    tmp.set_fd(fd);

    const char *data = content.data();
    std::size_t left = content.size();
    while (left > 0) {
        const ssize_t n = ::write(fd, data, left);
        if (n < 0) {
            if (errno == EINTR)
                continue;
            fail(path, "write failed", errno);
        }
        data += n;
        left -= static_cast<std::size_t>(n);
    }
    if (::fsync(fd) != 0)
        fail(path, "fsync failed", errno);
    if (const int err = tmp.close(); err != 0)
        fail(path, "close failed", err);
    if (::rename(tmp.path().c_str(), path.c_str()) != 0)
        fail(path, "cannot rename temporary file into place", errno);
    tmp.release();

    // Make the rename itself durable. Some file systems cannot fsync a directory; the file
    // is in place and complete either way, so a failure here is not an error.
    const std::filesystem::path dir = path.parent_path().empty() ? "." : path.parent_path();
    const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (dfd >= 0) {
        (void)::fsync(dfd);
        ::close(dfd);
    }
}

} // namespace mdem
