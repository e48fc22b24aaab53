// Tests of animation: tracks and their interpolation, frame selection and shards, scenes posed at a
// frame, and `tessera animate` (resuming, truncated frames, shards, and bit-identity with
// `tessera render --frame`).
#include "support/TesseraProcess.hpp"
#include "tessera/app/AnimationRender.hpp"
#include "tessera/core/Random.hpp"
#include "tessera/geometry/TriangleSoup.hpp"
#include "tessera/io/FrameSet.hpp"
#include "tessera/io/SceneLoader.hpp"
#include "tessera/scene/Animation.hpp"

#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

namespace {

namespace fs = std::filesystem;
using namespace tessera;
using tessera::testing::readText;
using tessera::testing::RunResult;
using tessera::testing::runTessera;
using tessera::testing::TempFolder;
using tessera::testing::writeText;

constexpr std::array<Interpolation, 3> everyInterpolation = {Interpolation::linear, Interpolation::catmullRom,
                                                             Interpolation::ease};

// Keys at uneven frames with values from a fixed PCG32 stream, so every run tests the same curve.
Track<glm::vec3> randomTrack(Interpolation interpolation, int keyCount, std::uint64_t seed) {
    Random random = Random::forPixel(seed, keyCount, static_cast<int>(interpolation));
    std::vector<Keyframe<glm::vec3>> keys;
    double frame = 1.0;
    for (int i = 0; i < keyCount; ++i) {
        keys.push_back({frame, glm::vec3(random.nextFloat(), random.nextFloat(), random.nextFloat()) * 20.0f - 10.0f});
        frame += 1.0 + 9.0 * static_cast<double>(random.nextFloat());
    }
    return Track<glm::vec3>(std::move(keys), interpolation);
}

float distance(const glm::vec3& a, const glm::vec3& b) {
    return glm::length(a - b);
}

TEST(AnimationTest, EveryInterpolationIsExactAtEveryKey) {
    for (const Interpolation interpolation : everyInterpolation) {
        for (std::uint64_t seed = 0; seed < 20; ++seed) {
            const Track<glm::vec3> track = randomTrack(interpolation, 2 + static_cast<int>(seed % 5), seed);
            for (const Keyframe<glm::vec3>& key : track.keys()) {
                const glm::vec3 value = track.at(key.frame);
                EXPECT_EQ(value.x, key.value.x) << interpolationName(interpolation) << " at frame " << key.frame;
                EXPECT_EQ(value.y, key.value.y) << interpolationName(interpolation) << " at frame " << key.frame;
                EXPECT_EQ(value.z, key.value.z) << interpolationName(interpolation) << " at frame " << key.frame;
            }
        }
    }
}

TEST(AnimationTest, TracksHoldTheirEndValuesOutsideTheKeys) {
    for (const Interpolation interpolation : everyInterpolation) {
        const Track<float> track({{3.0, 2.0f}, {7.0, -4.0f}, {9.0, 1.0f}}, interpolation);
        EXPECT_EQ(track.at(1.0), 2.0f);
        EXPECT_EQ(track.at(2.999), 2.0f);
        EXPECT_EQ(track.at(9.5), 1.0f);
        EXPECT_EQ(track.at(100.0), 1.0f);
        const Track<float> single({{5.0, 0.25f}}, interpolation);
        EXPECT_EQ(single.at(1.0), 0.25f);
        EXPECT_EQ(single.at(5.0), 0.25f);
        EXPECT_EQ(single.at(6.5), 0.25f);
    }
}

// Continuity: the value moves by at most a bounded amount per frame (Lipschitz), across keys and
// inside segments alike, so no step from one frame to the next jumps.
TEST(AnimationTest, EveryInterpolationIsContinuousAcrossAndBetweenKeys) {
    constexpr double h = 1e-3;
    for (const Interpolation interpolation : everyInterpolation) {
        for (std::uint64_t seed = 0; seed < 20; ++seed) {
            const Track<glm::vec3> track = randomTrack(interpolation, 5, seed);
            const double first = track.keys().front().frame;
            const double last = track.keys().back().frame;
            // A bound on the slope of these curves (units per frame): keys at most 20 apart per axis
            // (35 in length), at least 1 frame apart, times under 3 for the peak speed of smoothstep
            // (1.5) or of a Hermite segment with its two tangents, and a margin. A jump at a key,
            // of the size of the keys' differences, would exceed it a thousandfold.
            constexpr float bound = 150.0f;
            for (double f = first - 1.0; f <= last + 1.0; f += 0.0625) {
                EXPECT_LE(distance(track.at(f + h), track.at(f - h)), bound * 2.0f * static_cast<float>(h))
                    << interpolationName(interpolation) << " seed " << seed << " frame " << f;
            }
            for (const Keyframe<glm::vec3>& key : track.keys()) {
                EXPECT_LE(distance(track.at(key.frame + h), track.at(key.frame - h)), bound * 2.0f * static_cast<float>(h))
                    << interpolationName(interpolation) << " seed " << seed << " at key " << key.frame;
            }
        }
    }
}

// Catmull-Rom is C1: the slope just before an inner key equals the slope just after it. Linear
// interpolation is not (the test would fail for it), and ease comes to rest at every key.
TEST(AnimationTest, CatmullRomHasContinuousSlopeAndEaseRestsAtKeys) {
    constexpr double h = 1e-3;
    for (std::uint64_t seed = 0; seed < 20; ++seed) {
        const Track<glm::vec3> spline = randomTrack(Interpolation::catmullRom, 5, seed);
        const Track<glm::vec3> eased = randomTrack(Interpolation::ease, 5, seed);
        for (std::size_t k = 1; k + 1 < spline.keys().size(); ++k) {
            const double f = spline.keys()[k].frame;
            const glm::vec3 before = (spline.at(f) - spline.at(f - h)) / static_cast<float>(h);
            const glm::vec3 after = (spline.at(f + h) - spline.at(f)) / static_cast<float>(h);
            // Each one-sided difference is off the slope by h/2 times the second derivative, under
            // 14 * 20 units per frame^2 per axis for these keys: below 0.5 together, where a kink
            // between segments of keys this far apart is of the order of 10.
            EXPECT_LE(distance(before, after), 0.5f) << "seed " << seed << " key " << k;
            const double g = eased.keys()[k].frame;
            const glm::vec3 easedSlope = (eased.at(g + h) - eased.at(g - h)) / static_cast<float>(2.0 * h);
            EXPECT_LE(glm::length(easedSlope), 0.5f) << "seed " << seed << " key " << k;
        }
    }
    // Linear has a kink: the same test finds it.
    const Track<float> linear({{1.0, 0.0f}, {2.0, 10.0f}, {3.0, 0.0f}}, Interpolation::linear);
    EXPECT_GT(std::fabs((linear.at(2.0) - linear.at(2.0 - h)) / h - (linear.at(2.0 + h) - linear.at(2.0)) / h), 19.0);
    const Track<float> spline({{1.0, 0.0f}, {2.0, 10.0f}, {3.0, 0.0f}}, Interpolation::catmullRom);
    EXPECT_LT(std::fabs((spline.at(2.0) - spline.at(2.0 - h)) / h - (spline.at(2.0 + h) - spline.at(2.0)) / h), 0.5);
}

TEST(AnimationTest, KnownValuesBetweenKeys) {
    const Track<float> linear({{1.0, 0.0f}, {5.0, 8.0f}}, Interpolation::linear);
    EXPECT_FLOAT_EQ(linear.at(2.0), 2.0f);
    EXPECT_FLOAT_EQ(linear.at(3.0), 4.0f);
    const Track<float> eased({{1.0, 0.0f}, {5.0, 8.0f}}, Interpolation::ease);
    EXPECT_FLOAT_EQ(eased.at(3.0), 4.0f);                               // smoothstep(1/2) = 1/2
    EXPECT_FLOAT_EQ(eased.at(2.0), 8.0f * (0.0625f * (3.0f - 0.5f)));  // smoothstep(1/4) = 5/32
    // Catmull-Rom through collinear, evenly spaced keys is the straight line.
    const Track<float> spline({{1.0, 0.0f}, {3.0, 2.0f}, {5.0, 4.0f}, {7.0, 6.0f}}, Interpolation::catmullRom);
    for (double f = 3.0; f <= 5.0; f += 0.25) {
        EXPECT_NEAR(spline.at(f), f - 1.0, 1e-5) << "frame " << f;
    }
}

// ---------------------------------------------------------------------------------------------
// Frame selection

TEST(AnimationTest, ShardsPartitionTheFramesExactly) {
    for (const FrameRange range : {FrameRange{1, 1}, FrameRange{1, 48}, FrameRange{7, 23}, FrameRange{10, 11}}) {
        for (int count = 1; count <= 9; ++count) {
            std::vector<int> seen(static_cast<std::size_t>(range.last + 1), 0);
            for (int index = 0; index < count; ++index) {
                const std::vector<int> frames = selectFrames(range, Shard{index, count});
                for (std::size_t i = 0; i < frames.size(); ++i) {
                    EXPECT_EQ(frames[i] % count, index);
                    EXPECT_GE(frames[i], range.first);
                    EXPECT_LE(frames[i], range.last);
                    if (i > 0) {
                        EXPECT_LT(frames[i - 1], frames[i]);
                    }
                    ++seen[static_cast<std::size_t>(frames[i])];
                }
            }
            for (int frame = range.first; frame <= range.last; ++frame) {
                EXPECT_EQ(seen[static_cast<std::size_t>(frame)], 1)
                    << "frame " << frame << " of " << range.first << ":" << range.last << " over " << count << " shards";
            }
        }
    }
}

TEST(AnimationTest, FrameRangesAndShardsParseAndRejectBadText) {
    EXPECT_EQ(parseFrameRange("3:9", 48, "--frames").first, 3);
    EXPECT_EQ(parseFrameRange("3:9", 48, "--frames").last, 9);
    EXPECT_EQ(parseFrameRange("40:", 48, "--frames").last, 48);
    EXPECT_EQ(parseFrameRange(":5", 48, "--frames").first, 1);
    EXPECT_EQ(parseFrameRange("17", 48, "--frames").first, 17);
    EXPECT_EQ(parseFrameRange("17", 48, "--frames").last, 17);
    for (const char* bad : {"", ":", "0:5", "5:49", "9:3", "a:b", "3-9", "-1", "1:2:3", "99999999999"}) {
        try {
            parseFrameRange(bad, 48, "--frames");
            ADD_FAILURE() << "accepted '" << bad << "'";
        } catch (const Error& error) {
            EXPECT_EQ(error.code(), ExitCode::usage) << bad;
            EXPECT_NE(std::string(error.what()).find("--frames"), std::string::npos) << error.what();
        }
    }
    EXPECT_EQ(parseShard("2/5", "--shard").index, 2);
    EXPECT_EQ(parseShard("2/5", "--shard").count, 5);
    for (const char* bad : {"", "5/5", "1/0", "-1/3", "1", "a/b", "1/3/4"}) {
        EXPECT_THROW(parseShard(bad, "--shard"), Error) << bad;
    }
}

TEST(AnimationTest, FrameFilesHaveFourDigitsOrAsManyAsTheCount) {
    EXPECT_EQ(frameFileName(1, 48), "frame_0001.png");
    EXPECT_EQ(frameFileName(48, 48), "frame_0048.png");
    EXPECT_EQ(frameFileName(9999, 9999), "frame_9999.png");
    EXPECT_EQ(frameFileName(7, 12345), "frame_00007.png");
    EXPECT_EQ(frameFileName(1000000, 1000000), "frame_1000000.png");
}

// ---------------------------------------------------------------------------------------------
// Scenes posed at a frame

// A sphere moving along x, an icosphere turning and growing, a light fading, a camera dollying.
const char* const movingScene = R"({
  "camera": {"eye": [0, 1.5, 6], "look_at": [0, 0.5, 0], "fov": 40},
  "image": {"width": 32, "height": 24, "spp": 4},
  "render": {"ambient": 0.1, "background": [0.2, 0.3, 0.4], "max_depth": 2},
  "materials": {"red": {"diffuse": [0.8, 0.2, 0.2], "specular": 0.3, "reflectivity": 0.2}},
  "lights": [{"position": [2, 4, 3], "intensity": 20}, {"position": [-3, 2, 2], "intensity": 5}],
  "objects": [{"type": "sphere", "center": [0, 0.5, 0], "radius": 0.5, "material": "red"},
              {"type": "icosphere", "subdivisions": 2, "radius": 0.4, "transform": {"translate": [1.2, 0.4, 0]}},
              {"type": "plane"}],
  "animation": {
    "frames": 6, "fps": 12,
    "camera": {"eye": {"interpolation": "catmull_rom",
                       "keys": [{"frame": 1, "value": [0, 1.5, 6]}, {"frame": 3, "value": [1, 1.5, 5]},
                                {"frame": 6, "value": [2, 2, 4]}]},
               "fov": {"interpolation": "ease", "keys": [{"frame": 1, "value": 40}, {"frame": 6, "value": 30}]}},
    "objects": [{"object": 0, "translate": {"keys": [{"frame": 1, "value": [-1, 0, 0]}, {"frame": 6, "value": [1, 0, 0]}]}},
                {"object": 1, "rotate": {"keys": [{"frame": 1, "value": [0, 0, 0]}, {"frame": 6, "value": [0, 90, 0]}]},
                              "scale": {"interpolation": "ease", "keys": [{"frame": 1, "value": 1}, {"frame": 6, "value": [1.5, 1, 1]}]}}],
    "lights": [{"light": 1, "intensity": {"keys": [{"frame": 1, "value": 5}, {"frame": 6, "value": 0}]},
                            "color": {"keys": [{"frame": 1, "value": 1}, {"frame": 6, "value": [1, 0.5, 0.2]}]}}]
  }
})";

