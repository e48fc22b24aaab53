#pragma once

#include "tessera/appearance/MipMap.hpp"
#include "tessera/appearance/Texture.hpp"
#include "tessera/core/Memory.hpp"
#include "tessera/io/Warnings.hpp"

#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <utility>

namespace tessera {

// Decodes an image file through stb_image (PNG, JPEG, BMP including 16-bit bitfield BMPs, TGA, HDR,
// and the other formats stb reads) into linear floats: 8- and 16-bit values are scaled to [0, 1] and,
// for ColorSpace::srgb, decoded from sRGB (IEC 61966-2-1); HDR values are linear already and kept.
// The file is read as readInputFile reads every input (a regular file, at most 4 GiB). Its header is
// read first: an image whose texels would need more than `memoryLimitBytes` (the float texels, their
// mip-map and stb_image's own buffer, decodedTextureBytes) is refused before it is decoded, the
// message saying "more than the X left for textures" and then `limitNote` (where that limit comes
// from).
// Throws an input error (exit code 3) naming the file: missing, not a regular file, too large to
// decode in the memory given, or not a decodable image (with stb_image's reason).
std::shared_ptr<const TextureImage> decodeTextureFile(const std::string& path, ColorSpace space,
                                                      double memoryLimitBytes = std::numeric_limits<double>::infinity(),
                                                      const std::string& limitNote = "");

// The peak bytes of decoding a width x height image of `channels` channels of `bytesPerChannel`
// bytes each (1: 8-bit, 2: 16-bit, 4: HDR floats): stb_image's buffer, the float texels kept and
// the coarser levels of their mip-map (MipMap, at most a third more floats).
double decodedTextureBytes(int width, int height, int channels, int bytesPerChannel);

// How findTextureFile found a file.
enum class TextureMatch {
    exact,         // the name as written
    ignoringCase,  // only when letter case is ignored, component by component
    byFileName,    // an absolute or drive-letter path (C:\Users\...\brick.png) that is not on this
                   // machine, found by its file name alone in `folder` (letter case ignored if need be)
};

// Where a texture file named in a scene or MTL file is: `name` relative to `folder` (unless absolute),
// with '\' read as '/' (names written on Windows). When no file has that exact name but one does when
// letter case is ignored, component by component, that one is returned; an absolute path written on
// another machine is looked for by its file name in `folder`. `match` says which. Returns "" when
// there is none of these.
std::string findTextureFile(const std::string& folder, const std::string& name, TextureMatch& match);

// The warning for a texture found other than by its exact name (none for TextureMatch::exact):
// `where` is the file and place that named it ("scene.json: /materials/m/texture/file").
std::optional<Warning> textureMatchWarning(const std::string& where, const std::string& written,
                                           const std::string& path, TextureMatch match);

// Decoded images by (path, color space), each with its mip-map: each file is decoded and its pyramid
// built once, shared by every material that uses it. A file that failed keeps its error, so that it
// is not decoded again. All the images and their mip-maps together may take at most
// `memoryLimitBytes` (by default what the machine has available when the cache is made; no limit
// where that cannot be told; a scene load passes what its MemoryBudget has left after the meshes,
// and `limitNote` says so): an image that would pass it is refused from its header, before it is
// decoded (counting its pyramid whether or not `levels` builds it). `levels`: the pyramids are built
// only for a render that reads them (MipLevels::imageOnly for bilinear lookups).
class TextureCache {
public:
    explicit TextureCache(double memoryLimitBytes = availableMemoryBytes(), std::string limitNote = "",
                          MipLevels levels = MipLevels::all)
        : memoryLimitBytes_(memoryLimitBytes > 0.0 ? memoryLimitBytes : std::numeric_limits<double>::infinity()),
          limitNote_(std::move(limitNote)),
          levels_(levels) {}

    // The image and its mip-map, made on first use; throws the decoding error (every time it is asked for).
    std::shared_ptr<const MipMap> load(const std::string& path, ColorSpace space);
    // Images decoded successfully, and the bytes their texels and their mip-maps take.
    std::size_t loadedCount() const;
    std::size_t memoryBytes() const;

private:
    struct Entry {
        std::shared_ptr<const MipMap> pyramid;
        std::string error;  // the message when decoding failed
    };
    double memoryLimitBytes_;
    std::string limitNote_;
    MipLevels levels_;
    std::map<std::pair<std::string, ColorSpace>, Entry> entries_;
};

}  // namespace tessera
