#include "tessera/io/InputFile.hpp"

#include "tessera/core/Error.hpp"

#include <filesystem>
#include <fstream>
#include <sstream>

namespace tessera {

namespace fs = std::filesystem;

std::string readInputFile(const std::string& path, const std::string& kind) {
    std::error_code ec;
    const fs::file_status status = fs::status(path, ec);
    if (!fs::exists(status)) {
        throw inputError(path, "", "no such file");
    }
    if (fs::is_directory(status)) {
        throw inputError(path, "", "is a folder, not " + kind);
    }
    if (!fs::is_regular_file(status)) {
        throw inputError(path, "", "is a device, a FIFO or a socket, not " + kind);
    }
    std::ifstream in(path, std::ios::binary);
    if (!in) {
        throw inputError(path, "", "cannot be read (permission denied?)");
    }
    std::ostringstream text;
    text << in.rdbuf();
    if (in.bad()) {
        throw inputError(path, "", "read error");
    }
    return text.str();
}

}  // namespace tessera