SceneDescription loadMovingScene() {
    return loadSceneText(movingScene, "moving.json", "");
}

TEST(AnimationTest, LoaderReadsTheAnimationBlock) {
    const SceneDescription description = loadMovingScene();
    const Animation& animation = description.animation;
    ASSERT_TRUE(animation.animated());
    EXPECT_EQ(animation.frameCount, 6);
    EXPECT_DOUBLE_EQ(animation.fps, 12.0);
    EXPECT_EQ(animation.camera.eye.interpolation(), Interpolation::catmullRom);
    EXPECT_EQ(animation.camera.eye.keys().size(), 3u);
    EXPECT_TRUE(animation.camera.lookAt.empty());
    ASSERT_EQ(animation.objects.size(), 2u);
    EXPECT_EQ(animation.objects[1].object, 1u);
    // The parts without a track keep the file's transform (its translation read into render space,
    // whose origin is the camera's eye).
    const RenderSpace& space = description.renderSpace;
    EXPECT_EQ(animation.objects[1].at(4).translate, space.fromWorld({1.2, 0.4, 0.0}));
    EXPECT_EQ(animation.objects[1].at(6).scale, glm::vec3(1.5f, 1.0f, 1.0f));
    ASSERT_EQ(animation.lights.size(), 1u);
    EXPECT_TRUE(animation.lights[0].position.empty());
    EXPECT_FALSE(loadSceneText(R"({"camera": {"eye": [0, 0, 5], "look_at": [0, 0, 0]}})", "still.json", "")
                     .animation.animated());
}

