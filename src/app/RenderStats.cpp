#include "tessera/app/RenderStats.hpp"

#include <nlohmann/json.hpp>

#include <cstdio>
#include <cstdlib>

namespace tessera {

namespace {

// The float as the double its shortest decimal (%g) names: 0.1f as 0.1, not 0.10000000149011612.
double shortestDecimal(float value) {
    char text[32];
    std::snprintf(text, sizeof text, "%g", static_cast<double>(value));
    return std::strtod(text, nullptr);
}

}  // namespace

double RenderStats::mraysPerSecond() const {
    return renderSeconds > 0.0 ? static_cast<double>(rays.total()) / renderSeconds * 1e-6 : 0.0;
}

std::string RenderStats::toJson() const {
    nlohmann::json on = nlohmann::json::object();
    for (const Effect effect : allEffects) {
        on[effectName(effect)] = effects.on(effect);
    }
    const nlohmann::json adaptiveJson =
        adaptive.on ? nlohmann::json{{"min_spp", adaptive.minSpp}, {"max_spp", adaptive.maxSpp}, {"threshold", shortestDecimal(adaptive.threshold)},
                                       {"contrast", shortestDecimal(adaptive.contrast)}}
                    : nlohmann::json(false);
    const nlohmann::json json = {
        {"time_s", {{"load", loadSeconds}, {"build", buildSeconds}, {"render", renderSeconds}, {"write", writeSeconds}}},
        {"rays",
         {{"primary", rays.primary}, {"shadow", rays.shadow}, {"area_shadow", rays.areaShadow},
          {"reflection", rays.reflection},
          {"refraction", rays.refraction}, {"cutout", rays.cutout}, {"total", rays.total()}}},
        {"texture_lookups", rays.textureLookups},
        {"mrays_per_s", mraysPerSecond()},
        {"image", {{"width", width}, {"height", height}, {"spp", spp}, {"adaptive", adaptiveJson}}},
        {"samples_per_pixel", {{"mean", samples.mean()}, {"min", samples.fewest}, {"max", samples.most}}},
        {"scene",
         {{"objects", objects}, {"triangles", triangles}, {"lights", lights}, {"materials", materials},
          {"textures_loaded", texturesLoaded}, {"texture_bytes", textureBytes}}},
        {"nan_pixels", nanPixels},
        {"effects", on},
    };
    return json.dump(2) + "\n";
}

std::string RenderStats::summary() const {
    char sampling[128];
    if (adaptive.on) {
        std::snprintf(sampling, sizeof sampling,
                      "adaptive %d to %d spp above s / (n^1.5 sqrt(c)) %g or neighbour contrast %g",
                      adaptive.minSpp, adaptive.maxSpp, static_cast<double>(adaptive.threshold),
                      static_cast<double>(adaptive.contrast));
    } else {
        std::snprintf(sampling, sizeof sampling, "%d spp", spp);
    }
    char text[1024];
    std::snprintf(text, sizeof text,
                  "image      %d x %d, %s\n"
                  "samples    %.2f per pixel, %d to %d\n"
                  "scene      %zu objects, %zu triangles, %zu lights, %zu materials, %zu textures (%.1f MiB)\n"
                  "time       load %.3f s, build %.3f s, render %.3f s, write %.3f s\n"
                  "rays       %llu primary, %llu shadow, %llu area shadow, %llu reflection, %llu refraction, %llu cut-out\n"
                  "textures   %llu lookups\n"
                  "speed      %.2f Mrays/s\n"
                  "nan pixels %llu\n",
                  width, height, sampling, samples.mean(), samples.fewest, samples.most, objects, triangles, lights, materials, texturesLoaded,
                  static_cast<double>(textureBytes) / (1024.0 * 1024.0), loadSeconds, buildSeconds, renderSeconds,
                  writeSeconds, static_cast<unsigned long long>(rays.primary),
                  static_cast<unsigned long long>(rays.shadow), static_cast<unsigned long long>(rays.areaShadow),
                  static_cast<unsigned long long>(rays.reflection),
                  static_cast<unsigned long long>(rays.refraction), static_cast<unsigned long long>(rays.cutout),
                  static_cast<unsigned long long>(rays.textureLookups), mraysPerSecond(),
                  static_cast<unsigned long long>(nanPixels));
    return text + ("effects    " + effects.describe("           "));
}

}  // namespace tessera
