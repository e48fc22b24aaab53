// The render flags and the checks of a render request, apart from a process: which flags override
// which settings, and which error a request with several problems reports first (the order
// docs/command-line.md's exit codes and the bad-input corpus rely on).
#include "support/TesseraProcess.hpp"
#include "tessera/app/RenderFlags.hpp"
#include "tessera/app/RenderRequest.hpp"
#include "tessera/core/Error.hpp"

#include <CLI/CLI.hpp>
#include <gtest/gtest.h>

#include <string>
#include <utility>

namespace {

using namespace tessera;
using tessera::testing::TempFolder;

// The flags of `arguments` (what follows the subcommand), parsed as `tessera render` does.
RenderFlags parseFlags(const std::string& arguments) {
    RenderFlags flags;
    CLI::App app;
    flags.addTo(app);
    flags.addSamplingTo(app);
    app.parse(arguments, false);
    return flags;
}

// The exit code and message of what `check` throws; code -1 when it throws nothing.
template <class Check>
std::pair<int, std::string> errorOf(Check&& check) {
    try {
        check();
    } catch (const Error& error) {
        return {static_cast<int>(error.code()), error.what()};
    }
    return {-1, ""};
}

TEST(RenderFlags, OverrideOnlyTheSettingsThatWereGiven) {
    SceneDescription description;
    description.render.width = 40;
    description.render.height = 30;
    description.render.spp = 9;
    description.render.seed = 7;
    parseFlags("--width 64 --spp 4 --no-jitter").applyTo(description, "scene.json");
    EXPECT_EQ(description.render.width, 64);
    EXPECT_EQ(description.render.height, 30);
    EXPECT_EQ(description.render.spp, 4);
    EXPECT_EQ(description.render.seed, 7u);
    EXPECT_EQ(description.render.sampling, Sampling::regular);
}

TEST(RenderFlags, AFlagThatBreaksTheSettingsIsAUsageErrorNamingIt) {
    SceneDescription description;
    const auto [code, message] = errorOf([&] { parseFlags("--spp 5").applyTo(description, "scene.json"); });
    EXPECT_EQ(code, static_cast<int>(ExitCode::usage));
    EXPECT_EQ(message.rfind("--spp: ", 0), 0u) << message;
}

TEST(RenderRequest, ChecksTheOutputBeforeTheEffectsList) {
    RenderOptions options;
    options.scenePath = "scene.json";
    options.output = "out.jpg";
    options.flags.effects = "bogus";
    const auto [code, message] = errorOf([&] { RenderRequest request(options, true); });
    EXPECT_EQ(code, static_cast<int>(ExitCode::usage));
    EXPECT_NE(message.find("out.jpg"), std::string::npos) << message;
}

TEST(RenderRequest, OnlyTheProcessThatWritesChecksThePaths) {
    RenderOptions options;
    options.scenePath = "scene.json";
    options.output = "out.jpg";
    options.statsPath = "no/such/folder/stats.json";
    EXPECT_EQ(errorOf([&] { RenderRequest request(options, false); }).first, -1);
}

TEST(RenderRequest, ASceneOutputThatCannotBeWrittenIsBadInput) {
    TempFolder folder;
    RenderOptions options;
    options.scenePath = "scene.json";
    SceneDescription description;
    description.outputPath = (folder.work() / "nowhere" / "x.png").string();
    RenderRequest request(options, true);
    EXPECT_EQ(errorOf([&] { request.fitScene(description); }).first, static_cast<int>(ExitCode::badInput));
}

TEST(RenderRequest, WithoutAnyOutputTheImageIsNamedAfterTheScene) {
    RenderOptions options;
    options.scenePath = "scenes/cornell.json";
    SceneDescription description;
    RenderRequest request(options, false);
    request.fitScene(description);
    EXPECT_EQ(request.output(), "cornell.png");
}

TEST(RenderRequest, TheFlagsAreCheckedBeforeTheSceneOutput) {
    TempFolder folder;
    RenderOptions options;
    options.scenePath = "scene.json";
    options.flags.tile = 0;
    SceneDescription description;
    description.outputPath = (folder.work() / "nowhere" / "x.png").string();
    RenderRequest request(options, true);
    const auto [code, message] = errorOf([&] { request.fitScene(description); });
    EXPECT_EQ(code, static_cast<int>(ExitCode::usage));
    EXPECT_EQ(message.rfind("--tile: ", 0), 0u) << message;
}

TEST(RenderRequest, DataAovsAreStoredLinearAndColorsAsSrgb) {
    RenderOptions options;
    options.scenePath = "scene.json";
    for (const auto& [aov, encoding] : {std::pair{"none", PixelEncoding::srgb}, std::pair{"albedo", PixelEncoding::srgb},
                                        std::pair{"depth", PixelEncoding::linear},
                                        std::pair{"normal", PixelEncoding::linear}}) {
        options.aov = aov;
        EXPECT_EQ(RenderRequest(options, false).encoding(), encoding) << aov;
    }
}

}  // namespace