TEST(AnimationTest, PosingMovesObjectsLightsAndCameraToTheirFrameValues) {
    SceneDescription description = loadMovingScene();
    const CameraSettings still = description.camera;
    CameraSettings camera;
    description.animation.pose(6, description.scene, still, camera);
    const RenderSpace& space = description.renderSpace;  // positions below are the file's world ones
    EXPECT_EQ(camera.eye, space.fromWorld({2.0, 2.0, 4.0}));
    EXPECT_EQ(camera.fovDegrees, 30.0f);
    EXPECT_EQ(camera.lookAt, still.lookAt);
    // The sphere's center is at its transform's translation.
    const glm::mat4& sphere = description.scene.objects()[0]->transform().worldFromLocal();
    EXPECT_EQ(glm::vec3(sphere[3]), space.fromWorld({1.0, 0.0, 0.0}));
    EXPECT_EQ(description.scene.lights()[1].intensity, 0.0f);
    EXPECT_EQ(description.scene.lights()[1].color, glm::vec3(1.0f, 0.5f, 0.2f));
    EXPECT_EQ(description.scene.lights()[0].intensity, 20.0f);  // not animated
    const AABB box = description.scene.objects()[0]->worldBounds();
    EXPECT_NEAR(box.min.x, space.fromWorld({0.5, 0.0, 0.0}).x, 1e-5f);
    EXPECT_NEAR(box.max.x, space.fromWorld({1.5, 0.0, 0.0}).x, 1e-5f);
}

