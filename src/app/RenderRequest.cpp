#include "tessera/app/RenderRequest.hpp"

#include "tessera/app/AnimationRender.hpp"
#include "tessera/io/AtomicFile.hpp"

#include <filesystem>
#include <map>
#include <vector>

namespace tessera {

namespace {

Aov aovFromName(const std::string& name) {
    const std::map<std::string, Aov> names = {
        {"none", Aov::none}, {"depth", Aov::depth}, {"normal", Aov::normal}, {"albedo", Aov::albedo}, {"spp", Aov::spp}};
    return names.at(name);  // CLI11 has already checked the name against the same set
}

// Refuses an output that would replace a file the render reads (`inputs`, the scene file first)
// or the other output.
void checkNotAnInput(const std::string& output, const std::vector<std::string>& inputs, ExitCode code) {
    for (const std::string& input : inputs) {
        if (sameFile(output, input)) {
            const std::string what = &input == &inputs.front() ? "the scene file"
                                                               : quotedText(input) + ", a file the scene reads";
            throw Error(code, "cannot write " + quotedText(output) + ": it is " + what + ", which an output may not replace");
        }
    }
}

void checkOutputsDiffer(const std::string& image, const std::string& stats, ExitCode code) {
    if (!stats.empty() && sameFile(image, stats)) {
        throw Error(code, "cannot write " + quotedText(stats) + " as --stats: it is also the image's path");
    }
}

}  // namespace

RenderRequest::RenderRequest(const RenderOptions& options, bool writesOutputs)
    : options_(options), writesOutputs_(writesOutputs), output_(options.output) {
    if (!output_.empty() && writesOutputs_) {
        checkOutputWritable(output_, ExitCode::usage);
    }
    if (!options_.statsPath.empty() && writesOutputs_) {
        checkFileWritable(options_.statsPath, ExitCode::usage);
        checkNotAnInput(options_.statsPath, {options_.scenePath}, ExitCode::usage);
    }
    if (!output_.empty() && writesOutputs_) {
        checkNotAnInput(output_, {options_.scenePath}, ExitCode::usage);
        checkOutputsDiffer(output_, options_.statsPath, ExitCode::usage);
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
            const ExitCode code = fromFile ? ExitCode::badInput : ExitCode::usage;
            checkOutputWritable(output_, code);
            checkOutputsDiffer(output_, options_.statsPath, code);
        }
    }
    if (writesOutputs_) {
        // The meshes and textures are known now; the scene file was checked before loading.
        checkNotAnInput(output_, description.inputFiles,
                        options_.output.empty() && !description.outputPath.empty() ? ExitCode::badInput : ExitCode::usage);
        if (!options_.statsPath.empty()) {
            checkNotAnInput(options_.statsPath, description.inputFiles, ExitCode::usage);
        }
    }
}

PixelEncoding RenderRequest::encoding() const {
    return aov_ == Aov::depth || aov_ == Aov::normal || aov_ == Aov::spp ? PixelEncoding::linear : PixelEncoding::srgb;
}

}  // namespace tessera
