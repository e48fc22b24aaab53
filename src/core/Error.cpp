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

namespace {

constexpr std::size_t readableLength = 160;  // bytes of a string a message shows whole (a long path)
constexpr std::size_t readableEnd = 64;      // bytes shown of each end of a longer one

// Control characters as JSON escapes; the rest as it is.
std::string escapeControls(const std::string& text) {
    std::string escaped;
    for (const char c : text) {
        const auto byte = static_cast<unsigned char>(c);
        if (c == '\n') {
            escaped += "\\n";
        } else if (c == '\t') {
            escaped += "\\t";
        } else if (byte < 0x20 || byte == 0x7f) {
            static const char* const hex = "0123456789abcdef";
            escaped += std::string("\\u00") + hex[byte >> 4] + hex[byte & 15];
        } else {
            escaped += c;
        }
    }
    return escaped;
}

// Whether the byte continues a UTF-8 sequence (a cut must not split one).
bool continuesUtf8(char c) {
    return (static_cast<unsigned char>(c) & 0xc0) == 0x80;
}

// The text cut to its two ends around "...", escaped; "" for its length when it is whole.
std::string cutToEnds(const std::string& text, std::string& length) {
    if (text.size() <= readableLength) {
        length.clear();
        return escapeControls(text);
    }
    std::size_t headEnd = readableEnd;
    while (headEnd > 0 && continuesUtf8(text[headEnd])) {
        --headEnd;
    }
    std::size_t tailStart = text.size() - readableEnd;
    while (tailStart < text.size() && continuesUtf8(text[tailStart])) {
        ++tailStart;
    }
    length = " (" + std::to_string(text.size()) + " bytes)";
    return escapeControls(text.substr(0, headEnd)) + "..." + escapeControls(text.substr(tailStart));
}

}  // namespace

std::string readable(const std::string& text) {
    std::string length;
    const std::string cut = cutToEnds(text, length);
    return cut + length;
}

std::string quotedText(const std::string& text) {
    std::string length;
    const std::string cut = cutToEnds(text, length);
    return "'" + cut + "'" + length;
}

std::string suggestion(const std::string& word, const std::vector<std::string>& candidates) {
    const std::size_t allowed = std::max<std::size_t>(2, word.size() / 3);
    std::string best;
    std::size_t bestDistance = std::numeric_limits<std::size_t>::max();
    for (const std::string& candidate : candidates) {
        // The edit distance is at least the difference in length: skip what cannot be within
        // `allowed` (and a 200 MB word costs no 200 MB-long comparison).
        const std::size_t longer = std::max(word.size(), candidate.size());
        const std::size_t shorter = std::min(word.size(), candidate.size());
        if (longer - shorter > allowed) {
            continue;
        }
        const std::size_t distance = levenshtein(word, candidate);
        if (distance < bestDistance) {
            bestDistance = distance;
            best = candidate;
        }
    }
    return bestDistance <= allowed ? " (did you mean " + quotedText(best) + "?)" : "";
}

}  // namespace tessera
