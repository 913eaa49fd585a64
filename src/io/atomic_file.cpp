// AtomicFileWriter with POSIX calls, so that every step (open, each write, fsync, close,
// rename) is checked and reported with errno. Owns no formats.
#include "io/atomic_file.hpp"

#include <cerrno>
#include <cstring>
#include <string>
#include <system_error>

#include <fcntl.h>
#include <unistd.h>

namespace mdem {

namespace {

[[noreturn]] void throw_error(const std::filesystem::path &path, std::string_view what, int err) {
    throw IoError("cannot write '" + path.string() + "': " + std::string(what) + ": " +
                  std::generic_category().message(err));
}

} // namespace

AtomicFileWriter::AtomicFileWriter(std::filesystem::path path) : path_(std::move(path)) {
    const std::filesystem::path name = path_.filename();
    if (name.empty() || name == "." || name == "..")
        throw IoError("cannot write '" + path_.string() + "': not a file name");
    tmp_ = path_.parent_path() / ("." + name.string() + ".tmp." + std::to_string(::getpid()));
    fd_ = ::open(tmp_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd_ < 0) // nothing was created, and an existing file of that name is not ours
        throw_error(path_, "cannot create temporary file '" + tmp_.string() + "'", errno);
}

AtomicFileWriter::~AtomicFileWriter() {
    discard();
}

void AtomicFileWriter::discard() noexcept {
    if (fd_ < 0)
        return;
    ::close(fd_);
    fd_ = -1;
    ::unlink(tmp_.c_str());
}

void AtomicFileWriter::fail(std::string_view what, int err) {
    discard();
    throw_error(path_, what, err);
}

void AtomicFileWriter::write(std::string_view bytes) {
    if (fd_ < 0)
        throw IoError("cannot write '" + path_.string() + "': the file is already closed");
    if (bytes.empty())
        return; // an empty view may have no data pointer at all
    size_ += bytes.size();
    if (used_ + bytes.size() > buffer_size) {
        flush();
        if (bytes.size() >= buffer_size) {
            write_through(bytes);
            return;
        }
    }
    if (!buffer_)
        buffer_ = std::make_unique_for_overwrite<char[]>(buffer_size);
    std::memcpy(buffer_.get() + used_, bytes.data(), bytes.size());
    used_ += bytes.size();
}

void AtomicFileWriter::flush() {
    const std::size_t n = used_;
    used_ = 0;
    write_through(std::string_view(buffer_.get(), n));
}

void AtomicFileWriter::write_through(std::string_view bytes) {
    const char *data = bytes.data();
    std::size_t left = bytes.size();
    while (left > 0) {
        const ssize_t n = ::write(fd_, data, left);
        if (n < 0) {
            if (errno == EINTR)
                continue;
            fail("write failed", errno);
        }
        data += n;
        left -= static_cast<std::size_t>(n);
    }
}

void AtomicFileWriter::commit() {
    if (fd_ < 0)
        throw IoError("cannot write '" + path_.string() + "': the file is already closed");
    flush();
    buffer_.reset();
    if (::fsync(fd_) != 0)
        fail("fsync failed", errno);
    const int rc = ::close(fd_);
    const int close_err = errno;
    fd_ = -1;
    if (rc != 0) {
        ::unlink(tmp_.c_str());
        throw_error(path_, "close failed", close_err);
    }
    if (::rename(tmp_.c_str(), path_.c_str()) != 0) {
        const int err = errno;
        ::unlink(tmp_.c_str());
        throw_error(path_, "cannot rename temporary file into place", err);
    }

    // Make the rename itself durable. Some file systems cannot fsync a directory; the file
    // is in place and complete either way, so a failure here is not an error.
    const std::filesystem::path dir = path_.parent_path().empty() ? "." : path_.parent_path();
    const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (dfd >= 0) {
        (void)::fsync(dfd);
        ::close(dfd);
    }
}

void write_file_atomic(const std::filesystem::path &path, std::string_view content) {
    AtomicFileWriter out(path);
    out.write(content);
    out.commit();
}

} // namespace mdem
