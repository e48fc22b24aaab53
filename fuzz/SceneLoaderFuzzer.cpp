// libFuzzer target: a scene file's text, in memory, through the scene loader and a 4 x 4 render.
// Any exception other than tessera::Error (the loader's way of saying "bad input", exit code 3)
// escapes, and libFuzzer reports it as a crash, like a sanitizer finding: the command line would
// have turned it into a misleading exit code 1. Run by `make fuzz` (docs/reliability.md).
#include "tessera/core/Error.hpp"
#include "tessera/io/SceneLoader.hpp"
#include "tessera/render/Renderer.hpp"

#include <cstddef>
#include <cstdint>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string text(reinterpret_cast<const char*>(data), size);
    tessera::LoadOptions options;
    // Meshes of up to about 20,000 triangles in all (4 MiB at peakBytesPerTriangle), so that one
    // input takes milliseconds under the sanitizers; the limit's own checks are fuzzed with it.
    options.memoryLimitBytes = 4.0 * 1024.0 * 1024.0;
    options.reservesImage = false;  // the render below is 4 x 4, whatever the input's image says
    try {
        tessera::SceneDescription description = tessera::loadSceneText(text, "fuzz.json", "", options);
        tessera::RenderSettings settings = description.render;
        settings.width = 4;
        settings.height = 4;
        settings.spp = 1;
        settings.threads = 1;
        const tessera::Renderer renderer(description.scene, description.camera, settings);
        renderer.render();
    } catch (const tessera::Error&) {
        // bad input, reported as such
    }
    return 0;
}
