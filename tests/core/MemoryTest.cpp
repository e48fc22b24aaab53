// Memory limits: MemoryBudget, and the scene and OBJ loaders refusing meshes that would not fit
// before they make them (docs/reliability.md, "Limits").
#include "tessera/core/Error.hpp"
#include "tessera/core/Memory.hpp"
#include "tessera/io/ObjLoader.hpp"
#include "tessera/io/SceneLoader.hpp"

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
    options.memoryLimitBytes = 100.0 * peakBytesPerTriangle;
    const std::string grid = R"({"camera": {"eye": [0, 5, 5], "look_at": [0, 0, 0]},
                                 "objects": [{"type": "grid", "cells": [10, 6]}]})";  // 120 triangles
    const std::string message = badInputMessage([&] { loadSceneText(grid, "g.json", "", options); });
    EXPECT_NE(message.find("/objects/0: too large for memory: 120 triangles"), std::string::npos) << message;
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
