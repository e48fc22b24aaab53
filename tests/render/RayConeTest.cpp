// Ray cones (Akenine-Moller et al. 2019): the camera's pixel spread, the footprint on a plane against
// its closed form, the cone through a flat mirror and a glass slab, and the renders that filtering
// must leave as they were.

#include "tessera/appearance/Material.hpp"
#include "tessera/appearance/Texture.hpp"
#include "tessera/core/Random.hpp"
#include "tessera/geometry/Plane.hpp"
#include "tessera/render/Effects.hpp"
#include "tessera/render/RayCone.hpp"
#include "tessera/render/Renderer.hpp"
#include "tessera/scene/Scene.hpp"

#include <glm/geometric.hpp>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <vector>

using namespace tessera;

namespace {

constexpr double pi = 3.14159265358979323846;

TEST(RayCone, TheCameraConeIsThePixelsSpreadAngleOverTheSamplesPerSide) {
    CameraSettings camera;
    camera.fovDegrees = 90.0f;  // tan(45 degrees) = 1
    const RayCone one = cameraRayCone(camera, 100, 1);
    EXPECT_EQ(one.width, 0.0f);
    EXPECT_FLOAT_EQ(one.spreadAngle, static_cast<float>(std::atan(2.0 / 100.0)));
    EXPECT_FLOAT_EQ(cameraRayCone(camera, 100, 4).spreadAngle, one.spreadAngle / 4.0f);
}

TEST(RayCone, TheFootprintOnAPlaneIsTheClosedFormAtEveryDistanceAndAngle) {
    // A plane y = 0 (uv in scene units) seen from height d at angle theta from its normal: the ray
    // meets it at t = d / cos(theta), where the cone is a t wide and its section on the plane an
    // ellipse a t wide and a t / cos(theta) long, of the area of a circle a t / sqrt(cos(theta))
    // = a d / cos^1.5(theta) across. An image of 256 texels per uv unit then calls for level
    // log2(256 a d / cos^1.5(theta)).
    const Plane plane(glm::vec3(0.0f), glm::vec3(0.0f, 1.0f, 0.0f));
    const RayCone cone{0.0f, 0.002f};
    const ImageTexture texture(std::make_shared<TextureImage>(TextureImage{64, 64, 1, std::vector<float>(64 * 64, 0.5f)}),
                               TextureMapping{{4.0f, 4.0f}, {0.0f, 0.0f}, WrapMode::repeat});
    for (const double d : {0.5, 2.0, 10.0}) {
        for (const double degrees : {0.0, 30.0, 60.0, 80.0}) {
            const double theta = degrees * pi / 180.0;
            const glm::vec3 direction(static_cast<float>(std::sin(theta)), static_cast<float>(-std::cos(theta)), 0.0f);
            SurfaceHit hit;
            ASSERT_TRUE(plane.intersect(Ray{glm::vec3(0.0f, static_cast<float>(d), 0.0f), direction}, 1e9f, hit));
            const double expected = 0.002 * d / std::pow(std::cos(theta), 1.5);
            const float footprint = uvFootprint(cone, hit, direction);
            EXPECT_NEAR(footprint, expected, 1e-5 * expected) << "d " << d << ", theta " << degrees;
            EXPECT_NEAR(texture.level(footprint), std::log2(256.0 * expected), 1e-4) << "d " << d << ", theta " << degrees;
        }
    }
}

TEST(RayCone, AConeThroughFlatMirrorsGrowsAsTheUnfoldedPathWould) {
    // Mirror after mirror at distances t1, t2, t3 and a hit t4 past the last: the width there is the
    // width of the straight ray at t1 + t2 + t3 + t4, and the spread is the camera's.
    const RayCone camera{0.0f, 0.0015f};
    const float legs[] = {2.5f, 0.75f, 4.0f};
    RayCone cone = camera;
    float travelled = 0.0f;
    for (const float t : legs) {
        cone = cone.reflected(t);
        travelled += t;
        EXPECT_FLOAT_EQ(cone.width, camera.widthAt(travelled));
        EXPECT_EQ(cone.spreadAngle, camera.spreadAngle);
    }
    EXPECT_FLOAT_EQ(cone.widthAt(1.25f), camera.widthAt(travelled + 1.25f));
    // A cone that starts wide keeps its start as well.
    const RayCone wide{0.1f, 0.01f};
    EXPECT_FLOAT_EQ(wide.reflected(2.0f).widthAt(3.0f), 0.1f + 0.01f * 5.0f);
}

TEST(RayCone, AFlatGlassSlabGivesBackTheSpreadItTook) {
    const RayCone camera{0.0f, 0.002f};
    const RayCone inside = camera.refracted(3.0f, 1.0f / 1.5f);  // into glass: spreads slower
    EXPECT_FLOAT_EQ(inside.width, 0.006f);
    EXPECT_FLOAT_EQ(inside.spreadAngle, 0.002f / 1.5f);
    const RayCone out = inside.refracted(0.3f, 1.5f);
    EXPECT_FLOAT_EQ(out.spreadAngle, camera.spreadAngle);
    EXPECT_FLOAT_EQ(out.width, 0.006f + 0.002f / 1.5f * 0.3f);
}

// ---------------------------------------------------------------------------------------------
// Renders

// A plane y = 0 under a camera at height `height` looking straight down, its material an image of
// random texels repeated `texelsPerUnit` / 32 times per scene unit, lit by ambient light alone so
// that each pixel is the texture's value.
struct TexturedGround {
    Scene scene;
    CameraSettings camera;
    RenderSettings settings;

