#include "tessera/appearance/Texture.hpp"

#include "tessera/appearance/MipMap.hpp"
#include "tessera/appearance/TexelSpan.hpp"

#include <glm/common.hpp>

#include <algorithm>
#include <cmath>
#include <type_traits>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace tessera {

glm::vec3 CheckerboardTexture::evaluate(const glm::vec2& uv) const {
    // Square indices in double so that large uv keep their integer part. The index is a whole
    // number, so index - 2 floor(index / 2) is exactly 0 (even) or 1 (odd, for -1 as for +1), with
    // every step exact: what fmod(index, 2) == 0 says, without fmod's loop (NaN and infinite uv
    // give NaN, odd, as fmod does).
    const double index = std::floor(static_cast<double>(scale_) * uv.x) +
                         std::floor(static_cast<double>(scale_) * uv.y);
    return index - 2.0 * std::floor(index * 0.5) == 0.0 ? even_ : odd_;
}

glm::vec2 CheckerboardTexture::featureSize() const {
    return glm::vec2(proceduralFeatureFraction / scale_);
}

glm::vec3 StripesTexture::evaluate(const glm::vec2& uv) const {
    const double x = static_cast<double>(scale_) * (axis_ == Axis::u ? uv.x : uv.y);
    return x - std::floor(x) < static_cast<double>(fraction_) ? even_ : odd_;
}

glm::vec2 StripesTexture::featureSize() const {
    return glm::vec2(proceduralFeatureFraction / scale_);
}

namespace {

// sqrt(W |scale_u| H |scale_v|): level 0's texels per uv unit, the geometric mean of both axes'.
double texelDensityOf(const TextureImage& image, const TextureMapping& mapping) {
    return std::sqrt(static_cast<double>(image.width) * std::fabs(mapping.scale.x) * static_cast<double>(image.height) *
                     std::fabs(mapping.scale.y));
}

}  // namespace

ImageTexture::ImageTexture(std::shared_ptr<const TextureImage> image, const TextureMapping& mapping)
    : pyramid_(std::make_shared<const MipMap>(std::move(image))),
      mapping_(mapping),
      texelDensity_(texelDensityOf(pyramid_->level(0), mapping)) {}

ImageTexture::ImageTexture(std::shared_ptr<const MipMap> pyramid, const TextureMapping& mapping)
    : pyramid_(std::move(pyramid)), mapping_(mapping), texelDensity_(texelDensityOf(pyramid_->level(0), mapping)) {}

const TextureImage& ImageTexture::image() const {
    return pyramid_->level(0);
}

