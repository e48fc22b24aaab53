#include "tessera/io/AtomicFile.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <climits>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <vector>

namespace tessera {

namespace fs = std::filesystem;

namespace {

std::string systemError() {
    return std::strerror(errno);
}

// What a message calls the file at `path`.
std::string cannotWrite(const std::string& path) {
    return "cannot write " + quotedText(path) + ": ";
}

// The longest file name the folder's file system takes (NAME_MAX, 255 on Linux's file systems).
std::size_t longestName(const fs::path& folder) {
    const long longest = ::pathconf(folder.c_str(), _PC_NAME_MAX);
    return longest > 0 ? static_cast<std::size_t>(longest) : NAME_MAX;
}

// The bytes of a temporary name's own: "." before the name, ".tmp-XXXXXX" after it.
constexpr std::size_t temporaryNameExtra = 1 + 11;

// Bytes written per write(2) where a stop may be requested between them: at the 100 MB/s of a
// slow disk, a check every tenth of a second.
constexpr std::size_t cancellablePiece = std::size_t{8} << 20;

}  // namespace

void checkFileWritable(const std::string& path, ExitCode code) {
    const fs::path target(path);
    const fs::path folder = target.parent_path().empty() ? fs::path(".") : target.parent_path();
    std::error_code ec;
    if (!fs::is_directory(folder, ec)) {
        throw Error(code, cannotWrite(path) + "folder " + quotedText(folder.string()) + " does not exist");
    }
    const std::size_t nameBytes = target.filename().string().size();
    if (nameBytes > longestName(folder)) {
        throw Error(code, cannotWrite(path) + "its name is " + std::to_string(nameBytes) + " bytes, more than the " +
                              std::to_string(longestName(folder)) + " a file name may have there");
    }
    struct stat status {};
    if (::lstat(target.c_str(), &status) == 0) {
        if (S_ISDIR(status.st_mode)) {
            throw Error(code, cannotWrite(path) + "it is a folder");
        }
        if (!S_ISREG(status.st_mode) && !S_ISLNK(status.st_mode)) {
            throw Error(code, cannotWrite(path) + "it is a device, a FIFO or a socket, not a file");
        }
        // The rename would replace a read-only file as easily as any other (only the folder's
        // permission counts), so the file's own is checked: no write bit, or none for this user.
        if (S_ISREG(status.st_mode) && ((status.st_mode & 0222) == 0 || ::access(target.c_str(), W_OK) != 0)) {
            throw Error(code, cannotWrite(path) +
                                  "the file exists and is read-only; tessera does not replace a file that is "
                                  "protected from writing (make it writable or remove it first)");
        }
    }
    if (::access(folder.c_str(), W_OK) != 0) {
        throw Error(code, cannotWrite(path) + "folder " + quotedText(folder.string()) + " is not writable");
    }
}

bool sameFile(const std::string& a, const std::string& b) {
    std::error_code ec;
    if (fs::exists(a, ec) && fs::exists(b, ec)) {
        return fs::equivalent(a, b, ec);
    }
    return fs::absolute(a, ec).lexically_normal() == fs::absolute(b, ec).lexically_normal();
}

PendingFile::PendingFile(const void* data, std::size_t size, const std::string& path, const CancelFlag* cancel)
    : PendingFile(std::vector<ByteSpan>{{data, size}}, path, cancel) {}

PendingFile::PendingFile(const std::vector<ByteSpan>& pieces, const std::string& path, const CancelFlag* cancel)
    : path_(path) {
    const fs::path target(path);
    // The temporary name keeps the start of the file's name (for whoever finds it after a crash)
    // and stays within the longest name the folder takes.
    const fs::path folder = target.parent_path();
    const std::string name = target.filename().string();
    const std::size_t longest = longestName(folder.empty() ? fs::path(".") : folder);
    const std::string kept = name.substr(0, longest > temporaryNameExtra ? std::min(name.size(), longest - temporaryNameExtra) : 0);
    const std::string pattern = (folder / ("." + kept + ".tmp-XXXXXX")).string();
    std::vector<char> temporary(pattern.begin(), pattern.end());
    temporary.push_back('\0');
    const int fd = ::mkstemp(temporary.data());
    if (fd < 0) {
        throw Error(ExitCode::failure, cannotWrite(path) + systemError());
    }
    temporary_ = temporary.data();
    for (const ByteSpan& span : pieces) {
        const auto* bytes = static_cast<const char*>(span.data);
        std::size_t written = 0;
        while (written < span.size) {
            if (cancel != nullptr && cancel->requested()) {
                ::close(fd);
                ::unlink(temporary_.c_str());
                throw Error(ExitCode::interrupted, "interrupted while writing " + quotedText(path));
            }
            const std::size_t left = span.size - written;
            const std::size_t piece = cancel != nullptr ? std::min(left, cancellablePiece) : left;
            const ssize_t n = ::write(fd, bytes + written, piece);
            if (n < 0) {
                if (errno == EINTR) {
                    continue;
                }
                const std::string reason = systemError();
                ::close(fd);
                ::unlink(temporary_.c_str());
                throw Error(ExitCode::failure, cannotWrite(path) + reason);
            }
            written += static_cast<std::size_t>(n);
        }
    }
    if (::close(fd) != 0) {
        const std::string reason = systemError();
        ::unlink(temporary_.c_str());
        throw Error(ExitCode::failure, cannotWrite(path) + reason);
    }
}

PendingFile::~PendingFile() {
    if (!committed_) {
        ::unlink(temporary_.c_str());
    }
}

void PendingFile::commit() {
    // mkstemp creates the file 0600: give it the replaced file's permissions, or an ordinary new
    // file's.
    struct stat replaced {};
    mode_t mode = 0;
    if (::stat(path_.c_str(), &replaced) == 0 && S_ISREG(replaced.st_mode)) {
        mode = replaced.st_mode & 07777;
    } else {
        const mode_t mask = ::umask(0);
        ::umask(mask);
        mode = 0666 & ~mask;
    }
    if (::chmod(temporary_.c_str(), mode) != 0 || std::rename(temporary_.c_str(), path_.c_str()) != 0) {
        throw Error(ExitCode::failure, cannotWrite(path_) + systemError());  // the destructor removes it
    }
    committed_ = true;
}

void PendingFile::withdraw() {
    if (committed_) {
        ::unlink(path_.c_str());
    }
}

void writeFileAtomically(const void* data, std::size_t size, const std::string& path) {
    PendingFile(data, size, path).commit();
}

}  // namespace tessera