    TexturedGround(float height, float texelsPerUnit) {
        Random random = Random::forPixel(23, 1, 2);
        auto image = std::make_shared<TextureImage>();
        image->width = image->height = 32;
        image->channels = 3;
        for (int i = 0; i < 32 * 32 * 3; ++i) {
            image->texels.push_back(random.nextFloat());
        }
        Material material;
        material.specular = glm::vec3(0.0f);
        const float repeats = texelsPerUnit / 32.0f;
        material.texture = std::make_shared<ImageTexture>(image, TextureMapping{{repeats, repeats}, {0.0f, 0.0f}, WrapMode::repeat});
        const int index = scene.addMaterial(material);
        auto plane = std::make_unique<Plane>(glm::vec3(0.0f), glm::vec3(0.0f, 1.0f, 0.0f));
        plane->setMaterialIndex(index);
        scene.addObject(std::move(plane));
        scene.build();
        camera.eye = glm::vec3(0.0f, height, 0.0f);
        camera.lookAt = glm::vec3(0.0f);
        camera.up = glm::vec3(0.0f, 0.0f, -1.0f);
        camera.fovDegrees = 10.0f;
        settings.width = settings.height = 48;
        settings.ambient = glm::vec3(1.0f);
        settings.threads = 1;
    }

    RenderResult render(TextureFilter filter) {
        settings.textureFilter = filter;
        const Renderer renderer(scene, camera, settings);
        EXPECT_EQ(renderer.effects().on(Effect::textureFiltering), filter == TextureFilter::trilinear);
        return renderer.render();
    }
};

// The texels per scene unit at which the cone of the image's corner pixel is one texel across, less a
// tenth of a percent so that rounding cannot take it over: the footprint there is
// a t / sqrt(cos(theta)) = a h / cos^1.5(theta) across, theta the corner ray's angle off the axis.
float oneTexelAtTheCorner(const CameraSettings& camera, int pixels, float height) {
    const double h = std::tan(camera.fovDegrees * pi / 360.0);
    const double a = std::atan(2.0 * h / pixels);
    const double corner = (1.0 - 1.0 / pixels) * h;  // the corner pixel's center, in the image plane
    const double cosine = 1.0 / std::sqrt(1.0 + 2.0 * corner * corner);
    return static_cast<float>(0.999 * std::pow(cosine, 1.5) / (a * height));
}

TEST(TextureFilteringRender, ATextureSeenHeadOnAtOneTexelPerPixelRendersAsWithBilinearLookups) {
    // With a 10 degree view the footprints at the center are 1 % under one texel; none is over.
    TexturedGround ground(2.0f, 0.0f);
    const float density = oneTexelAtTheCorner(ground.camera, ground.settings.height, 2.0f);
    TexturedGround oneTexel(2.0f, density);
    const RenderResult trilinear = oneTexel.render(TextureFilter::trilinear);
    const RenderResult bilinear = oneTexel.render(TextureFilter::bilinear);
    EXPECT_EQ(countDifferentPixels(trilinear.image, bilinear.image), 0u);
    // At four texels per pixel the lookups are filtered (level 2) and the image changes everywhere.
    TexturedGround fourTexels(2.0f, 4.0f * density);
    const std::uint64_t changed =
        countDifferentPixels(fourTexels.render(TextureFilter::trilinear).image, fourTexels.render(TextureFilter::bilinear).image);
    EXPECT_GT(changed, 48u * 48u * 9u / 10u);
}

TEST(TextureFilteringRender, FilteringBringsAMinifiedTextureTowardItsMeanAndBilinearDoesNot) {
    // 64 texels per pixel: bilinear lookups pick single texels (their spread is the image's), the
    // trilinear ones read the levels that average 64 x 64 texels, close to the image's mean.
    TexturedGround ground(2.0f, 0.0f);
    TexturedGround far(2.0f, 64.0f * oneTexelAtTheCorner(ground.camera, ground.settings.height, 2.0f));
    const auto spread = [](const Image& image) {
        double sum = 0.0, squares = 0.0;
        const double n = static_cast<double>(image.width()) * image.height();
        for (int y = 0; y < image.height(); ++y) {
            for (int x = 0; x < image.width(); ++x) {
                sum += image.at(x, y).x;
                squares += static_cast<double>(image.at(x, y).x) * image.at(x, y).x;
            }
        }
        return std::sqrt(std::max(0.0, squares / n - (sum / n) * (sum / n)));
    };
    const double bilinear = spread(far.render(TextureFilter::bilinear).image);
    const double trilinear = spread(far.render(TextureFilter::trilinear).image);
    // Uniform texels have a spread of 1 / sqrt(12) = 0.29; a bilinear blend of four at a random
    // place keeps 2/3 of it (0.19).
    EXPECT_GT(bilinear, 0.1);
    EXPECT_LT(trilinear, 0.01);
}

// A plane of random texels, symmetric under v -> -v (row y equals row 31 - y), at `point` facing
// `normal`, lit by ambient light alone: planes facing +z and -z have opposite bitangents
// (orthonormalBasis), and the symmetry makes their images the same.
std::unique_ptr<Plane> texturedWall(Scene& scene, const glm::vec3& point, const glm::vec3& normal, float texelsPerUnit) {
    Random random = Random::forPixel(29, 4, 8);
    auto image = std::make_shared<TextureImage>();
    image->width = image->height = 32;
    image->channels = 1;
    image->texels.resize(32 * 32);
    for (int y = 0; y < 16; ++y) {
        for (int x = 0; x < 32; ++x) {
            image->texels[static_cast<std::size_t>(y * 32 + x)] = image->texels[static_cast<std::size_t>((31 - y) * 32 + x)] =
                random.nextFloat();
        }
    }
    Material material;
    material.specular = glm::vec3(0.0f);
    const float repeats = texelsPerUnit / 32.0f;
    material.texture = std::make_shared<ImageTexture>(image, TextureMapping{{repeats, repeats}, {0.0f, 0.0f}, WrapMode::repeat});
    auto plane = std::make_unique<Plane>(point, normal);
    plane->setMaterialIndex(scene.addMaterial(material));
    return plane;
}

TEST(TextureFilteringRender, ATextureSeenInAFlatMirrorIsFilteredAsAtItsUnfoldedDistance) {
    // Direct: the camera at the origin looks down -z at the wall 6 units away. Mirrored: a mirror
    // 2 units away sends the rays back 4 units to a wall behind the camera, 6 units of path in all.
    // The footprints are then the same (the cone is carried through the mirror) and so are the
    // images; a cone that restarted at the mirror would be a third narrower there, a level finer.
    CameraSettings camera;
    camera.eye = glm::vec3(0.0f);
    camera.lookAt = glm::vec3(0.0f, 0.0f, -1.0f);
    camera.fovDegrees = 10.0f;
    RenderSettings settings;
    settings.width = settings.height = 40;
    settings.ambient = glm::vec3(1.0f);
    settings.threads = 1;
    // About 5.6 texels per pixel at the center: lambda near 2.5, between levels.
    const float texelsPerUnit = 5.6f / (6.0f * cameraRayCone(camera, 40, 1).spreadAngle);

    Scene direct;
    direct.addObject(texturedWall(direct, glm::vec3(0.0f, 0.0f, -6.0f), glm::vec3(0.0f, 0.0f, 1.0f), texelsPerUnit));
    direct.build();
    Scene mirrored;
    Material mirror;
    mirror.diffuse = glm::vec3(0.0f);
    mirror.specular = glm::vec3(0.0f);
    mirror.reflectivity = 1.0f;
    auto glass = std::make_unique<Plane>(glm::vec3(0.0f, 0.0f, -2.0f), glm::vec3(0.0f, 0.0f, 1.0f));
    glass->setMaterialIndex(mirrored.addMaterial(mirror));
    mirrored.addObject(std::move(glass));
    mirrored.addObject(texturedWall(mirrored, glm::vec3(0.0f, 0.0f, 2.0f), glm::vec3(0.0f, 0.0f, -1.0f), texelsPerUnit));
    mirrored.build();

    const Image seen = Renderer(direct, camera, settings).render().image;
    const Renderer throughMirror(mirrored, camera, settings);
    ASSERT_TRUE(throughMirror.effects().on(Effect::reflection));
    ASSERT_TRUE(throughMirror.effects().on(Effect::textureFiltering));
    const Image reflected = throughMirror.render().image;
    settings.textureFilter = TextureFilter::bilinear;
    const Image bilinear = Renderer(direct, camera, settings).render().image;
    double largest = 0.0, filteringChange = 0.0;
    for (int y = 0; y < 40; ++y) {
        for (int x = 0; x < 40; ++x) {
            largest = std::max(largest, static_cast<double>(std::fabs(seen.at(x, y).x - reflected.at(x, y).x)));
            filteringChange += std::fabs(seen.at(x, y).x - bilinear.at(x, y).x) / (40.0 * 40.0);
        }
    }
    // The two paths' hit points differ by float rounding only, so the lookups agree to about 1e-5.
    EXPECT_LT(largest, 1e-3);
    EXPECT_GT(filteringChange, 0.05);  // and the filtering itself changes the image by far more
}

}  // namespace
