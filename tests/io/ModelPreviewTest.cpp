// One-command previews (io/ModelPreview.hpp): `tessera render model.obj` frames the model with an
// automatic camera and lights it; --eye, --look-at and --fov place the camera of any scene.

#include "support/TesseraProcess.hpp"

#include "tessera/io/ModelPreview.hpp"
#include "tessera/render/Renderer.hpp"

#include <glm/geometric.hpp>
#include <glm/trigonometric.hpp>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>

using namespace tessera;
using tessera::testing::TempFolder;
namespace fs = std::filesystem;

namespace {

// The corners of `box` as the camera sees them: each in front of the eye, and inside the view of an
// image `aspect` times as wide as tall.
void expectEveryCornerInView(const CameraSettings& camera, const AABB& box, float aspect) {
    const glm::vec3 forward = glm::normalize(camera.lookAt - camera.eye);
    const glm::vec3 right = glm::normalize(glm::cross(forward, camera.up));
    const glm::vec3 up = glm::cross(right, forward);
    const float halfHeight = std::tan(0.5f * glm::radians(camera.fovDegrees));
    for (int corner = 0; corner < 8; ++corner) {
        const glm::vec3 p((corner & 1) ? box.max.x : box.min.x, (corner & 2) ? box.max.y : box.min.y,
                          (corner & 4) ? box.max.z : box.min.z);
        const glm::vec3 v = p - camera.eye;
        const float depth = glm::dot(v, forward);
        ASSERT_GT(depth, 0.0f) << "corner " << corner;
        EXPECT_LE(std::fabs(glm::dot(v, up) / depth), halfHeight) << "corner " << corner;
        EXPECT_LE(std::fabs(glm::dot(v, right) / depth), halfHeight * aspect) << "corner " << corner;
    }
}

AABB boxOf(const glm::vec3& min, const glm::vec3& max) {
    AABB box;
    box.grow(min);
    box.grow(max);
    return box;
}

// A tetrahedron around `center` of size `size`, with an MTL beside it that colors it red.
void writeModel(const fs::path& folder, const glm::vec3& center, float size) {
    std::string obj = "mtllib model.mtl\n";
    const glm::vec3 corners[4] = {{1, 1, 1}, {-1, -1, 1}, {-1, 1, -1}, {1, -1, -1}};
    for (const glm::vec3& c : corners) {
        const glm::vec3 p = center + size * c;
        obj += "v " + std::to_string(p.x) + " " + std::to_string(p.y) + " " + std::to_string(p.z) + "\n";
    }
    obj += "usemtl red\nf 1 2 3\nf 1 4 2\nf 1 3 4\nf 2 4 3\n";
    tessera::testing::writeText(folder / "model.obj", obj);
    tessera::testing::writeText(folder / "model.mtl", "newmtl red\nKd 0.9 0.1 0.1\n");
}

}  // namespace

TEST(ModelPreview, TheAutomaticCameraSeesTheWholeBoxOfAnyShapeSizeAndPlace) {
    const AABB boxes[] = {
        boxOf({-1, -1, -1}, {1, 1, 1}),          boxOf({0, 0, 0}, {10, 0, 10}),       // a flat floor
        boxOf({-0.001f, 0, 0}, {0.001f, 0.002f, 0.001f}), boxOf({1e4f, 1e4f, 1e4f}, {1e4f + 3, 1e4f + 1, 1e4f + 2}),
        boxOf({0, 0, 0}, {0.1f, 20, 0.1f}),      boxOf({-50, -1, -1}, {50, 1, 1}),     // a pole, a rail
    };
    for (const AABB& box : boxes) {
        const CameraSettings camera = framingCamera(box, 40.0f);
        EXPECT_EQ(camera.lookAt, box.center());
        EXPECT_GT(camera.eye.y, camera.lookAt.y);  // seen from above: a three-quarter view
        expectEveryCornerInView(camera, box, 800.0f / 600.0f);
        expectEveryCornerInView(camera, box, 1.0f);
    }
}

