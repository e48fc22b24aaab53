#pragma once

#include "tessera/appearance/Texture.hpp"

#include <cstddef>
#include <memory>
#include <vector>

namespace tessera {

// An image and its pyramid of ever coarser copies (Williams 1983, "Pyramidal Parametrics"), for
// looking a texture up averaged over a footprint rather than at a point. Level 0 is the image itself
// (shared, not copied); each level after it has floor(n / 2) texels along each side of n > 1 (a side
// of 1 stays 1), down to 1 x 1. The texels are the image's linear floats, so color maps decoded from
// sRGB are averaged in linear light, as they must be (an sRGB average darkens every edge).
//
// Each coarse texel is the exact mean of the fine texels' area it covers: along a side of n texels
// made into m = floor(n / 2), coarse texel i covers fine coordinates [i n / m, (i + 1) n / m). For even
// n that is the 2-texel box; for odd n it is 3 taps with weights (m - i, m, i + 1) / (2m + 1)
// (the polyphase box of Guthe and Heckbert 2005, "Non-Power-of-Two Mipmap Creation", NVIDIA
// technical report TR-01838-001, rather than pbrt-v3's resampling up to a power of two), so no fine
// texel is skipped or counted twice and every level has the image's mean. The filter is separable, along x then y.
// Which levels a MipMap holds: all of them, or the image alone, for a render whose lookups read no
// level above 0 (`--texture-filter bilinear`: issue 17, a filter that reads no pyramid builds none).
enum class MipLevels { all, imageOnly };

class MipMap {
public:
    // Contract: `image` is non-null and has at least one texel. With MipLevels::imageOnly the map has
    // one level, the image (a trilinear lookup of it is the bilinear one).
    explicit MipMap(std::shared_ptr<const TextureImage> image, MipLevels levels = MipLevels::all);

    int levelCount() const { return static_cast<int>(coarser_.size()) + 1; }
    // Level 0 is the image; levelCount() - 1 is 1 x 1. Contract: 0 <= level < levelCount().
    const TextureImage& level(int level) const { return level == 0 ? *image_ : coarser_[static_cast<std::size_t>(level - 1)]; }
    const std::shared_ptr<const TextureImage>& image() const { return image_; }
    // The bytes of the coarser levels (the image's own are counted with it).
    std::size_t pyramidBytes() const;

private:
    std::shared_ptr<const TextureImage> image_;
    std::vector<TextureImage> coarser_;
};

// The float texels of the levels after level 0 of a width x height image with `channels` channels:
// for counting memory before the image is decoded (at most a third more than the image).
std::size_t mipMapPyramidTexels(int width, int height, int channels);

}  // namespace tessera