TEST(AnimationTest, PosingRebuildsOnlyTheTopLevelTreeNotTheMeshTrees) {
    SceneDescription description = loadMovingScene();
    const auto* soup = dynamic_cast<const TriangleSoup*>(description.scene.objects()[1].get());
    ASSERT_NE(soup, nullptr);
    // The mesh's tree: the wide one its kernel walks (the binary tree is dropped once collapsed).
    const auto treeOf = [soup] {
        const TriangleSoup::Parts& parts = soup->parts();
        return treeWidth(parts.isa) == 8
                   ? std::make_pair(static_cast<const void*>(parts.wide.tree.nodes().data()), parts.wide.tree.nodes().size())
                   : std::make_pair(static_cast<const void*>(parts.narrow.tree.nodes().data()), parts.narrow.tree.nodes().size());
    };
    const auto before = treeOf();
    ASSERT_GT(before.second, 0u);
    CameraSettings camera;
    for (int frame = 1; frame <= 6; ++frame) {
        description.animation.pose(frame, description.scene, description.camera, camera);
        EXPECT_EQ(treeOf(), before) << "frame " << frame;
    }
    // The top-level tree did follow: a ray through the sphere's place in the file (x = 0) misses,
    // and one through its place at frame 6 (x = 1), above the icosphere, meets it at z = 0.3.
    SurfaceHit hit;
    const RenderSpace& space = description.renderSpace;  // the rays are given in world space
    EXPECT_FALSE(description.scene.intersect({space.fromWorld({0.0, 0.9, 5.0}), glm::vec3(0.0f, 0.0f, -1.0f)}, 100.0f, hit));
    ASSERT_TRUE(description.scene.intersect({space.fromWorld({1.0, 0.9, 5.0}), glm::vec3(0.0f, 0.0f, -1.0f)}, 100.0f, hit));
    EXPECT_NEAR(hit.t, 4.7f, 1e-4f);
}

