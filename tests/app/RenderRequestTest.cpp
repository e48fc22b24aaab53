// The render flags and the checks of a render request, apart from a process: which flags override
// which settings, and which error a request with several problems reports first (the order
// docs/command-line.md's exit codes and the bad-input corpus rely on).
#include "support/TesseraProcess.hpp"
#include "tessera/app/RenderFlags.hpp"
#include "tessera/app/RenderRequest.hpp"
#include "tessera/core/Error.hpp"

#include <CLI/CLI.hpp>
#include <gtest/gtest.h>

#include <sched.h>

#include <string>
#include <tuple>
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

// The message CLI11 reports for `arguments`; "" when they parse.
std::string flagError(const std::string& arguments) {
    try {
        parseFlags(arguments);
    } catch (const CLI::ValidationError& error) {
        return error.what();
    }
    return "";
}

// The place-free part of the scene file's message for `json`: what follows "s.json: /a/b: ".
std::string sceneKeyError(const std::string& json, const std::string& pointer) {
    try {
        loadSceneText(R"({"camera": {"eye": [0, 0, 5], "look_at": [0, 0, 0]}, )" + json + "}", "s.json", "");
    } catch (const Error& error) {
        const std::string message = error.what();
        const std::string place = "s.json: " + pointer + ": ";
        return message.rfind(place, 0) == 0 ? message.substr(place.size()) : "(elsewhere) " + message;
    }
    return "";
}

// Every flag that overrides a scene key refuses what the key refuses, in the same words: the
// ranges live once, in RenderSettings.hpp. The values are those that once crashed or went
// unchecked (--tile 2147483640 rendered black; --spp had no bound).
TEST(RenderFlags, EachFlagRefusesWhatItsSceneKeyRefusesInTheSameWords) {
    struct Pair {
        const char* flag;
        const char* json;
        const char* pointer;
        const char* value;
    };
    const Pair pairs[] = {
        {"--spp", R"("image": {"spp": 70000})", "/image/spp", "70000"},
        {"--tile", R"("image": {"tile": 2147483640})", "/image/tile", "2147483640"},
        {"--width", R"("image": {"width": 0})", "/image/width", "0"},
        {"--height", R"("image": {"height": 2147483648})", "/image/height", "2147483648"},
        {"--max-depth", R"("render": {"max_depth": 65})", "/render/max_depth", "65"},
        {"--seed", R"("render": {"seed": -1})", "/render/seed", "-1"},
        {"--leaf-size", R"("render": {"leaf_size": 0})", "/render/leaf_size", "0"},
    };
    for (const Pair& pair : pairs) {
        const std::string keyError = sceneKeyError(pair.json, pair.pointer);
        EXPECT_NE(keyError.find("must be in ["), std::string::npos) << pair.pointer << ": " << keyError;
        EXPECT_EQ(flagError(std::string(pair.flag) + " " + pair.value), std::string(pair.flag) + ": " + keyError);
    }
    // The limits themselves are accepted by both.
    EXPECT_EQ(flagError("--spp 65536 --tile 65536 --max-depth 64 --leaf-size 1048576 --seed 9223372036854775807"), "");
}

// The CPUs this process may run on, as the kernel counts them.
int usableCpus() {
    cpu_set_t cpus;
    CPU_ZERO(&cpus);
    EXPECT_EQ(::sched_getaffinity(0, sizeof(cpus), &cpus), 0);
    return CPU_COUNT(&cpus);
}

TEST(RenderFlags, ThreadsGoUpToTheCpusThisProcessMayRunOn) {
    const int cpus = usableCpus();
    EXPECT_EQ(flagError("--threads 0"), "");
    EXPECT_EQ(flagError("--threads " + std::to_string(cpus)), "");
    const std::string refusal = flagError("--threads 65535");
    EXPECT_EQ(refusal.rfind("--threads: must be in [0, " + std::to_string(cpus) + "], got 65535", 0), 0u) << refusal;
    EXPECT_NE(refusal.find("this process may run on " + std::to_string(cpus) + " CPUs"), std::string::npos) << refusal;
    EXPECT_NE(flagError("--threads " + std::to_string(cpus + 1)), "");
}

TEST(RenderFlags, AdaptiveFlagsTurnAdaptiveSamplingOnAndSppTurnsItOff) {
    SceneDescription description;
    parseFlags("--max-spp 256").applyTo(description, "scene.json");
    EXPECT_TRUE(description.render.adaptive.on);
    EXPECT_EQ(description.render.adaptive.minSpp, 4);
    EXPECT_EQ(description.render.adaptive.maxSpp, 256);
    parseFlags("--spp 16").applyTo(description, "scene.json");
    EXPECT_FALSE(description.render.adaptive.on);
    EXPECT_EQ(description.render.spp, 16);
    parseFlags("--adaptive").applyTo(description, "scene.json");
    EXPECT_TRUE(description.render.adaptive.on);
    EXPECT_EQ(description.render.adaptive.maxSpp, 256);  // the earlier value stays
    EXPECT_THROW(parseFlags("--spp 4 --adaptive"), CLI::ParseError);
    EXPECT_THROW(parseFlags("--spp 4 --min-spp 4"), CLI::ParseError);
}

