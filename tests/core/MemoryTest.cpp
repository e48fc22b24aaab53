// Memory limits: MemoryBudget, RenderMemory, and the scene and OBJ loaders refusing an image and
// meshes that would not fit before they make them (docs/reliability.md, "Limits").
#include "tessera/core/Error.hpp"
#include "tessera/core/Image.hpp"
#include "tessera/core/Memory.hpp"
#include "tessera/io/ObjLoader.hpp"
#include "tessera/io/SceneLoader.hpp"
#include "tessera/render/PixelSampler.hpp"
#include "tessera/render/RenderMemory.hpp"
#include "tessera/render/Renderer.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace {

using namespace tessera;

// The message of the input error `load` throws; "" (and a test failure) if it throws none.
template <class Load>
std::string badInputMessage(Load&& load) {
    try {
        load();
    } catch (const Error& error) {
        EXPECT_EQ(error.code(), ExitCode::badInput) << error.what();
        return error.what();
    }
    ADD_FAILURE() << "no error";
    return "";
}

TEST(MemoryBudget, TriangleLimitIsTheBudgetOverThePeakBytesPerTriangle) {
    MemoryBudget budget;
    budget.bytes = 1000.0 * peakBytesPerTriangle + 1.0;
    EXPECT_EQ(budget.triangleLimit(), 1000u);
    budget.bytes = 0.0;  // unknown: no limit
    EXPECT_EQ(budget.triangleLimit(), UINT64_MAX);
}

TEST(MemoryBudget, DescribeNeedSaysTheTrianglesTheMemoryAndTheLimit) {
    MemoryBudget budget;
    budget.bytes = 1024.0 * 1024.0;
    const std::string text = budget.describeNeed(1u << 20);
    EXPECT_NE(text.find("1048576 triangles"), std::string::npos) << text;
    EXPECT_NE(text.find(humanBytes(1048576.0 * peakBytesPerTriangle)), std::string::npos) << text;
    EXPECT_NE(text.find("the limit is 1 MiB"), std::string::npos) << text;
    EXPECT_EQ(humanBytes(1536.0), "1.5 KiB");
    EXPECT_EQ(humanBytes(168.0 * 1024 * 1024 * 1024), "168 GiB");
}

TEST(MemoryBudget, ByDefaultIsWhatTheMachineHasAvailableAndSaysSo) {
    const double available = availableMemoryBytes();
    EXPECT_GT(available, 0.0);
    EXPECT_LE(available, physicalMemoryBytes());
    const MemoryBudget budget;
    EXPECT_GT(budget.bytes, 0.0);
    EXPECT_LE(budget.bytes, physicalMemoryBytes());
    const std::string text = budget.describeNeed(std::uint64_t{1} << 40);
    EXPECT_NE(text.find("this machine has " + humanBytes(budget.bytes) + " available"), std::string::npos) << text;
}

const char* const twoIcospheres = R"({
  "camera": {"eye": [0, 0, 5], "look_at": [0, 0, 0]},
  "objects": [{"type": "icosphere", "subdivisions": 2}, {"type": "sphere"}, {"type": "icosphere", "subdivisions": 3}]
})";

TEST(SceneMemoryLimit, GeneratedMeshesOverTheLimitFailAtTheFirstObjectThatGoesOver) {
    LoadOptions options;
    options.reservesImage = false;  // the meshes alone
    // 320 + 1280 triangles: room for the first icosphere, not for both.
    options.memoryLimitBytes = 1000.0 * peakBytesPerTriangle;
    const std::string message = badInputMessage([&] { loadSceneText(twoIcospheres, "s.json", "", options); });
    EXPECT_NE(message.find("s.json: /objects/2: too large for memory: 1600 triangles"), std::string::npos) << message;
    options.memoryLimitBytes = 1600.0 * peakBytesPerTriangle;
    const SceneDescription fits = loadSceneText(twoIcospheres, "s.json", "", options);
    EXPECT_EQ(fits.scene.triangleCount(), 1600u);
}

TEST(SceneMemoryLimit, GridCellsCountTowardTheLimit) {
    LoadOptions options;
    options.reservesImage = false;  // the meshes alone
    options.memoryLimitBytes = 100.0 * peakBytesPerTriangle;
    const std::string grid = R"({"camera": {"eye": [0, 5, 5], "look_at": [0, 0, 0]},
                                 "objects": [{"type": "grid", "cells": [10, 6]}]})";  // 120 triangles
    const std::string message = badInputMessage([&] { loadSceneText(grid, "g.json", "", options); });
    EXPECT_NE(message.find("/objects/0: too large for memory: 120 triangles"), std::string::npos) << message;
}

