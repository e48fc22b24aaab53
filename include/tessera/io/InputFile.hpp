#pragma once

#include <string>

namespace tessera {

// The whole text of an input file (a scene, an OBJ, an MTL). Only a regular file is read: a folder,
// a device such as /dev/zero or a FIFO would make the read fail or never end. Throws an input
// error (exit code 3) naming the file otherwise; `kind` ("a scene file", "an OBJ file") says what
// was expected, as in "is a folder, not a scene file".
std::string readInputFile(const std::string& path, const std::string& kind);

}  // namespace tessera
