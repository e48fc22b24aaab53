#include "tessera/io/AtomicFile.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <sys/stat.h>
#include <unistd.h>
#include <vector>

namespace tessera {

namespace fs = std::filesystem;

namespace {

std::string systemError() {
    return std::strerror(errno);
}

}  // namespace

void checkFileWritable(const std::string& path, ExitCode code) {
    const fs::path target(path);
    const fs::path folder = target.parent_path().empty() ? fs::path(".") : target.parent_path();
    std::error_code ec;
    if (!fs::is_directory(folder, ec)) {
        throw Error(code, "cannot write '" + path + "': folder '" + folder.string() + "' does not exist");
    }
    if (fs::is_directory(target, ec)) {
        throw Error(code, "cannot write '" + path + "': it is a folder");
    }
    if (::access(folder.c_str(), W_OK) != 0) {
        throw Error(code, "cannot write '" + path + "': folder '" + folder.string() + "' is not writable");
    }
}

void writeFileAtomically(const void* data, std::size_t size, const std::string& path) {
    const fs::path target(path);
    std::string pattern = (target.parent_path() / ("." + target.filename().string() + ".tmp-XXXXXX")).string();
    if (target.parent_path().empty()) {
        pattern = "." + target.filename().string() + ".tmp-XXXXXX";
    }
    std::vector<char> name(pattern.begin(), pattern.end());
    name.push_back('\0');
    const int fd = mkstemp(name.data());
    if (fd < 0) {
        throw Error(ExitCode::failure, "cannot write '" + path + "': " + systemError());
    }
    const std::string temporary(name.data());
    const auto* bytes = static_cast<const char*>(data);
    std::size_t written = 0;
    while (written < size) {
        const ssize_t n = ::write(fd, bytes + written, size - written);
        if (n < 0) {
            if (errno == EINTR) {
                continue;
            }
            const std::string reason = systemError();
            ::close(fd);
            ::unlink(temporary.c_str());
            throw Error(ExitCode::failure, "cannot write '" + path + "': " + reason);
        }
        written += static_cast<std::size_t>(n);
    }
    // mkstemp creates the file 0600; give it the permissions an ordinary new file gets.
    const mode_t mask = ::umask(0);
    ::umask(mask);
    ::fchmod(fd, 0666 & ~mask);
    if (::close(fd) != 0 || std::rename(temporary.c_str(), path.c_str()) != 0) {
        const std::string reason = systemError();
        ::unlink(temporary.c_str());
        throw Error(ExitCode::failure, "cannot write '" + path + "': " + reason);
    }
}

}  // namespace tessera