// The render's image is set aside before any mesh is counted: a 100 x 100 image (18 bytes a pixel,
// 176 KiB) with one thread's ray packets (max_depth 0: one level) and an icosphere of level 3 (1280
// triangles, 250 KiB) each fit in 300,000 bytes, and together they do not; the message gives each
// part, their sum and the limit.
const char* const imageAndIcosphere = R"({
  "camera": {"eye": [0, 0, 5], "look_at": [0, 0, 0]},
  "image": {"width": 100, "height": 100},
  "render": {"max_depth": 0},
  "objects": [{"type": "icosphere", "subdivisions": 3}]
})";

// What imageAndIcosphere's render sets aside with `--threads 1` (oneThread) and the image sides given.
RenderMemory imageAndIcosphereRender(int side) {
    RenderSettings settings;
    settings.width = settings.height = side;
    settings.maxDepth = 0;
    settings.threads = 1;
    return RenderMemory(settings);
}

void oneThread(RenderSettings& settings) {
    settings.threads = 1;
}

TEST(SceneMemoryLimit, TheImageIsSetAsideBeforeTheMeshes) {
    const RenderMemory render = imageAndIcosphereRender(100);
    const double image = render.bytes();
    ASSERT_EQ(render.name(), "the 100x100 image with its ray packets");
    const double meshes = 1280.0 * peakBytesPerTriangle;
    LoadOptions options;
    options.renderOverrides = oneThread;
    options.memoryLimitBytes = 300000.0;
    ASSERT_LT(image, *options.memoryLimitBytes);
    ASSERT_LT(meshes, *options.memoryLimitBytes);
    const std::string message = badInputMessage([&] { loadSceneText(imageAndIcosphere, "s.json", "", options); });
    EXPECT_NE(message.find("s.json: /objects/0: too large for memory: 1280 triangles need about " + humanBytes(meshes) +
                           " of memory and the 100x100 image with its ray packets " + humanBytes(image) + ", " +
                           humanBytes(image + meshes) +
                           " in all; the limit is " + humanBytes(300000.0)),
              std::string::npos)
        << message;
    // The meshes alone fit, as they did when the image was checked only after loading.
    options.reservesImage = false;
    EXPECT_EQ(loadSceneText(imageAndIcosphere, "s.json", "", options).scene.triangleCount(), 1280u);
    // The image that is set aside is the one the command line asks for.
    options.reservesImage = true;
    options.renderOverrides = [](RenderSettings& settings) {
        settings.width = settings.height = 10;
        settings.threads = 1;
    };
    const SceneDescription small = loadSceneText(imageAndIcosphere, "s.json", "", options);
    EXPECT_EQ(small.render.width, 100) << "the loaded scene keeps the file's settings";
}

TEST(SceneMemoryLimit, AnImageThatAloneDoesNotFitFailsBeforeAnyMeshNamingWhereItsSizeWasGiven) {
    LoadOptions options;
    options.renderOverrides = oneThread;
    options.memoryLimitBytes = 100000.0;  // under the 100 x 100 image's 176 KiB
    const std::string fromFile = badInputMessage([&] { loadSceneText(imageAndIcosphere, "s.json", "", options); });
    EXPECT_NE(fromFile.find("s.json: /image: too large for memory: the 100x100 image with its ray packets needs "
                            "about " + humanBytes(imageAndIcosphereRender(100).bytes()) + "; the limit is " +
                            humanBytes(100000.0)),
              std::string::npos)
        << fromFile;
    options.memoryLimitBytes = 300000.0;
    options.renderOverrides = [](RenderSettings& settings) { settings.width = settings.height = 200; };
    try {
        loadSceneText(imageAndIcosphere, "s.json", "", options);
        ADD_FAILURE() << "no error";
    } catch (const Error& error) {
        EXPECT_EQ(error.code(), ExitCode::usage) << error.what();
        EXPECT_NE(std::string(error.what()).find("--width/--height: too large for memory: the 200x200 image"),
                  std::string::npos)
            << error.what();
    }
}

