#include "tessera/io/InputFile.hpp"

#include "tessera/core/Error.hpp"
#include "tessera/core/Memory.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace tessera {

namespace {

// Closes the descriptor it owns.
class FileDescriptor {
public:
    explicit FileDescriptor(int fd) : fd_(fd) {}
    ~FileDescriptor() {
        if (fd_ >= 0) {
            ::close(fd_);
        }
    }
    FileDescriptor(const FileDescriptor&) = delete;
    FileDescriptor& operator=(const FileDescriptor&) = delete;
    int get() const { return fd_; }

private:
    int fd_;
};

}  // namespace

std::string readInputFile(const std::string& path, const InputKind& kind) {
    const std::string name = readable(path);  // a path written by a file may be anything
    // O_NONBLOCK: opening a FIFO for reading returns at once instead of waiting for a writer; the
    // descriptor is then refused below, as is anything that is not a regular file.
    const FileDescriptor file(::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC));
    if (file.get() < 0) {
        const int error = errno;
        if (error == ENOENT || error == ENOTDIR) {
            throw inputError(name, "", "no such file");
        }
        if (error == EACCES || error == EPERM) {
            throw inputError(name, "", "cannot be read (permission denied)");
        }
        throw inputError(name, "", std::string("cannot be opened: ") + std::strerror(error));
    }
    struct stat status {};
    if (::fstat(file.get(), &status) != 0) {
        throw inputError(name, "", std::string("cannot be read: ") + std::strerror(errno));
    }
    if (S_ISDIR(status.st_mode)) {
        throw inputError(name, "", std::string("is a folder, not ") + kind.noun);
    }
    if (!S_ISREG(status.st_mode)) {
        throw inputError(name, "", std::string("is a device, a FIFO or a socket, not ") + kind.noun);
    }
    const auto size = static_cast<std::uint64_t>(status.st_size);
    if (size > kind.maxBytes) {
        throw inputError(name, "", "is " + std::to_string(size) + " bytes, more than " + kind.noun +
                                       " may be (" + humanBytes(static_cast<double>(kind.maxBytes)) + ")");
    }
    // A regular file's size is known: read exactly that many bytes, so that a file growing while it
    // is read cannot make the read endless, and one shrinking is reported rather than cut short.
    std::string bytes(static_cast<std::size_t>(size), '\0');
    std::size_t done = 0;
    while (done < bytes.size()) {
        const ssize_t got = ::read(file.get(), bytes.data() + done, bytes.size() - done);
        if (got < 0 && errno == EINTR) {
            continue;
        }
        if (got < 0) {
            const int error = errno;
            throw inputError(name, "", error == EISDIR ? std::string("is a folder, not ") + kind.noun
                                                       : std::string("read error: ") + std::strerror(error));
        }
        if (got == 0) {
            throw inputError(name, "", "became shorter while it was read (" + std::to_string(done) + " of " +
                                           std::to_string(size) + " bytes)");
        }
        done += static_cast<std::size_t>(got);
    }
    return bytes;
}

}  // namespace tessera
