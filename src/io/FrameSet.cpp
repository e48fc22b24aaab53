#include "tessera/io/FrameSet.hpp"

#include "tessera/core/Error.hpp"
#include "tessera/io/InputFile.hpp"

#include <stb_image.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <limits>

namespace tessera {

namespace fs = std::filesystem;

namespace {

// A whole decimal number that fits an int, with nothing else in `text`; false otherwise.
bool parseInt(const std::string& text, int& value) {
    if (text.empty() || text.find_first_not_of("0123456789") != std::string::npos) {
        return false;
    }
    errno = 0;
    const long long parsed = std::strtoll(text.c_str(), nullptr, 10);
    if (errno == ERANGE || parsed > std::numeric_limits<int>::max()) {
        return false;
    }
    value = static_cast<int>(parsed);
    return true;
}

}  // namespace

FrameRange parseFrameRange(const std::string& text, int frameCount, const std::string& flag) {
    const std::string usage = flag + ": expected A:B, A:, :B or K (frames 1 to " + std::to_string(frameCount) +
                              "), got " + quotedText(text);
    const std::size_t colon = text.find(':');
    FrameRange range{1, frameCount};
    if (colon == std::string::npos) {
        if (!parseInt(text, range.first)) {
            throw usageError(usage);
        }
        range.last = range.first;
    } else {
        const std::string first = text.substr(0, colon);
        const std::string last = text.substr(colon + 1);
        if ((first.empty() && last.empty()) || (!first.empty() && !parseInt(first, range.first)) ||
            (!last.empty() && !parseInt(last, range.last))) {
            throw usageError(usage);
        }
    }
    if (range.first < 1 || range.last > frameCount) {
        throw usageError(flag + ": " + quotedText(text) + " reaches outside the animation's frames 1 to " +
                         std::to_string(frameCount));
    }
    if (range.first > range.last) {
        throw usageError(flag + ": " + quotedText(text) + " starts after it ends");
    }
    return range;
}

Shard parseShard(const std::string& text, const std::string& flag) {
    const std::size_t slash = text.find('/');
    Shard shard;
    if (slash == std::string::npos || !parseInt(text.substr(0, slash), shard.index) ||
        !parseInt(text.substr(slash + 1), shard.count)) {
        throw usageError(flag + ": expected I/N (shard I of N, 0 <= I < N), got " + quotedText(text));
    }
    if (shard.count < 1 || shard.index >= shard.count) {
        throw usageError(flag + ": shard index must be in [0, N), got " + quotedText(text));
    }
    return shard;
}

std::vector<int> selectFrames(const FrameRange& range, const Shard& shard) {
    std::vector<int> frames;
    for (int frame = range.first; frame <= range.last; ++frame) {
        if (frame % shard.count == shard.index) {
            frames.push_back(frame);
        }
    }
    return frames;
}

std::string frameFileName(int frame, int frameCount) {
    int digits = 4;
    for (int rest = frameCount / 10000; rest > 0; rest /= 10) {
        ++digits;
    }
    char name[64];
    std::snprintf(name, sizeof name, "frame_%0*d.png", digits, frame);
    return name;
}

FrameFileState inspectFrameFile(const std::string& path, int width, int height) {
    std::error_code ec;
    if (!fs::exists(path, ec)) {
        return FrameFileState::missing;
    }
    const std::string bytes = readInputFile(path, imageFileInput);
    int w = 0;
    int h = 0;
    int channels = 0;
    const int length = static_cast<int>(std::min<std::size_t>(bytes.size(), static_cast<std::size_t>(INT32_MAX)));
    unsigned char* pixels =
        stbi_load_from_memory(reinterpret_cast<const stbi_uc*>(bytes.data()), length, &w, &h, &channels, 3);
    if (pixels == nullptr) {
        return FrameFileState::unreadable;
    }
    stbi_image_free(pixels);
    return w == width && h == height ? FrameFileState::complete : FrameFileState::wrongSize;
}

}  // namespace tessera
