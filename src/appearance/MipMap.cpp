#include "tessera/appearance/MipMap.hpp"

#include <algorithm>
#include <utility>

namespace tessera {

namespace {

int coarserSide(int side) {
    return std::max(1, side / 2);
}

// One fine texel's share of a coarse texel along one axis: which fine texel and its weight.
struct Tap {
    int fine;
    float weight;
};

// The taps of coarse texel i of m along a side of n fine texels: the fine texels overlapping
// [i n / m, (i + 1) n / m), each weighted by its overlap over the coarse texel's width n / m. Computed
// in whole numbers (the interval times m is [i n, (i + 1) n)), so the weights are exact ratios.
std::vector<Tap> tapsOf(int i, int m, int n) {
    std::vector<Tap> taps;
    const long long begin = static_cast<long long>(i) * n;  // in units of 1 / m fine texels
    const long long end = begin + n;
    for (long long fine = begin / m; fine * m < end; ++fine) {
        const long long overlap = std::min(end, (fine + 1) * m) - std::max(begin, fine * m);
        if (overlap > 0) {
            taps.push_back({static_cast<int>(fine), static_cast<float>(static_cast<double>(overlap) / n)});
        }
    }
    return taps;
}

// The next level of `fine` along x (alongX) or y.
TextureImage halve(const TextureImage& fine, bool alongX) {
    TextureImage coarse;
    coarse.width = alongX ? coarserSide(fine.width) : fine.width;
    coarse.height = alongX ? fine.height : coarserSide(fine.height);
    coarse.channels = fine.channels;
    coarse.texels.assign(static_cast<std::size_t>(coarse.width) * static_cast<std::size_t>(coarse.height) *
                             static_cast<std::size_t>(coarse.channels),
                         0.0f);
    const int n = alongX ? fine.width : fine.height;
    const int m = alongX ? coarse.width : coarse.height;
    const std::size_t channels = static_cast<std::size_t>(fine.channels);
    const int lines = alongX ? coarse.height : coarse.width;
    const auto coarseTexel = [&](int x, int y) {
        return coarse.texels.data() + (static_cast<std::size_t>(y) * static_cast<std::size_t>(coarse.width) +
                                       static_cast<std::size_t>(x)) * channels;
    };
    for (int i = 0; i < m; ++i) {
        for (const Tap& tap : tapsOf(i, m, n)) {
            for (int line = 0; line < lines; ++line) {
                const float* from = alongX ? fine.texel(tap.fine, line) : fine.texel(line, tap.fine);
                float* to = alongX ? coarseTexel(i, line) : coarseTexel(line, i);
                for (std::size_t c = 0; c < channels; ++c) {
                    to[c] += tap.weight * from[c];
                }
            }
        }
    }
    return coarse;
}

}  // namespace

MipMap::MipMap(std::shared_ptr<const TextureImage> image, MipLevels levels) : image_(std::move(image)) {
    const TextureImage* fine = image_.get();
    while (levels == MipLevels::all && (fine->width > 1 || fine->height > 1)) {
        TextureImage next = fine->width > 1 ? halve(*fine, true) : *fine;
        if (next.height > 1) {
            next = halve(next, false);
        }
        coarser_.push_back(std::move(next));
        fine = &coarser_.back();
    }
}

std::size_t MipMap::pyramidBytes() const {
    std::size_t bytes = 0;
    for (const TextureImage& level : coarser_) {
        bytes += level.memoryBytes();
    }
    return bytes;
}

std::size_t mipMapPyramidTexels(int width, int height, int channels) {
    std::size_t texels = 0;
    while (width > 1 || height > 1) {
        width = coarserSide(width);
        height = coarserSide(height);
        texels += static_cast<std::size_t>(width) * static_cast<std::size_t>(height) * static_cast<std::size_t>(channels);
    }
    return texels;
}

}  // namespace tessera
