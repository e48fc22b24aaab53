#include "tessera/app/RenderStats.hpp"

#include <nlohmann/json.hpp>

#include <cstdio>

namespace tessera {

double RenderStats::mraysPerSecond() const {
    return renderSeconds > 0.0 ? static_cast<double>(rays.total()) / renderSeconds * 1e-6 : 0.0;
}

std::string RenderStats::toJson() const {
    nlohmann::json on = nlohmann::json::object();
    for (const Effect effect : allEffects) {
        on[effectName(effect)] = effects.on(effect);
    }
    const nlohmann::json json = {
        {"time_s", {{"load", loadSeconds}, {"build", buildSeconds}, {"render", renderSeconds}, {"write", writeSeconds}}},
        {"rays",
         {{"primary", rays.primary}, {"shadow", rays.shadow}, {"area_shadow", rays.areaShadow},
          {"reflection", rays.reflection},
          {"refraction", rays.refraction}, {"cutout", rays.cutout}, {"total", rays.total()}}},
        {"texture_lookups", rays.textureLookups},
        {"mrays_per_s", mraysPerSecond()},
        {"image", {{"width", width}, {"height", height}, {"spp", spp}}},
        {"scene",
         {{"objects", objects}, {"triangles", triangles}, {"lights", lights}, {"materials", materials},
          {"textures_loaded", texturesLoaded}, {"texture_bytes", textureBytes}}},
        {"nan_pixels", nanPixels},
        {"effects", on},
    };
    return json.dump(2) + "\n";
}

std::string RenderStats::summary() const {
    char text[1024];
    std::snprintf(text, sizeof text,
                  "image      %d x %d, %d spp\n"
                  "scene      %zu objects, %zu triangles, %zu lights, %zu materials, %zu textures (%.1f MiB)\n"
                  "time       load %.3f s, build %.3f s, render %.3f s, write %.3f s\n"
                  "rays       %llu primary, %llu shadow, %llu area shadow, %llu reflection, %llu refraction, %llu cut-out\n"
                  "textures   %llu lookups\n"
                  "speed      %.2f Mrays/s\n"
                  "nan pixels %llu\n",
                  width, height, spp, objects, triangles, lights, materials, texturesLoaded,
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
