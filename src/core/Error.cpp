#include "tessera/core/Error.hpp"

#include <algorithm>
#include <limits>

namespace tessera {

namespace {

// Edit distance, for "did you mean" suggestions.
std::size_t levenshtein(const std::string& a, const std::string& b) {
    std::vector<std::size_t> previous(b.size() + 1);
    std::vector<std::size_t> current(b.size() + 1);
    for (std::size_t j = 0; j <= b.size(); ++j) {
        previous[j] = j;
    }
    for (std::size_t i = 1; i <= a.size(); ++i) {
        current[0] = i;
        for (std::size_t j = 1; j <= b.size(); ++j) {
            const std::size_t substitution = previous[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1);
            current[j] = std::min({previous[j] + 1, current[j - 1] + 1, substitution});
        }
        std::swap(previous, current);
    }
    return previous[b.size()];
}

}  // namespace

Error inputError(const std::string& file, const std::string& location, const std::string& what) {
    std::string message = file;
    if (!location.empty()) {
        message += ": " + location;
    }
    message += ": " + what;
    return Error(ExitCode::badInput, message);
}

Error usageError(const std::string& what) {
    return Error(ExitCode::usage, what);
}

std::string suggestion(const std::string& word, const std::vector<std::string>& candidates) {
    std::string best;
    std::size_t bestDistance = std::numeric_limits<std::size_t>::max();
    for (const std::string& candidate : candidates) {
        const std::size_t distance = levenshtein(word, candidate);
        if (distance < bestDistance) {
            bestDistance = distance;
            best = candidate;
        }
    }
    const std::size_t allowed = std::max<std::size_t>(2, word.size() / 3);
    return bestDistance <= allowed ? " (did you mean '" + best + "'?)" : "";
}

}  // namespace tessera