namespace {

#if defined(__SSE2__)
// The lookups packed by hand in SSE2 (texture20): a texel's channels in the lanes of one register,
// so each blend is one packed step for every channel, and the texel spans of two axes (or of one
// axis at two levels) in the two doubles of one register. g++ (-O3, x86-64 baseline) packed neither
// (texture19). Each lane takes the same IEEE operations in the same order as the scalar form
// (TexelSpan.hpp's texelSpan, then t00 + wx (t10 - t00) per row and top + wy (bottom - top), then
// fine + w (coarse - fine)), and this translation unit has no FMA to fuse them (the baseline ISA),
// so the values are the scalar ones bit for bit.

// The `Channels` floats of a texel in the low lanes, the others 0. Never reads past the texel: the
// last texel of a level ends its vector, and a 4-float load of a 3-float texel would read past it.
template <int Channels>
__m128 loadTexel(const float* texel) {
    if constexpr (Channels == 1) {
        return _mm_load_ss(texel);
    } else if constexpr (Channels == 2) {
        return _mm_loadl_pi(_mm_setzero_ps(), reinterpret_cast<const __m64*>(texel));
    } else if constexpr (Channels == 3) {
        return _mm_movelh_ps(_mm_loadl_pi(_mm_setzero_ps(), reinterpret_cast<const __m64*>(texel)),
                             _mm_load_ss(texel + 2));
    } else {
        return _mm_loadu_ps(texel);
    }
}

// The low `Channels` lanes of `value` into out[0, Channels).
template <int Channels>
void storeTexel(__m128 value, float* out) {
    if constexpr (Channels == 1) {
        _mm_store_ss(out, value);
    } else if constexpr (Channels == 2) {
        _mm_storel_pi(reinterpret_cast<__m64*>(out), value);
    } else if constexpr (Channels == 3) {
        _mm_storel_pi(reinterpret_cast<__m64*>(out), value);
        _mm_store_ss(out + 2, _mm_movehl_ps(value, value));
    } else {
        _mm_storeu_ps(out, value);
    }
}

// The spans of a pair of lanes (TexelSpan.hpp), lane 0's and lane 1's.
struct TexelSpanPair {
    TexelSpan lane0;
    TexelSpan lane1;
};

// texelSpan per lane, for the pairs texelSpansOf leaves to it: apart, so that its general form is
// not inlined into every lookup.
[[gnu::noinline]] TexelSpanPair texelSpansOneByOne(__m128d s, int size0, int size1, WrapMode wrap) {
    return {texelSpan(_mm_cvtsd_f64(s), size0, wrap), texelSpan(_mm_cvtsd_f64(_mm_unpackhi_pd(s, s)), size1, wrap)};
}

// texelSpan(s, size, wrap) of both lanes of `s` (lane 0 with size0, lane 1 with size1), bit for bit:
// where both |s - 0.5| < 2^30 the floor is texelSpan's (the truncation, less one where it cut off a
// negative fraction: exact, and the difference from s - 0.5 the same double) for both lanes at once,
// then wrapped per lane; otherwise texelSpan itself per lane. Inlined into the lookups, so that the
// spans stay in registers.
[[gnu::always_inline]] inline TexelSpanPair texelSpansOf(__m128d s, int size0, int size1, WrapMode wrap) {
    const __m128d centered = _mm_sub_pd(s, _mm_set1_pd(0.5));
    const __m128d magnitude = _mm_andnot_pd(_mm_set1_pd(-0.0), centered);
    if (_mm_movemask_pd(_mm_cmplt_pd(magnitude, _mm_set1_pd(texelSpanWholeNumberRange))) != 3) {
        return texelSpansOneByOne(s, size0, size1, wrap);  // far out, infinite or not a number
    }
    const __m128d truncated = _mm_cvtepi32_pd(_mm_cvttpd_epi32(centered));
    const __m128d below = _mm_sub_pd(truncated, _mm_and_pd(_mm_cmpgt_pd(truncated, centered), _mm_set1_pd(1.0)));
    const __m128 weights = _mm_cvtpd_ps(_mm_sub_pd(centered, below));
    const __m128i belowInt = _mm_cvttpd_epi32(below);
    return {texelSpanOfFloor(_mm_cvtsi128_si32(belowInt), _mm_cvtss_f32(weights), size0, wrap),
            texelSpanOfFloor(_mm_cvtsi128_si32(_mm_shuffle_epi32(belowInt, _MM_SHUFFLE(1, 1, 1, 1))),
                             _mm_cvtss_f32(_mm_shuffle_ps(weights, weights, _MM_SHUFFLE(1, 1, 1, 1))), size1, wrap)};
}

// The bilinear blend of a level's four texels around the spans x and y, every channel at once.
template <int Channels>
[[gnu::always_inline]] inline __m128 bilinearOf(const TextureImage& image, const TexelSpan& x, const TexelSpan& y) {
    const __m128 t00 = loadTexel<Channels>(image.texel(x.first, y.first));
    const __m128 t10 = loadTexel<Channels>(image.texel(x.second, y.first));
    const __m128 t01 = loadTexel<Channels>(image.texel(x.first, y.second));
    const __m128 t11 = loadTexel<Channels>(image.texel(x.second, y.second));
    const __m128 wx = _mm_set1_ps(x.weight);
    const __m128 top = _mm_add_ps(t00, _mm_mul_ps(wx, _mm_sub_ps(t10, t00)));
    const __m128 bottom = _mm_add_ps(t01, _mm_mul_ps(wx, _mm_sub_ps(t11, t01)));
    return _mm_add_ps(top, _mm_mul_ps(_mm_set1_ps(y.weight), _mm_sub_ps(bottom, top)));
}

// The bilinear sample of one level at the mapped coordinates (u, v), for an image of `Channels`
// channels: both axes' spans in one register, the four texels' channels blended in three packed steps.
template <int Channels>
void sampleLevelOf(const TextureImage& image, double u, double v, WrapMode wrap, float* out) {
    const TexelSpanPair xy = texelSpansOf(_mm_mul_pd(_mm_set_pd(1.0 - v, u), _mm_set_pd(image.height, image.width)),
                                          image.width, image.height, wrap);
    storeTexel<Channels>(bilinearOf<Channels>(image, xy.lane0, xy.lane1), out);
}

// The blend of two levels' bilinear samples by `weight` > 0: both levels' spans along u in one
// register and along v in another, both levels' blends packed.
template <int Channels>
void sampleTwoLevelsOf(const TextureImage& fine, const TextureImage& coarse, double u, double v, WrapMode wrap,
                       float weight, float* out) {
    const TexelSpanPair x =
        texelSpansOf(_mm_mul_pd(_mm_set1_pd(u), _mm_set_pd(coarse.width, fine.width)), fine.width, coarse.width, wrap);
    const TexelSpanPair y = texelSpansOf(_mm_mul_pd(_mm_set1_pd(1.0 - v), _mm_set_pd(coarse.height, fine.height)),
                                         fine.height, coarse.height, wrap);
    const __m128 fineValue = bilinearOf<Channels>(fine, x.lane0, y.lane0);
    const __m128 coarseValue = bilinearOf<Channels>(coarse, x.lane1, y.lane1);
    storeTexel<Channels>(_mm_add_ps(fineValue, _mm_mul_ps(_mm_set1_ps(weight), _mm_sub_ps(coarseValue, fineValue))),
                         out);
}
#else
// The scalar forms, for targets without SSE2: the same operations per channel, one at a time.

template <int Channels>
void sampleLevelOf(const TextureImage& image, double u, double v, WrapMode wrap, float* out) {
    const TexelSpan x = texelSpan(u * image.width, image.width, wrap);
    const TexelSpan y = texelSpan((1.0 - v) * image.height, image.height, wrap);
    const float* t00 = image.texel(x.first, y.first);
    const float* t10 = image.texel(x.second, y.first);
    const float* t01 = image.texel(x.first, y.second);
    const float* t11 = image.texel(x.second, y.second);
    float value[Channels];
    for (int c = 0; c < Channels; ++c) {
        const float top = t00[c] + x.weight * (t10[c] - t00[c]);
        const float bottom = t01[c] + x.weight * (t11[c] - t01[c]);
        value[c] = top + y.weight * (bottom - top);
    }
    std::copy(value, value + Channels, out);
}

template <int Channels>
void sampleTwoLevelsOf(const TextureImage& fine, const TextureImage& coarse, double u, double v, WrapMode wrap,
                       float weight, float* out) {
    float fineValue[Channels];
    float coarseValue[Channels];
    sampleLevelOf<Channels>(fine, u, v, wrap, fineValue);
    sampleLevelOf<Channels>(coarse, u, v, wrap, coarseValue);
    for (int c = 0; c < Channels; ++c) {
        out[c] = fineValue[c] + weight * (coarseValue[c] - fineValue[c]);
    }
}
#endif

// The trilinear sample of a footprint at level `lambda` > 0 (ImageTexture::sampleFiltered).
template <int Channels>
void sampleFilteredOf(const MipMap& pyramid, double u, double v, WrapMode wrap, float lambda, float* out) {
    const int last = pyramid.levelCount() - 1;
    if (!(lambda < static_cast<float>(last))) {
        sampleLevelOf<Channels>(pyramid.level(last), u, v, wrap, out);
        return;
    }
    const int fine = static_cast<int>(lambda);
    const float weight = lambda - static_cast<float>(fine);
    if (weight > 0.0f) {
        sampleTwoLevelsOf<Channels>(pyramid.level(fine), pyramid.level(fine + 1), u, v, wrap, weight, out);
    } else {
        sampleLevelOf<Channels>(pyramid.level(fine), u, v, wrap, out);
    }
}

// Calls `f` with the channel count (1 to 4, TextureImage) as a compile-time constant.
template <typename F>
void withChannels(int channels, F&& f) {
    switch (channels) {
        case 1: f(std::integral_constant<int, 1>{}); break;
        case 2: f(std::integral_constant<int, 2>{}); break;
        case 3: f(std::integral_constant<int, 3>{}); break;
        default: f(std::integral_constant<int, 4>{}); break;
    }
}

glm::vec3 colorOf(const float* value, int channels) {
    return channels >= 3 ? glm::vec3(value[0], value[1], value[2]) : glm::vec3(value[0]);
}

float opacityOf(const float* value, int channels) {
    return channels == 2 || channels == 4 ? value[channels - 1] : value[0];
}

}  // namespace

