#pragma once

#include "tessera/scene/RenderSettings.hpp"

#include <string>

namespace tessera {

// The memory a render of `settings` holds besides the scene, which a scene load sets aside in its
// MemoryBudget before any mesh is made (core/Memory.hpp): the image, imageBytesPerPixel a pixel (an
// AOV, the spp one included, is one such image in place of the shaded one; `animate` holds one
// frame at a time), each render thread's packet workspace (Renderer::packetWorkBytes: a level of
// rays, hits and shading per depth to max_depth, which the secondary rays of packets fill), and with
// adaptive sampling each render thread's tile buffers (PixelSampler::tileBufferBytes) and the
// first rounds the threads share (PixelSampler::firstRoundBytes), for
// settings.threads threads or, with 0, all that OpenMP would start. Contract: the image sides are in
// [1, maxImageSide].
struct RenderMemory {
    double imageBytes = 0.0;
    double tileBufferBytes = 0.0;  // all threads' together, with the shared first rounds
    double packetBytes = 0.0;      // all threads' together
    std::string imageName;         // "the 800x600 image", for messages

    explicit RenderMemory(const RenderSettings& settings);
    double bytes() const { return imageBytes + tileBufferBytes + packetBytes; }
    // "the 800x600 image with its ray packets", or "the 800x600 image with its adaptive tile buffers and
    // ray packets" when those count.
    std::string name() const;
};

}  // namespace tessera
