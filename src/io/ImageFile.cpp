#include "tessera/io/ImageFile.hpp"

#include "tessera/io/AtomicFile.hpp"

#include <stb_image_write.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <sstream>
#include <vector>

namespace tessera {

namespace fs = std::filesystem;

namespace {

std::string lowercaseExtension(const std::string& path) {
    std::string extension = fs::path(path).extension().string();
    std::transform(extension.begin(), extension.end(), extension.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    return extension;
}

std::uint8_t quantize(float value, PixelEncoding encoding) {
    const float encoded = encoding == PixelEncoding::srgb ? linearToSrgb(value) : std::clamp(value, 0.0f, 1.0f);
    return static_cast<std::uint8_t>(std::lround(encoded * 255.0f));
}

std::vector<std::uint8_t> rgb8(const Image& image, PixelEncoding encoding) {
    std::vector<std::uint8_t> bytes;
    bytes.reserve(static_cast<std::size_t>(image.width()) * static_cast<std::size_t>(image.height()) * 3);
    for (int y = 0; y < image.height(); ++y) {
        for (int x = 0; x < image.width(); ++x) {
            const glm::vec3& c = image.at(x, y);
            bytes.push_back(quantize(c.r, encoding));
            bytes.push_back(quantize(c.g, encoding));
            bytes.push_back(quantize(c.b, encoding));
        }
    }
    return bytes;
}

std::vector<std::uint8_t> encodePng(const Image& image, PixelEncoding encoding) {
    const std::vector<std::uint8_t> pixels = rgb8(image, encoding);
    std::vector<std::uint8_t> file;
    const auto append = [](void* context, void* data, int size) {
        auto* out = static_cast<std::vector<std::uint8_t>*>(context);
        const auto* bytes = static_cast<const std::uint8_t*>(data);
        out->insert(out->end(), bytes, bytes + size);
    };
    if (!stbi_write_png_to_func(append, &file, image.width(), image.height(), 3, pixels.data(),
                                image.width() * 3)) {
        throw Error(ExitCode::failure, "PNG encoding failed");
    }
    return file;
}

std::vector<std::uint8_t> encodePpm(const Image& image, PixelEncoding encoding) {
    std::ostringstream header;
    header << "P6\n" << image.width() << ' ' << image.height() << "\n255\n";
    const std::string text = header.str();
    std::vector<std::uint8_t> file(text.begin(), text.end());
    const std::vector<std::uint8_t> pixels = rgb8(image, encoding);
    file.insert(file.end(), pixels.begin(), pixels.end());
    return file;
}

// Portable Float Map: "PF", the size, then a scale whose negative sign marks little-endian floats,
// then rows from the bottom of the image to the top (Debevec's HDRShop specification).
std::vector<std::uint8_t> encodePfm(const Image& image) {
    std::ostringstream header;
    const bool littleEndian = [] {
        const std::uint16_t probe = 1;
        std::uint8_t first;
        std::memcpy(&first, &probe, 1);
        return first == 1;
    }();
    header << "PF\n" << image.width() << ' ' << image.height() << '\n' << (littleEndian ? "-1.0" : "1.0") << '\n';
    const std::string text = header.str();
    std::vector<std::uint8_t> file(text.begin(), text.end());
    const std::size_t rowBytes = static_cast<std::size_t>(image.width()) * 3 * sizeof(float);
    const std::size_t headerBytes = file.size();
    file.resize(headerBytes + rowBytes * static_cast<std::size_t>(image.height()));
    for (int y = 0; y < image.height(); ++y) {
        std::uint8_t* row = file.data() + headerBytes + rowBytes * static_cast<std::size_t>(image.height() - 1 - y);
        for (int x = 0; x < image.width(); ++x) {
            std::memcpy(row + static_cast<std::size_t>(x) * 3 * sizeof(float), &image.at(x, y), 3 * sizeof(float));
        }
    }
    return file;
}

}  // namespace

ImageFormat imageFormatFromPath(const std::string& path) {
    const std::string extension = lowercaseExtension(path);
    if (extension == ".png") {
        return ImageFormat::png;
    }
    if (extension == ".ppm") {
        return ImageFormat::ppm;
    }
    if (extension == ".pfm") {
        return ImageFormat::pfm;
    }
    throw usageError("cannot write " + quotedText(path) + ": unknown image format " + quotedText(extension) +
                     " (use .png, .ppm or .pfm)");
}

void checkOutputWritable(const std::string& path, ExitCode code) {
    try {
        imageFormatFromPath(path);
    } catch (const Error& error) {
        throw Error(code, error.what());
    }
    checkFileWritable(path, code);
}

std::vector<std::uint8_t> encodeImage(const Image& image, ImageFormat format, PixelEncoding encoding) {
    switch (format) {
        case ImageFormat::png: return encodePng(image, encoding);
        case ImageFormat::ppm: return encodePpm(image, encoding);
        case ImageFormat::pfm: return encodePfm(image);
    }
    return {};
}

void writeImage(const Image& image, const std::string& path, PixelEncoding encoding) {
    const std::vector<std::uint8_t> bytes = encodeImage(image, imageFormatFromPath(path), encoding);
    writeFileAtomically(bytes.data(), bytes.size(), path);
}

}  // namespace tessera
