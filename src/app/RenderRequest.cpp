#include "tessera/app/RenderRequest.hpp"

#include "tessera/app/AnimationRender.hpp"
#include "tessera/io/AtomicFile.hpp"

#include <filesystem>
#include <map>

namespace tessera {

namespace {

Aov aovFromName(const std::string& name) {
    const std::map<std::string, Aov> names = {
        {"none", Aov::none}, {"depth", Aov::depth}, {"normal", Aov::normal}, {"albedo", Aov::albedo}, {"spp", Aov::spp}};
    return names.at(name);  // CLI11 has already checked the name against the same set
}

}  // namespace

RenderRequest::RenderRequest(const RenderOptions& options, bool writesOutputs)
    : options_(options), writesOutputs_(writesOutputs), output_(options.output) {
    if (!output_.empty() && writesOutputs_) {
        checkOutputWritable(output_, ExitCode::usage);
    }
    if (!options_.statsPath.empty() && writesOutputs_) {
        checkFileWritable(options_.statsPath, ExitCode::usage);
    }
    commandLineEffects_ = parseEffectList(options_.flags.effects);
    aov_ = aovFromName(options_.aov);
}

void RenderRequest::fitScene(SceneDescription& description) {
    if (options_.frame) {
        poseAtFrame(description, *options_.frame, "--frame");
    }
    options_.flags.applyTo(description, options_.scenePath);
    if (output_.empty()) {
        const bool fromFile = !description.outputPath.empty();
        output_ = fromFile ? description.outputPath
                           : std::filesystem::path(options_.scenePath).stem().string() + ".png";
        if (writesOutputs_) {
            checkOutputWritable(output_, fromFile ? ExitCode::badInput : ExitCode::usage);
        }
    }
}

PixelEncoding RenderRequest::encoding() const {
    return aov_ == Aov::depth || aov_ == Aov::normal || aov_ == Aov::spp ? PixelEncoding::linear : PixelEncoding::srgb;
}

}  // namespace tessera
