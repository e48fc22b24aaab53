#include "tessera/render/RenderMemory.hpp"

#include "tessera/render/PixelSampler.hpp"
#include "tessera/render/Renderer.hpp"

#include <omp.h>

#include <algorithm>

namespace tessera {

RenderMemory::RenderMemory(const RenderSettings& settings)
    : imageName("the " + std::to_string(settings.width) + "x" + std::to_string(settings.height) + " image") {
    imageBytes = static_cast<double>(settings.width) * static_cast<double>(settings.height) * imageBytesPerPixel;
    const int threads = settings.threads > 0 ? settings.threads : omp_get_max_threads();
    const PixelSampler sampler(settings, true);
    const int tileWidth = std::min(settings.tileSize, settings.width);
    const int tileHeight = std::min(settings.tileSize, settings.height);
    tileBufferBytes = static_cast<double>(threads) * static_cast<double>(sampler.tileBufferBytes(tileWidth, tileHeight)) +
                      static_cast<double>(sampler.firstRoundBytes(settings.width, settings.height, settings.tileSize));
    packetBytes = static_cast<double>(threads) * Renderer::packetWorkBytes(settings.maxDepth);
}

std::string RenderMemory::name() const {
    return imageName + (tileBufferBytes > 0.0 ? " with its adaptive tile buffers and ray packets"
                                              : " with its ray packets");
}

}  // namespace tessera
