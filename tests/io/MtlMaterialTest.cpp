// MTL materials as their exporters mean them (issue 16; the rules table of docs/scene-format.md,
// "MTL materials"): one test per row, each on an MTL text written here, and the transmission
// filter (Tf) in a render.

#include "tessera/appearance/Material.hpp"
#include "tessera/geometry/Sphere.hpp"
#include "tessera/core/Error.hpp"
#include "tessera/io/ObjLoader.hpp"
#include "tessera/io/SceneLoader.hpp"
#include "tessera/render/Renderer.hpp"
#include "tessera/scene/Scene.hpp"

#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <vector>

namespace {

using namespace tessera;

// The material that an OBJ triangle gets from one MTL material whose statements are `body`.
Material mtlMaterial(const std::string& body) {
    Scene scene;
    const int fallback = scene.addMaterial(Material{});
    tessera::Warnings warnings;
    const MtlSource mtl = [&](const std::string&, std::string&) -> std::optional<std::string> {
        return "newmtl m\n" + body + "\n";
    };
    const Mesh mesh = loadObjText("mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl m\nf 1 2 3\n", "t.obj", mtl,
                                  ObjOptions{}, fallback, scene, warnings);
    EXPECT_EQ(mesh.materials.size(), 1u);
    return scene.material(mesh.materials.empty() ? fallback : mesh.materials[0]);
}

// Maya and other exporters: a glass illum on every material, with Ni 1, Tf 1 and no d. Opaque, as
// other importers render it (its specular highlight stays).
TEST(MtlMaterial, GlassIllumWithIndexOneAndNoDissolveIsOpaque) {
    for (const char* illum : {"illum 4", "illum 6", "illum 7"}) {
        const Material m = mtlMaterial(std::string(illum) + "\nKd 0.5 0.4 0.3\nKs 0.5 0.5 0.5\nNi 1.00\nTf 1 1 1");
        EXPECT_EQ(m.transparency, 0.0f) << illum;
        EXPECT_EQ(m.reflectivity, 0.0f) << illum;
        EXPECT_EQ(m.specular, glm::vec3(0.5f)) << illum;
    }
    EXPECT_EQ(mtlMaterial("illum 4\nKd 0.5 0.5 0.5").transparency, 0.0f);  // no Ni: index 1
}

TEST(MtlMaterial, GlassIllumWithAnotherIndexIsGlassThatBendsLight) {
    const Material m = mtlMaterial("illum 4\nNi 1.5");
    EXPECT_EQ(m.transparency, 1.0f);
    EXPECT_EQ(m.ior, 1.5f);
    EXPECT_EQ(m.transmissionFilter, glm::vec3(1.0f));  // no Tf: nothing filtered
}

// McGuire's CornellBox-Water.mtl: illum 7, Ni 1.33, Tf 0.10.
TEST(MtlMaterial, CornellWaterStaysGlassAndFiltersWhatItTransmits) {
    const Material m = mtlMaterial("Ka 0.01 0.01 0.01\nKd 0.01 0.01 0.01\nKs 0.30 0.30 0.30\nTf 0.10 0.10 0.10\n"
                                   "Ns 200\nNi 1.33\nillum 7");
    EXPECT_EQ(m.transparency, 1.0f);
    EXPECT_EQ(m.ior, 1.33f);
    EXPECT_EQ(m.transmissionFilter, glm::vec3(0.1f));
}

TEST(MtlMaterial, DissolveLetsLightThroughUnbentWhateverTheIllum) {
    const Material d = mtlMaterial("illum 2\nd 0.25\nNi 1.5");
    EXPECT_EQ(d.transparency, 0.75f);
    EXPECT_EQ(d.ior, 1.0f);
    const Material tr = mtlMaterial("illum 2\nTr 0.25");
    EXPECT_EQ(tr.transparency, 0.25f);
    EXPECT_EQ(tr.ior, 1.0f);
    const Material glassIndexOne = mtlMaterial("illum 6\nNi 1\nd 0.5");
    EXPECT_EQ(glassIndexOne.transparency, 0.5f);
    EXPECT_EQ(glassIndexOne.ior, 1.0f);
}

TEST(MtlMaterial, PartlyDissolvedGlassBendsTheLightItLetsThroughAndFiltersIt) {
    const Material m = mtlMaterial("illum 4\nNi 1.5\nd 0.5\nTf 0.2 0.4 0.6");
    EXPECT_EQ(m.transparency, 0.5f);
    EXPECT_EQ(m.ior, 1.5f);
    EXPECT_EQ(m.transmissionFilter, glm::vec3(0.2f, 0.4f, 0.6f));
}

TEST(MtlMaterial, TfMattersOnlyWhereLightIsTransmittedAndAStatedZeroIsKept) {
    EXPECT_EQ(mtlMaterial("illum 2\nTf 0.5 0.5 0.5").transmissionFilter, glm::vec3(1.0f));  // opaque
    EXPECT_EQ(mtlMaterial("illum 4\nNi 1.5\nTf 0 0 0").transmissionFilter, glm::vec3(0.0f));  // black glass
    EXPECT_EQ(mtlMaterial("illum 4\nNi 1.5\nKt 0.5 0.5 0.5").transmissionFilter, glm::vec3(0.5f));  // old name
}

TEST(MtlMaterial, MirrorIllumsStillReflect) {
    EXPECT_EQ(mtlMaterial("illum 3\nKs 0.8 0.7 0.6").reflectivity, 0.8f);
    EXPECT_EQ(mtlMaterial("illum 5\nKs 0.8 0.7 0.6").transparency, 0.0f);
}

// A sphere of index 1 (no bending, no Fresnel reflection) in front of a white background: the
// camera ray crosses two surfaces, each multiplying by the filter.
TEST(MtlMaterial, TheTransmissionFilterMultipliesRefractedLightAtEachSurface) {
    Scene scene;
    Material glass;
    glass.transparency = 1.0f;
    glass.ior = 1.0f;
    glass.transmissionFilter = {0.5f, 1.0f, 0.25f};
    scene.addMaterial(glass);
    scene.addObject(std::make_unique<Sphere>(glm::vec3(0.0f), 1.0f));
    scene.build();
    RenderSettings settings;
    settings.width = 9;
    settings.height = 9;
    settings.ambient = glm::vec3(0.0f);
    settings.background = glm::vec3(1.0f);
    CameraSettings camera;
    camera.eye = {0.0f, 0.0f, 5.0f};
    camera.fovDegrees = 20.0f;
    const RenderResult result = Renderer(scene, camera, settings).render();
    EXPECT_EQ(result.image.at(4, 4), glm::vec3(0.25f, 1.0f, 0.0625f));
    EXPECT_EQ(result.image.at(0, 0), glm::vec3(1.0f));  // beside the sphere: the background
    EXPECT_GT(result.rays.refraction, 0u);
}

}  // namespace