void ImageTexture::sample(const glm::vec2& uv, float* out) const {
    const double u = static_cast<double>(uv.x) * mapping_.scale.x + mapping_.offset.x;
    const double v = static_cast<double>(uv.y) * mapping_.scale.y + mapping_.offset.y;
    const TextureImage& image = this->image();
    withChannels(image.channels, [&](auto channels) {
        sampleLevelOf<decltype(channels)::value>(image, u, v, mapping_.wrap, out);
    });
}

float ImageTexture::level(float uvWidth) const {
    return static_cast<float>(std::log2(static_cast<double>(uvWidth) * texelDensity_));
}

void ImageTexture::sampleFiltered(const glm::vec2& uv, float uvWidth, float* out) const {
    // A footprint of 0 (every lookup of a bilinear render: Renderer passes 0), below 0 or not a
    // number has a level below 0 or not a number as well: the bilinear lookup, without level()'s log2.
    if (!(uvWidth > 0.0f)) {
        sample(uv, out);
        return;
    }
    const float lambda = level(uvWidth);
    if (!(lambda > 0.0f)) {
        sample(uv, out);  // magnified, or a point: exactly the bilinear lookup of the image
        return;
    }
    const double u = static_cast<double>(uv.x) * mapping_.scale.x + mapping_.offset.x;
    const double v = static_cast<double>(uv.y) * mapping_.scale.y + mapping_.offset.y;
    withChannels(image().channels, [&](auto channels) {
        sampleFilteredOf<decltype(channels)::value>(*pyramid_, u, v, mapping_.wrap, lambda, out);
    });
}