TEST(AnimationTest, AFrameDoesNotDependOnTheFramesPosedBeforeIt) {
    SceneDescription fresh = loadMovingScene();
    const CameraSettings still = fresh.camera;
    const RenderResult direct = renderAnimationFrame(fresh, still, 3, {});
    SceneDescription travelled = loadMovingScene();
    for (const int frame : {6, 1, 5}) {
        renderAnimationFrame(travelled, still, frame, {});
    }
    const RenderResult afterOthers = renderAnimationFrame(travelled, still, 3, {});
    EXPECT_EQ(countDifferentPixels(direct.image, afterOthers.image), 0u);
    const RenderResult other = renderAnimationFrame(travelled, still, 4, {});
    EXPECT_GT(countDifferentPixels(direct.image, other.image), 0u);  // the frames do differ
}

std::string loaderError(const std::string& text) {
    try {
        loadSceneText(text, "anim.json", "");
    } catch (const Error& error) {
        EXPECT_EQ(error.code(), ExitCode::badInput);
        return error.what();
    }
    return "no error";
}

std::string withAnimation(const std::string& block) {
    return R"({"camera": {"eye": [0, 0, 5], "look_at": [0, 0, 0]}, "lights": [{"position": [0, 5, 0]}],
               "objects": [{"type": "sphere"}], "animation": )" + block + "}";
}

TEST(AnimationTest, BadAnimationBlocksNameThePlaceAndTheProblem) {
    const std::vector<std::pair<std::string, std::string>> cases = {
        {R"({"fps": 24})", "/animation: missing key 'frames'"},
        {R"({"frames": 0})", "/animation/frames: must be in [1, 1000000]"},
        {R"({"frames": 4, "fsp": 24})", "unknown key 'fsp' (did you mean 'fps'?)"},
        {R"({"frames": 4, "camera": {"eye": {"keys": []}}})", "/animation/camera/eye/keys: expected a non-empty array"},
        {R"({"frames": 4, "camera": {"eye": {"interpolation": "cubic", "keys": [{"frame": 1, "value": [0, 0, 5]}]}}})",
         "/animation/camera/eye/interpolation: unknown interpolation 'cubic'"},
        {R"({"frames": 4, "camera": {"fov": {"keys": [{"frame": 2, "value": 30}, {"frame": 2, "value": 40}]}}})",
         "/animation/camera/fov/keys/1/frame: must be greater than the previous key's frame 2"},
        {R"({"frames": 4, "camera": {"fov": {"keys": [{"frame": 5, "value": 30}]}}})",
         "/animation/camera/fov/keys/0/frame: must be in [1, 4]"},
        {R"({"frames": 4, "camera": {"fov": {"keys": [{"frame": 1}]}}})", "/animation/camera/fov/keys/0: missing key 'value'"},
        {R"({"frames": 4, "camera": {"eye": {"keys": [{"frame": 1, "value": [0, 0, 5]}, {"frame": 3, "value": [0, 0, -5]}]}}})",
         "/animation/camera: the camera's look_at must differ from eye at frame 2"},
        {R"({"frames": 4, "objects": [{"object": 1}]})", "/animation/objects/0/object: must be in [0, 0], got 1"},
        {R"({"frames": 4, "objects": [{"object": 0}, {"object": 0}]})",
         "/animation/objects/1/object: object 0 is animated already by /animation/objects/0"},
        {R"({"frames": 5, "objects": [{"object": 0, "scale": {"keys": [{"frame": 1, "value": 1}, {"frame": 5, "value": -1}]}}]})",
         "/animation/objects/0/scale: is zero on an axis at frame 3"},
        // Between the keys 0 and 0 at frames 3 and 5 the spline dips below 0 on its way up to 10.
        {R"({"frames": 9, "lights": [{"light": 0, "intensity": {"interpolation": "catmull_rom", "keys": [
             {"frame": 1, "value": 10}, {"frame": 3, "value": 0}, {"frame": 5, "value": 0}, {"frame": 9, "value": 10}]}}]})",
         "/animation/lights/0/intensity: goes below 0 at frame 4"},
        {R"({"frames": 4, "lights": [{"light": 0, "color": {"keys": [{"frame": 1, "value": -1}]}}]})",
         "/animation/lights/0/color/keys/0/value: color components must be >= 0"},
    };
    for (const auto& [block, expected] : cases) {
        const std::string message = loaderError(withAnimation(block));
        EXPECT_NE(message.find(expected), std::string::npos) << "got: " << message << "\nexpected: " << expected;
    }
}