namespace {

std::string sceneWithMaterial(const std::string& keys) {
    return R"({"camera": {"eye": [0, 0, 3], "look_at": [0, 0, 0]}, "materials": {"tinted": {)" + keys +
           R"(}}, "objects": [{"type": "sphere", "material": "tinted"}]})";
}

}  // namespace

// A scene file's material sets what Tf sets: the filter of the light it refracts.
TEST(MtlMaterial, SceneFileTransmissionFilterIsTheMtlsTf) {
    const SceneDescription tinted = loadSceneText(
        sceneWithMaterial(R"("transparency": 1, "ior": 1.33, "transmission_filter": [0.1, 0.5, 1])"), "s.json", "");
    const int index = tinted.scene.findMaterial("tinted");
    ASSERT_GE(index, 0);
    EXPECT_EQ(tinted.scene.material(index).transmissionFilter, glm::vec3(0.1f, 0.5f, 1.0f));
    EXPECT_EQ(loadSceneText(sceneWithMaterial(R"("transparency": 1)"), "s.json", "").scene.material(index).transmissionFilter,
              glm::vec3(1.0f));
    for (const char* bad : {R"("transmission_filter": [0.5, 1.5, 0.5])", R"("transmission_filter": -0.1)"}) {
        try {
            loadSceneText(sceneWithMaterial(bad), "s.json", "");
            ADD_FAILURE() << bad << " was accepted";
        } catch (const Error& error) {
            EXPECT_EQ(error.code(), ExitCode::badInput);
            EXPECT_NE(std::string(error.what()).find("/materials/tinted/transmission_filter"), std::string::npos)
                << error.what();
        }
    }
}