// Each render thread holds a packet workspace of one level per depth (0 to max_depth), and with
// adaptive sampling a tile's estimates and bandRows + 2 rows of pixel states (a pixel's samples come
// from its sequence, so max_spp holds no memory); they are set aside with the image.
TEST(RenderMemory, EachThreadsPacketLevelsAndAdaptiveTileBuffersAreSetAsideWithTheImage) {
    RenderSettings settings;
    settings.width = 64;
    settings.height = 32;
    settings.threads = 3;
    settings.maxDepth = 5;
    const RenderMemory uniform(settings);
    EXPECT_EQ(uniform.imageBytes, 64.0 * 32.0 * imageBytesPerPixel);
    EXPECT_EQ(uniform.tileBufferBytes, 0.0);
    // Each of 3 threads: 6 levels, each 64 lanes of at least a ray, a hit and a color.
    EXPECT_EQ(uniform.packetBytes, 3.0 * Renderer::packetWorkBytes(5));
    EXPECT_GE(Renderer::packetWorkBytes(5),
              6.0 * 64.0 * static_cast<double>(sizeof(Ray) + sizeof(SurfaceHit) + sizeof(glm::vec3)));
    EXPECT_EQ(Renderer::packetWorkBytes(11), 2.0 * Renderer::packetWorkBytes(5));
    EXPECT_EQ(uniform.bytes(), uniform.imageBytes + uniform.packetBytes);
    EXPECT_EQ(uniform.name(), "the 64x32 image with its ray packets");
    settings.maxDepth = 0;
    EXPECT_EQ(RenderMemory(settings).packetBytes, 3.0 * Renderer::packetWorkBytes(0));
    settings.maxDepth = 5;
    settings.adaptive.on = true;
    settings.adaptive.minSpp = 4;
    settings.adaptive.maxSpp = 1024;
    const RenderMemory adaptive(settings);
    EXPECT_EQ(adaptive.imageBytes, uniform.imageBytes);
    EXPECT_EQ(adaptive.packetBytes, uniform.packetBytes);
    // Each of 3 threads: its 16 x 16 tile's estimates (a mean and a count each) and bandRows rows of
    // 16 pixels, each with sums of doubles; and the first rounds of the whole 64 x 32 image (2^18
    // pixels at once), shared by the threads.
    const double perThread = static_cast<double>(PixelSampler(settings, true).tileBufferBytes(16, 16));
    EXPECT_GE(perThread, 16.0 * 16.0 * 16.0 + PixelSampler::bandRows * 16.0 * 3.0 * 24.0);
    EXPECT_GE(adaptive.tileBufferBytes - 3.0 * perThread, 64.0 * 32.0 * 3.0 * 24.0);
    EXPECT_EQ(adaptive.bytes(), adaptive.imageBytes + adaptive.tileBufferBytes + adaptive.packetBytes);
    settings.adaptive.maxSpp = 65536;
    EXPECT_EQ(RenderMemory(settings).tileBufferBytes, adaptive.tileBufferBytes);
    settings.adaptive.maxSpp = 1024;
    settings.threads = 6;
    EXPECT_EQ(RenderMemory(settings).tileBufferBytes, adaptive.tileBufferBytes + 3.0 * perThread);
    EXPECT_EQ(RenderMemory(settings).packetBytes, 2.0 * adaptive.packetBytes);
    EXPECT_EQ(adaptive.name(), "the 64x32 image with its adaptive tile buffers and ray packets");
}

TEST(ObjMemoryLimit, AnObjWhoseFacesWouldNotFitFailsBeforeItIsParsed) {
    Scene scene;
    const int material = scene.addMaterial(Material{});
    tessera::Warnings warnings;
    ObjOptions options;
    options.memory.bytes = 10.0 * peakBytesPerTriangle;
    options.trianglesBefore = 8;
    const MtlSource none = [](const std::string&, std::string& problem) -> std::optional<std::string> {
        problem = "is not there";
        return std::nullopt;
    };
    // A quad and a triangle: 3 triangles, 11 with the scene's 8.
    const std::string obj = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\nf 1 2 3\n";
    const std::string message =
        badInputMessage([&] { loadObjText(obj, "m.obj", none, options, material, scene, warnings); });
    EXPECT_NE(message.find("m.obj: too large for memory: 11 triangles"), std::string::npos) << message;
    options.trianglesBefore = 7;
    EXPECT_EQ(loadObjText(obj, "m.obj", none, options, material, scene, warnings).triangles.size(), 3u);
}

}  // namespace