// ---------------------------------------------------------------------------------------------
// `tessera animate` and `tessera render --frame`, as the executable runs them

std::set<std::string> frameFiles(const fs::path& folder) {
    std::set<std::string> names;
    for (const auto& entry : fs::directory_iterator(folder)) {
        names.insert(entry.path().filename().string());
    }
    return names;
}

std::set<std::string> expectedFrames(std::initializer_list<int> frames) {
    std::set<std::string> names;
    for (const int frame : frames) {
        names.insert(frameFileName(frame, 6));
    }
    return names;
}

TEST(AnimationTest, AnimateFrameIsBitIdenticalToRenderFrame) {
    TempFolder folder;
    writeText(folder.work() / "moving.json", movingScene);
    const RunResult animate = runTessera(folder, "animate moving.json -o frames --threads 2");
    ASSERT_EQ(animate.exitCode, 0) << animate.err;
    EXPECT_EQ(frameFiles(folder.work() / "frames"), expectedFrames({1, 2, 3, 4, 5, 6}));
    for (const int frame : {1, 4, 6}) {
        const std::string still = "still" + std::to_string(frame) + ".png";
        // Another thread count and tile size: the image depends on neither.
        const RunResult render = runTessera(folder, "render moving.json --frame " + std::to_string(frame) + " -o " + still +
                                               " --threads 1 --tile 5 --quiet");
        ASSERT_EQ(render.exitCode, 0) << render.err;
        const std::string animated = readText(folder.work() / "frames" / frameFileName(frame, 6));
        EXPECT_FALSE(animated.empty());
        EXPECT_TRUE(animated == readText(folder.work() / still)) << "frame " << frame;
    }
    // Frames differ from each other (the animation moves) and from the still scene.
    EXPECT_NE(readText(folder.work() / "frames" / frameFileName(1, 6)), readText(folder.work() / "frames" / frameFileName(2, 6)));
    ASSERT_EQ(runTessera(folder, "render moving.json -o unposed.png --quiet").exitCode, 0);
    EXPECT_NE(readText(folder.work() / "unposed.png"), readText(folder.work() / "still4.png"));
}

