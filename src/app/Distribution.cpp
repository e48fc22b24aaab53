#include "tessera/app/Distribution.hpp"

namespace tessera {

RenderResult SingleProcess::renderImage(const Renderer& renderer, RenderProgress* progress, const CancelFlag* cancel) {
    return renderer.render(progress, cancel);
}

AnimateSummary SingleProcess::renderAnimation(SceneDescription& description, const AnimateOptions& options,
                                              std::FILE* out, std::FILE* err) {
    return tessera::renderAnimation(description, options, out, err);
}

int SingleProcess::reportError(const char* message, int exitCode) {
    std::fprintf(stderr, "tessera: error: %s\n", message);
    return exitCode;
}

}  // namespace tessera
