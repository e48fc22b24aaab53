#pragma once

#include <stdexcept>
#include <string>
#include <vector>

namespace tessera {

// Process exit codes (docs/command-line.md).
enum class ExitCode : int {
    success = 0,
    failure = 1,     // an unexpected failure while working (for example a disk that filled up)
    usage = 2,       // bad command-line usage
    badInput = 3,    // a scene, mesh or texture file that cannot be used
    interrupted = 130,
};

// An error meant for the user: a one-line message that names the file, the place in it and what is
// wrong, plus the exit code it maps to.
class Error : public std::runtime_error {
public:
    Error(ExitCode code, const std::string& message) : std::runtime_error(message), code_(code) {}
    ExitCode code() const { return code_; }

private:
    ExitCode code_;
};

// "FILE: LOCATION: WHAT" (LOCATION left out when empty), exit code 3.
Error inputError(const std::string& file, const std::string& location, const std::string& what);
// Exit code 2.
Error usageError(const std::string& what);

// Text read from a file, made fit for a one-line message: control characters (a NUL would end the
// message where it is printed, an escape would drive the terminal) written as JSON writes them
// ("\u0000", "\n"), and text longer than 160 bytes cut to its first and last 64 bytes around
// "...", with its length, so that a name stays readable and a 200 MB string is not echoed.
std::string readable(const std::string& text);
// The same in single quotes, as messages quote names: 'brick', or 'spp...ere' (10000005 bytes).
std::string quotedText(const std::string& text);

// " (did you mean 'X'?)" for the candidate closest to an unknown `word` by edit distance
// (Levenshtein), if it is within max(2, |word| / 3) edits; otherwise "".
std::string suggestion(const std::string& word, const std::vector<std::string>& candidates);

}  // namespace tessera
