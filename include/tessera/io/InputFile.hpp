#pragma once

#include <cstdint>
#include <string>

namespace tessera {

// What an input file is, for messages, and the most bytes tessera reads of one. Every file tessera
// reads whole goes through readInputFile with one of these, so that each kind has one limit and
// one wording (docs/reliability.md, "Input files").
struct InputKind {
    const char* noun;       // "a scene file": as in "is a folder, not a scene file"
    std::uint64_t maxBytes;  // larger files are refused before a byte is read
};

// Scene and MTL files are text written by people or exporters: 256 MiB is far beyond any real one.
constexpr InputKind sceneFileInput{"a scene file", std::uint64_t{256} << 20};
constexpr InputKind mtlFileInput{"an MTL file", std::uint64_t{256} << 20};
// OBJ meshes and images can be large (an 871k-triangle scan is 33 MB; a 16k x 16k 16-bit RGBA PNG
// can approach 2 GiB): 4 GiB, beyond which the mesh or image could not be held anyway.
constexpr InputKind objFileInput{"an OBJ file", std::uint64_t{4} << 30};
constexpr InputKind imageFileInput{"an image", std::uint64_t{4} << 30};

// The whole content of an input file. Only a regular file is read: it is opened without blocking
// (a FIFO opened for reading would otherwise wait for a writer forever) and checked on the open
// descriptor, so a folder, a device such as /dev/zero or /dev/urandom (endless), a FIFO or a socket
// is refused before any read, and so is a file over `kind.maxBytes`. Throws an input error
// (exit code 3) naming the file and what is wrong otherwise: "no such file", "is a folder, not a
// scene file", "is a device, a FIFO or a socket, not an image", "is 314572800 bytes, more than a
// scene file may be (256 MiB)", "cannot be read (permission denied)".
std::string readInputFile(const std::string& path, const InputKind& kind);

}  // namespace tessera
