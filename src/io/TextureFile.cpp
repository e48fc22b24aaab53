#include "tessera/io/TextureFile.hpp"

#include "tessera/core/Error.hpp"
#include "tessera/core/Image.hpp"
#include "tessera/core/Memory.hpp"
#include "tessera/io/BmpHeader.hpp"
#include "tessera/io/InputFile.hpp"

#include <stb_image.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <filesystem>

namespace tessera {

namespace fs = std::filesystem;

namespace {

// stb_image frees with free(); this owns its result.
struct StbFree {
    void operator()(void* p) const { stbi_image_free(p); }
};

[[noreturn]] void undecodable(const std::string& path) {
    // stb_image leaves the reason empty for some damaged files (a PNG cut short among them).
    const char* reason = stbi_failure_reason();
    const bool given = reason != nullptr && reason[0] != '\0';
    throw inputError(path, "", std::string("cannot be decoded as an image (stb_image: ") +
                                   (given ? reason : "no reason given; damaged or cut short?") + ")");
}

bool equalIgnoringCase(const std::string& a, const std::string& b) {
    return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(), [](char x, char y) {
               return std::tolower(static_cast<unsigned char>(x)) == std::tolower(static_cast<unsigned char>(y));
           });
}

}  // namespace

double decodedTextureBytes(int width, int height, int channels, int bytesPerChannel) {
    const double values = static_cast<double>(width) * static_cast<double>(height) * static_cast<double>(channels);
    const double pyramid = static_cast<double>(mipMapPyramidTexels(width, height, channels));
    return values * static_cast<double>(sizeof(float) + static_cast<std::size_t>(bytesPerChannel)) +
           pyramid * static_cast<double>(sizeof(float));
}

std::shared_ptr<const TextureImage> decodeTextureFile(const std::string& path, ColorSpace space,
                                                      double memoryLimitBytes, const std::string& limitNote) {
    std::string bytes = readInputFile(path, imageFileInput);
    if (bytes.empty()) {
        throw inputError(path, "", "is empty, not an image");
    }
    widenBmpMaskHeader(bytes);
    const auto* data = reinterpret_cast<const stbi_uc*>(bytes.data());
    const int length = static_cast<int>(std::min<std::size_t>(bytes.size(), static_cast<std::size_t>(INT32_MAX)));
    int width = 0, height = 0, channels = 0;
    // The header says how large the decoded image is: a small file can claim 32000 x 32000 texels
    // (a decompression bomb), so the memory is checked before stb_image allocates any of it.
    if (!stbi_info_from_memory(data, length, &width, &height, &channels)) {
        undecodable(path);
    }
    const bool hdr = stbi_is_hdr_from_memory(data, length) != 0;
    const bool sixteenBit = !hdr && stbi_is_16_bit_from_memory(data, length) != 0;
    const int bytesPerChannel = hdr ? 4 : sixteenBit ? 2 : 1;
    const double needed = decodedTextureBytes(width, height, channels, bytesPerChannel);
    if (needed > memoryLimitBytes) {
        throw inputError(path, "", "is a " + std::to_string(width) + " x " + std::to_string(height) + " image with " +
                                       std::to_string(channels) + (channels == 1 ? " channel" : " channels") +
                                       ": decoding it needs " + humanBytes(needed) +
                                       " of memory, more than the " + humanBytes(std::max(0.0, memoryLimitBytes)) +
                                       " left for textures" + limitNote);
    }
    auto image = std::make_shared<TextureImage>();
    if (hdr) {
        std::unique_ptr<float, StbFree> pixels(stbi_loadf_from_memory(data, length, &width, &height, &channels, 0));
        if (!pixels) {
            undecodable(path);
        }
        image->texels.assign(pixels.get(), pixels.get() + static_cast<std::size_t>(width) * height * channels);
    } else if (sixteenBit) {
        std::unique_ptr<stbi_us, StbFree> pixels(stbi_load_16_from_memory(data, length, &width, &height, &channels, 0));
        if (!pixels) {
            undecodable(path);
        }
        const std::size_t count = static_cast<std::size_t>(width) * height * channels;
        image->texels.resize(count);
        for (std::size_t i = 0; i < count; ++i) {
            image->texels[i] = static_cast<float>(pixels.get()[i]) / 65535.0f;
        }
    } else {
        std::unique_ptr<stbi_uc, StbFree> pixels(stbi_load_from_memory(data, length, &width, &height, &channels, 0));
        if (!pixels) {
            undecodable(path);
        }
        const std::size_t count = static_cast<std::size_t>(width) * height * channels;
        std::array<float, 256> linear{};
        for (int i = 0; i < 256; ++i) {
            linear[static_cast<std::size_t>(i)] = static_cast<float>(i) / 255.0f;
        }
        image->texels.resize(count);
        for (std::size_t i = 0; i < count; ++i) {
            image->texels[i] = linear[pixels.get()[i]];
        }
    }
    image->width = width;
    image->height = height;
    image->channels = channels;
    if (space == ColorSpace::srgb && !hdr) {
        // Alpha (the last channel of 2- and 4-channel images) is coverage, never sRGB-encoded.
        const bool hasAlpha = channels == 2 || channels == 4;
        const int colorChannels = hasAlpha ? channels - 1 : channels;
        for (std::size_t i = 0; i < image->texels.size(); ++i) {
            if (static_cast<int>(i % static_cast<std::size_t>(channels)) < colorChannels) {
                image->texels[i] = srgbToLinear(image->texels[i]);
            }
        }
    }
    image->texels.shrink_to_fit();
    return image;
}

