#pragma once

#include "tessera/core/Error.hpp"

#include <cstddef>
#include <string>

namespace tessera {

// Checks that a file can be created at `path` before any work is spent on it: its folder exists and
// is writable, and the path is not a folder. Throws Error with `code` naming the path otherwise.
void checkFileWritable(const std::string& path, ExitCode code);

// Writes the bytes under a unique temporary name in the same folder and renames it into place, so a
// failure never leaves a partial file at `path` (nor a temporary one). The file gets the
// permissions of an ordinary new file. Throws Error (ExitCode::failure) on failure.
void writeFileAtomically(const void* data, std::size_t size, const std::string& path);

}  // namespace tessera