TEST(AnimationTest, AnimateResumesSkippingFinishedFramesAndRerendersATruncatedOne) {
    TempFolder folder;
    writeText(folder.work() / "moving.json", movingScene);
    ASSERT_EQ(runTessera(folder, "animate moving.json -o frames --frames 1:3").exitCode, 0);
    EXPECT_EQ(frameFiles(folder.work() / "frames"), expectedFrames({1, 2, 3}));
    const fs::path second = folder.work() / "frames" / frameFileName(2, 6);
    const std::string complete = readText(second);
    // Frame 1 is replaced by a marker that decodes as a valid PNG of the right size would: a run that
    // rendered it again would overwrite it. Copy frame 3 over frame 1 for that.
    const fs::path first = folder.work() / "frames" / frameFileName(1, 6);
    const std::string third = readText(folder.work() / "frames" / frameFileName(3, 6));
    writeText(first, third);
    // Frame 2 is cut short, as an interrupted copy would leave it.
    writeText(second, complete.substr(0, complete.size() / 2));

    const RunResult resumed = runTessera(folder, "animate moving.json -o frames");
    ASSERT_EQ(resumed.exitCode, 0) << resumed.err;
    EXPECT_EQ(frameFiles(folder.work() / "frames"), expectedFrames({1, 2, 3, 4, 5, 6}));
    EXPECT_EQ(readText(first), third) << "frame 1 was complete on disk and should have been skipped";
    EXPECT_TRUE(readText(second) == complete) << "the truncated frame 2 should have been rendered again";
    EXPECT_NE(resumed.err.find(second.filename().string() + " does not decode"), std::string::npos) << resumed.err;
    EXPECT_NE(resumed.out.find("4 frames rendered (1 again, damaged on disk), 2 on disk skipped"), std::string::npos)
        << resumed.out;
    EXPECT_EQ(resumed.out.find("frame 1 "), std::string::npos) << resumed.out;
    EXPECT_NE(resumed.out.find("frame 5 "), std::string::npos) << resumed.out;

    // --force renders every frame again, frame 1 included.
    const RunResult forced = runTessera(folder, "animate moving.json -o frames --force --frames 1:2 --quiet");
    ASSERT_EQ(forced.exitCode, 0) << forced.err;
    EXPECT_NE(readText(first), third);
    EXPECT_TRUE(readText(second) == complete);
}

TEST(AnimationTest, ShardsTogetherWriteExactlyTheFramesOfOneRun) {
    TempFolder folder;
    writeText(folder.work() / "moving.json", movingScene);
    ASSERT_EQ(runTessera(folder, "animate moving.json -o whole --quiet").exitCode, 0);
    for (int index = 0; index < 4; ++index) {
        const RunResult shard = runTessera(folder, "animate moving.json -o shard" + std::to_string(index) + " --quiet --shard " +
                                              std::to_string(index) + "/4");
        ASSERT_EQ(shard.exitCode, 0) << shard.err;
    }
    EXPECT_EQ(frameFiles(folder.work() / "shard0"), expectedFrames({4}));
    EXPECT_EQ(frameFiles(folder.work() / "shard1"), expectedFrames({1, 5}));
    EXPECT_EQ(frameFiles(folder.work() / "shard2"), expectedFrames({2, 6}));
    EXPECT_EQ(frameFiles(folder.work() / "shard3"), expectedFrames({3}));
    for (int frame = 1; frame <= 6; ++frame) {
        const std::string name = frameFileName(frame, 6);
        EXPECT_TRUE(readText(folder.work() / ("shard" + std::to_string(frame % 4)) / name) ==
                    readText(folder.work() / "whole" / name))
            << name;
    }
}

TEST(AnimationTest, AnimateAndRenderFrameRejectBadUsageWithExitCode2) {
    TempFolder folder;
    writeText(folder.work() / "moving.json", movingScene);
    writeText(folder.work() / "still.json", R"({"camera": {"eye": [0, 0, 5], "look_at": [0, 0, 0]}})");
    writeText(folder.work() / "afile", "x");
    const std::vector<std::pair<std::string, std::string>> cases = {
        {"animate moving.json --frames 2:9", "--frames: '2:9' reaches outside the animation's frames 1 to 6"},
        {"animate moving.json --shard 4/4", "--shard: shard index must be in [0, N)"},
        {"animate still.json", "the scene has no \"animation\" block"},
        {"animate moving.json -o afile", "'afile' is a file"},
        {"render moving.json --frame 7", "--frame: frame 7 is outside the animation's frames 1 to 6"},
        {"render still.json --frame 1", "--frame: the scene has no \"animation\" block"},
    };
    for (const auto& [arguments, expected] : cases) {
        const RunResult run = runTessera(folder, arguments);
        EXPECT_EQ(run.exitCode, 2) << arguments << ": " << run.err;
        EXPECT_NE(run.err.find(expected), std::string::npos) << arguments << ": " << run.err;
    }
    EXPECT_FALSE(fs::exists(folder.work() / "moving"));
    EXPECT_FALSE(fs::exists(folder.work() / "still"));
}

}  // namespace