namespace {

// `written` ('\\' read as '/') relative to `folder` unless absolute: the exact name, else the one
// entry of each folder on the way whose name matches when letter case is ignored. "" if none.
std::string findWritten(const std::string& folder, const fs::path& relative, bool& ignoredCase) {
    ignoredCase = false;
    const fs::path exact = relative.is_absolute() || folder.empty() ? relative : fs::path(folder) / relative;
    std::error_code ec;
    if (fs::exists(exact, ec)) {
        return exact.lexically_normal().string();
    }
    // Component by component, from the folder (or the root) down: the exact name where it exists,
    // else the one entry whose name matches when case is ignored.
    fs::path found = relative.is_absolute() ? relative.root_path() : fs::path(folder.empty() ? "." : folder);
    for (const fs::path& part : relative.relative_path()) {
        const std::string wanted = part.string();
        if (wanted == "." || wanted == "..") {
            found /= part;
            continue;
        }
        if (fs::exists(found / part, ec)) {
            found /= part;
            continue;
        }
        bool matched = false;
        for (fs::directory_iterator it(found, ec), end; !ec && it != end; it.increment(ec)) {
            if (equalIgnoringCase(it->path().filename().string(), wanted)) {
                found = it->path();
                matched = true;
                break;
            }
        }
        if (!matched) {
            return "";
        }
        ignoredCase = true;
    }
    return found.lexically_normal().string();
}

// "C:/...", "d:/...": a path with a Windows drive letter, which POSIX reads as relative.
bool hasDriveLetter(const std::string& path) {
    return path.size() >= 3 && std::isalpha(static_cast<unsigned char>(path[0])) && path[1] == ':' && path[2] == '/';
}

}  // namespace

std::string findTextureFile(const std::string& folder, const std::string& name, TextureMatch& match) {
    std::string written = name;
    std::replace(written.begin(), written.end(), '\\', '/');
    const fs::path relative(written);
    bool ignoredCase = false;
    if (!hasDriveLetter(written)) {
        const std::string found = findWritten(folder, relative, ignoredCase);
        if (!found.empty() || !relative.is_absolute()) {
            match = ignoredCase ? TextureMatch::ignoringCase : TextureMatch::exact;
            return found;
        }
    }
    // Exporters write the absolute path of the author's machine (C:\Users\...\brick.png): the file
    // usually travels beside the scene, under its own name.
    match = TextureMatch::byFileName;
    return relative.has_filename() ? findWritten(folder, relative.filename(), ignoredCase) : "";
}

std::optional<Warning> textureMatchWarning(const std::string& where, const std::string& written,
                                           const std::string& path, TextureMatch match) {
    switch (match) {
        case TextureMatch::exact: return std::nullopt;
        case TextureMatch::ignoringCase:
            return Warning{"texture names matched a file only when letter case is ignored", quotedText(written),
                           where + ": texture " + quotedText(written) + " not found; using " + quotedText(path) +
                               ", whose name matches when letter case is ignored"};
        case TextureMatch::byFileName: break;
    }
    return Warning{"texture paths of another machine were found by their file name", quotedText(written),
                   where + ": texture " + quotedText(written) + " is an absolute path not on this machine; using " +
                       quotedText(path) + ", found by its file name beside the file that names it"};
}

std::shared_ptr<const MipMap> TextureCache::load(const std::string& path, ColorSpace space) {
    const auto key = std::make_pair(path, space);
    auto found = entries_.find(key);
    if (found == entries_.end()) {
        Entry entry;
        try {
            entry.pyramid = std::make_shared<const MipMap>(
                decodeTextureFile(path, space, memoryLimitBytes_ - static_cast<double>(memoryBytes()), limitNote_),
                levels_);
        } catch (const Error& error) {
            entry.error = error.what();
        }
        found = entries_.emplace(key, std::move(entry)).first;
    }
    if (!found->second.pyramid) {
        throw Error(ExitCode::badInput, found->second.error);
    }
    return found->second.pyramid;
}

std::size_t TextureCache::loadedCount() const {
    return static_cast<std::size_t>(std::count_if(entries_.begin(), entries_.end(),
                                                  [](const auto& entry) { return entry.second.pyramid != nullptr; }));
}

std::size_t TextureCache::memoryBytes() const {
    std::size_t bytes = 0;
    for (const auto& entry : entries_) {
        if (const auto& pyramid = entry.second.pyramid) {
            bytes += pyramid->image()->memoryBytes() + pyramid->pyramidBytes();
        }
    }
    return bytes;
}

}  // namespace tessera
