#pragma once

#include "tessera/core/Error.hpp"
#include "tessera/render/CancelFlag.hpp"

#include <cstddef>
#include <string>
#include <vector>

namespace tessera {

// Checks that a file can be created at `path` before any work is spent on it: its folder exists and
// is writable, its name fits the file system (at most 255 bytes on Linux's), and the path is not a
// folder, a device, a FIFO or a socket, nor a read-only file (docs/reliability.md, "Output files":
// tessera does not replace a file that is protected from writing). Throws Error with `code` naming
// the path otherwise.
void checkFileWritable(const std::string& path, ExitCode code);

// Whether `a` and `b` name the same file: the same existing file (through any links or spelling),
// or, where neither exists yet, the same absolute path.
bool sameFile(const std::string& a, const std::string& b);

// Bytes on their way to `path`. The constructor writes them under a unique temporary name in the
// same folder; commit() renames that file into place, so `path` holds either its previous content
// or all the new bytes, never part of them. Destroyed uncommitted, the temporary file is removed
// and `path` is untouched: several files can be written first and committed together.
// With a `cancel` flag the bytes are written in pieces and a stop requested on it between two
// pieces removes the temporary file and throws Error(ExitCode::interrupted).
// Throws Error (ExitCode::failure) when the bytes cannot be written.
// Bytes that are written one after another.
struct ByteSpan {
    const void* data;
    std::size_t size;
};

class PendingFile {
public:
    PendingFile(const void* data, std::size_t size, const std::string& path, const CancelFlag* cancel = nullptr);
    // The pieces one after another, as one file (no copy of them is made).
    PendingFile(const std::vector<ByteSpan>& pieces, const std::string& path, const CancelFlag* cancel = nullptr);
    ~PendingFile();
    PendingFile(const PendingFile&) = delete;
    PendingFile& operator=(const PendingFile&) = delete;

    // Renames the file into place. It keeps the permissions of a file it replaces; a new file gets
    // those of an ordinary new file (0666 less the umask). Throws Error (ExitCode::failure).
    void commit();
    // Removes the committed file from `path` again (the previous content, if any, is gone): for a
    // run that fails after committing some of its files, so that it leaves none of them.
    void withdraw();

    const std::string& path() const { return path_; }

private:
    std::string path_;
    std::string temporary_;
    bool committed_ = false;
};

// PendingFile(data, size, path).commit(): one file, never partial.
void writeFileAtomically(const void* data, std::size_t size, const std::string& path);

}  // namespace tessera