glm::vec3 ImageTexture::evaluate(const glm::vec2& uv) const {
    float value[4];
    sample(uv, value);
    return colorOf(value, image().channels);
}

float ImageTexture::opacity(const glm::vec2& uv) const {
    float value[4];
    sample(uv, value);
    return opacityOf(value, image().channels);
}

glm::vec3 ImageTexture::filtered(const glm::vec2& uv, float uvWidth) const {
    float value[4];
    sampleFiltered(uv, uvWidth, value);
    return colorOf(value, image().channels);
}

float ImageTexture::filteredOpacity(const glm::vec2& uv, float uvWidth) const {
    float value[4];
    sampleFiltered(uv, uvWidth, value);
    return opacityOf(value, image().channels);
}

glm::vec2 ImageTexture::featureSize() const {
    return {1.0f / (static_cast<float>(image().width) * std::fabs(mapping_.scale.x)),
            1.0f / (static_cast<float>(image().height) * std::fabs(mapping_.scale.y))};
}

glm::vec2 ImageTexture::filteredFeatureSize(float uvWidth) const {
    if (!(uvWidth > 0.0f)) {
        return featureSize();  // as sampleFiltered: no level to compute
    }
    const float lambda = level(uvWidth);
    if (!(lambda > 0.0f)) {
        return featureSize();
    }
    const float coarsest = static_cast<float>(pyramid_->levelCount() - 1);
    return featureSize() * std::exp2(std::min(lambda, coarsest));
}

}  // namespace tessera