TEST(ModelPreview, APreviewFramesTheModelWithItsOwnMaterialsAndLightsIt) {
    const TempFolder folder;
    writeModel(folder.work(), glm::vec3(100, 5, -30), 2.0f);
    SceneDescription d = loadModelPreview((folder.work() / "model.obj").string());
    EXPECT_EQ(d.scene.triangleCount(), 4u);
    EXPECT_EQ(d.worldCamera.lookAt, glm::vec3(100, 5, -30));
    EXPECT_EQ(d.scene.lights().size(), 2u);
    EXPECT_GE(d.scene.findMaterial("model.obj/red"), 0);
    // The model fills the middle of the image, lit and red.
    d.render.width = 40;
    d.render.height = 30;
    d.render.spp = 1;
    const RenderResult result = Renderer(d.scene, d.camera, d.render).render();
    const glm::vec3 middle = result.image.at(20, 15);
    EXPECT_GT(middle.r, 4.0f * middle.g);  // the red model, not the gray background
    float brightest = 0.0f;                // and some face of it lit by the rig, not ambient light alone
    for (int y = 0; y < 30; ++y) {
        for (int x = 0; x < 40; ++x) {
            brightest = std::max(brightest, result.image.at(x, y).r);
        }
    }
    EXPECT_GT(brightest, 0.3f);
    EXPECT_TRUE(d.outputPath.empty());  // the command line names the image after the model
}

TEST(ModelPreview, RenderAndInfoTakeAnObjAndRenderWritesItsNameDotPng) {
    const TempFolder folder;
    writeModel(folder.work(), glm::vec3(0), 1.0f);
    const auto render = tessera::testing::runTessera(folder, "render model.obj --width 64 --height 48 --quiet");
    ASSERT_EQ(render.exitCode, 0) << render.err;
    EXPECT_TRUE(fs::is_regular_file(folder.work() / "model.png"));
    const auto info = tessera::testing::runTessera(folder, "info MODEL.OBJ");
    EXPECT_NE(info.exitCode, 0);  // no such file: the name is taken as written
    const auto infoOk = tessera::testing::runTessera(folder, "info model.obj");
    ASSERT_EQ(infoOk.exitCode, 0) << infoOk.err;
    EXPECT_NE(infoOk.out.find("triangles  4\n"), std::string::npos) << infoOk.out;
}

TEST(ModelPreview, EyeLookAtAndFovPlaceTheCameraOfAnySceneCenteringRenderSpaceOnTheEye) {
    const TempFolder folder;
    writeModel(folder.work(), glm::vec3(0), 1.0f);
    LoadOptions options;
    options.camera.eye = glm::dvec3(0, 0, 9);
    options.camera.lookAt = glm::dvec3(0, 1, 0);
    options.camera.fovDegrees = 25.0f;
    const SceneDescription d = loadSceneFile((folder.work() / "model.obj").string(), options);
    EXPECT_EQ(d.renderSpace.worldOrigin, glm::dvec3(0, 0, 9));
    EXPECT_EQ(d.camera.eye, glm::vec3(0.0f));
    EXPECT_EQ(d.worldCamera.eye, glm::vec3(0, 0, 9));
    EXPECT_EQ(d.worldCamera.lookAt, glm::vec3(0, 1, 0));
    EXPECT_EQ(d.camera.lookAt, glm::vec3(0, 1, -9));
    EXPECT_EQ(d.camera.fovDegrees, 25.0f);

    // The same flags on a scene file; bad values are usage errors naming the flag.
    const auto placed = tessera::testing::runTessera(
        folder, std::string("render ") + TESSERA_SOURCE_DIR "/scenes/cornell.json -o c.png --width 16 --height 16 "
                "--spp 1 --quiet --eye 0,1,3 --look-at 0,1,0 --fov 60");
    EXPECT_EQ(placed.exitCode, 0) << placed.err;
    for (const char* bad : {"--eye 1,2", "--eye 1,2,3,4", "--eye 1,x,3", "--look-at 0,nan,0", "--fov 0", "--fov 180"}) {
        const auto run = tessera::testing::runTessera(folder, std::string("render model.obj -o x.png ") + bad);
        EXPECT_EQ(run.exitCode, 2) << bad << ": " << run.err;
        EXPECT_NE(run.err.find(std::string(bad).substr(0, std::string(bad).find(' '))), std::string::npos) << run.err;
        EXPECT_FALSE(fs::exists(folder.work() / "x.png")) << bad;
    }
    const auto same = tessera::testing::runTessera(folder, "render model.obj -o x.png --eye 0,0,0 --look-at 0,0,0");
    EXPECT_EQ(same.exitCode, 2) << same.err;
}