// The scene file's image.adaptive and the flags share validateRenderSettings: the same limits with
// the same words, after the file's JSON pointer or the flag's name.
TEST(RenderFlags, AdaptiveLimitsAndMessagesAreTheSceneFilesOnes) {
    struct Case {
        const char* json;     // the image keys
        const char* flags;
        const char* pointer;  // where the file's error is
        const char* flag;     // the flag the command line's error names
    };
    const Case cases[] = {
        {R"("adaptive": {"min_spp": 5})", "--min-spp 5", "/image/adaptive/min_spp", "--min-spp"},
        {R"("adaptive": {"min_spp": 1})", "--min-spp 1", "/image/adaptive/min_spp", "--min-spp"},
        {R"("adaptive": {"max_spp": 50})", "--max-spp 50", "/image/adaptive/max_spp", "--max-spp"},
        {R"("adaptive": {"min_spp": 3})", "--min-spp 3", "/image/adaptive/min_spp", "--min-spp"},
        {R"("adaptive": {"min_spp": 4, "max_spp": 2})", "--min-spp 4 --max-spp 2", "/image/adaptive/max_spp", "--max-spp"},
        {R"("adaptive": {"min_spp": 16, "max_spp": 131072})", "--min-spp 16 --max-spp 131072", "/image/adaptive/max_spp", "--max-spp"},
        {R"("adaptive": {"threshold": 1.5})", "--adaptive-threshold 1.5", "/image/adaptive/threshold", "--adaptive-threshold"},
        {R"("adaptive": {"threshold": -0.1})", "--adaptive-threshold -0.1", "/image/adaptive/threshold", "--adaptive-threshold"},
        {R"("adaptive": {"contrast": 1.5})", "--adaptive-contrast 1.5", "/image/adaptive/contrast", "--adaptive-contrast"},
        {R"("adaptive": {"contrast": -0.1})", "--adaptive-contrast -0.1", "/image/adaptive/contrast", "--adaptive-contrast"},
        {R"("adaptive": {}, "sampling": "random")", "--adaptive --sampling random", "/image/sampling", "--sampling/--no-jitter"},
    };
    for (const Case& c : cases) {
        SCOPED_TRACE(c.flags);
        const std::string scene = std::string(R"({"camera": {"eye": [0, 0, 5], "look_at": [0, 0, 0]}, "image": {)") +
                                  c.json + "}}";
        const auto [fileCode, fileMessage] = errorOf([&] { loadSceneText(scene, "scene.json", ""); });
        EXPECT_EQ(fileCode, static_cast<int>(ExitCode::badInput));
        const std::string filePrefix = std::string("scene.json: ") + c.pointer + ": ";
        ASSERT_EQ(fileMessage.rfind(filePrefix, 0), 0u) << fileMessage;

        SceneDescription description;
        const auto [flagCode, flagMessage] = errorOf([&] { parseFlags(c.flags).applyTo(description, "scene.json"); });
        EXPECT_EQ(flagCode, static_cast<int>(ExitCode::usage));
        const std::string flagPrefix = std::string(c.flag) + ": ";
        ASSERT_EQ(flagMessage.rfind(flagPrefix, 0), 0u) << flagMessage;
        EXPECT_EQ(fileMessage.substr(filePrefix.size()), flagMessage.substr(flagPrefix.size()));
    }
    // A file gives spp or adaptive, not both.
    const auto [code, message] = errorOf([&] {
        loadSceneText(R"({"camera": {"eye": [0, 0, 5], "look_at": [0, 0, 0]}, "image": {"spp": 4, "adaptive": {}}})",
                      "scene.json", "");
    });
    EXPECT_EQ(code, static_cast<int>(ExitCode::badInput));
    EXPECT_NE(message.find("/image/spp: conflicts with /image/adaptive"), std::string::npos) << message;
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

TEST(RenderRequest, NoOutputMayReplaceTheSceneFileOrAFileItReads) {
    TempFolder folder;
    const std::string scene = (folder.work() / "scene.json").string();
    const std::string texture = (folder.work() / "wood.png").string();
    tessera::testing::writeText(scene, "{}");
    tessera::testing::writeText(texture, "png");
    RenderOptions options;
    options.scenePath = scene;
    options.statsPath = scene;
    auto [code, message] = errorOf([&] { RenderRequest request(options, true); });
    EXPECT_EQ(code, static_cast<int>(ExitCode::usage));
    EXPECT_NE(message.find("it is the scene file"), std::string::npos) << message;

    // The same file under another spelling, after loading: a texture the scene reads.
    options.statsPath.clear();
    options.output = (folder.work() / "." / "wood.png").string();
    SceneDescription description;
    description.inputFiles = {scene, texture};
    RenderRequest request(options, true);
    std::tie(code, message) = errorOf([&] { request.fitScene(description); });
    EXPECT_EQ(code, static_cast<int>(ExitCode::usage));
    EXPECT_NE(message.find("a file the scene reads"), std::string::npos) << message;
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
