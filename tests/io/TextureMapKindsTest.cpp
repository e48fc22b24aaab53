// The table of texture-map kinds (appearance/TextureMaps.hpp) is the one place the kinds are
// listed: these tests hold every reader and the effect analysis to it, row by row, so that a row
// added or changed there reaches the scene file, the MTL reader and the renderer's switches.

#include "support/TesseraProcess.hpp"

#include "tessera/appearance/TextureMaps.hpp"
#include "tessera/core/Image.hpp"
#include "tessera/io/SceneLoader.hpp"
#include "tessera/render/Effects.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <string>

using namespace tessera;
namespace fs = std::filesystem;

namespace {

const std::string grayPng = TESSERA_SOURCE_DIR "/tests/data/textures/gray2x2.png";

std::size_t indexOf(MapSlot slot) {
    return static_cast<std::size_t>(slot);
}

void writeFile(const fs::path& path, const std::string& text) {
    fs::create_directories(path.parent_path());
    std::ofstream(path) << text;
}

// The map kinds' slots that `material` holds a map in.
std::set<std::size_t> filledSlots(const Material& material) {
    std::set<std::size_t> slots;
    for (const TextureMapKind& kind : textureMapKinds()) {
        if (mapOf(material, kind.slot) != nullptr) {
            slots.insert(indexOf(kind.slot));
        }
    }
    return slots;
}

// The decoded value of gray2x2.png's texel (0, 1), 128/255, in the kind's color space.
float expectedGray(const TextureMapKind& kind) {
    const float stored = 128.0f / 255.0f;
    return kind.colorSpace == ColorSpace::srgb ? srgbToLinear(stored) : stored;
}

// Which map effects the analysis turns on for `scene`.
std::set<std::string> mapEffectsOn(const SceneDescription& d) {
    const EffectSet effects = analyzeEffects(d.scene, d.render);
    std::set<std::string> on;
    for (const TextureMapKind& kind : textureMapKinds()) {
        if (effects.on(mapEffect(kind.slot))) {
            on.insert(kind.effect);
        }
    }
    return on;
}

// One map of `kind` on the material of `d`, loaded as an image, and nothing else: the right slot,
// the file name kept, the color space of the table, and its effect alone switched on.
void expectOnlyThisMap(const SceneDescription& d, const std::string& materialName, const TextureMapKind& kind,
                       const std::string& statement) {
    const int index = d.scene.findMaterial(materialName);
    ASSERT_GE(index, 0) << statement;
    const Material& m = d.scene.material(index);
    EXPECT_EQ(filledSlots(m), std::set<std::size_t>{indexOf(kind.slot)}) << statement;
    const auto* image = dynamic_cast<const ImageTexture*>(mapOf(m, kind.slot).get());
    ASSERT_NE(image, nullptr) << statement;
    EXPECT_EQ(image->image().texel(0, 1)[0], expectedGray(kind)) << statement;
    EXPECT_EQ(fs::path(m.mapFiles[indexOf(kind.slot)]).filename(), "gray.png") << statement;
    EXPECT_EQ(mapEffectsOn(d), std::set<std::string>{kind.effect}) << statement;
}

}  // namespace

TEST(TextureMapKinds, EachRowSitsAtItsSlotWithNamesOfItsOwnAndAKnownEffect) {
    std::set<std::string> sceneKeys;
    std::set<std::string> statements;
    for (std::size_t i = 0; i < mapSlotCount; ++i) {
        const TextureMapKind& kind = textureMapKinds()[i];
        EXPECT_EQ(indexOf(kind.slot), i);
        EXPECT_EQ(&textureMapKind(kind.slot), &kind);
        Effect effect = Effect::shadows;
        ASSERT_TRUE(findEffect(kind.effect, effect)) << kind.effect;
        EXPECT_EQ(mapEffect(kind.slot), effect) << kind.effect;
        EXPECT_TRUE(sceneKeys.insert(kind.sceneKey).second) << kind.sceneKey;
        EXPECT_TRUE(statements.insert(kind.mtlKeyword).second) << kind.mtlKeyword;
        if (kind.mtlAlias != nullptr) {
            EXPECT_TRUE(statements.insert(kind.mtlAlias).second) << kind.mtlAlias;
        }
        Material material;
        EXPECT_EQ(&mapOf(material, kind.slot), &(material.*kind.map));
        // Color maps are stored sRGB-encoded; the others hold data, read as stored.
        const bool colorMap = kind.slot == MapSlot::diffuse || kind.slot == MapSlot::specular;
        EXPECT_EQ(kind.colorSpace, colorMap ? ColorSpace::srgb : ColorSpace::linear) << kind.what;
    }
    // Every member of Material that holds a map is some row's (no map the table forgets).
    Material material;
    const std::shared_ptr<const Texture> Material::*members[] = {
        &Material::texture,  &Material::ambientOcclusionMap, &Material::specularMap, &Material::shininessMap,
        &Material::roughnessMap, &Material::normalMap,       &Material::bumpMap,     &Material::opacityMap};
    for (const auto member : members) {
        bool listed = false;
        for (const TextureMapKind& kind : textureMapKinds()) {
            listed = listed || &mapOf(material, kind.slot) == &(material.*member);
        }
        EXPECT_TRUE(listed);
    }
}

TEST(TextureMapKinds, EverySceneKeyLoadsItsImageIntoItsSlotAndSwitchesOnlyItsEffect) {
    const tessera::testing::TempFolder folder;
    fs::copy_file(grayPng, folder.work() / "gray.png");
    for (const TextureMapKind& kind : textureMapKinds()) {
        const std::string text = std::string(R"({"camera": {"eye": [0, 0, 4], "look_at": [0, 0, 0]},
            "image": {"width": 8, "height": 8},
            "lights": [{"position": [0, 3, 3], "intensity": 5}],
            "materials": {"m": {")") + kind.sceneKey + R"(": {"type": "image", "file": "gray.png"}}},
            "objects": [{"type": "sphere", "center": [0, 0, 0], "radius": 1, "material": "m"}]})";
        expectOnlyThisMap(loadSceneText(text, "scene.json", folder.work().string()), "m", kind, kind.sceneKey);
    }
}

TEST(TextureMapKinds, EveryMtlStatementAndAliasLoadsItsImageIntoItsSlotAndSwitchesOnlyItsEffect) {
    const tessera::testing::TempFolder folder;
    fs::create_directories(folder.work() / "model");
    fs::copy_file(grayPng, folder.work() / "model" / "gray.png");
    writeFile(folder.work() / "model" / "panel.obj",
              "mtllib panel.mtl\nv -1 0 -1\nv 1 0 -1\nv 1 0 1\nv -1 0 1\n"
              "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nusemtl brick\nf 1/1 4/4 3/3 2/2\n");
    const std::string scene = R"({"camera": {"eye": [0, 3, 3], "look_at": [0, 0, 0]},
        "image": {"width": 8, "height": 8},
        "lights": [{"position": [0, 3, 0], "intensity": 5}],
        "objects": [{"type": "mesh", "file": "model/panel.obj"}]})";
    for (const TextureMapKind& kind : textureMapKinds()) {
        for (const char* statement : {kind.mtlKeyword, kind.mtlAlias}) {
            if (statement == nullptr) {
                continue;
            }
            writeFile(folder.work() / "model" / "panel.mtl",
                      std::string("newmtl brick\nKd 0.5 0.5 0.5\n") + statement + " gray.png\n");
            expectOnlyThisMap(loadSceneText(scene, "scene.json", folder.work().string()), "panel.obj/brick", kind,
                              statement);
        }
    }
}
