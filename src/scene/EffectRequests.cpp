#include "tessera/scene/EffectRequests.hpp"

#include "tessera/core/Error.hpp"

#include <algorithm>

namespace tessera {

namespace {

constexpr std::array<const char*, effectCount> names = {
    "shadows",        "reflection",    "refraction",   "texture",  "ambient_occlusion_map",
    "specular_map",   "roughness_map", "normal_map",   "bump_map", "opacity_map",
    "texture_filtering",
    "smooth_shading", "anti_aliasing", "light_falloff",
    "area_lights",
};

std::size_t indexOf(Effect effect) {
    return static_cast<std::size_t>(effect);
}

}  // namespace

const char* effectName(Effect effect) {
    return names[indexOf(effect)];
}

std::vector<std::string> effectNames() {
    return {names.begin(), names.end()};
}

bool findEffect(const std::string& name, Effect& effect) {
    const auto found = std::find_if(names.begin(), names.end(), [&](const char* n) { return name == n; });
    if (found == names.end()) {
        return false;
    }
    effect = allEffects[static_cast<std::size_t>(found - names.begin())];
    return true;
}

std::string effectModeProblem(Effect effect, EffectMode mode) {
    if (mode == EffectMode::automatic) {
        return "";
    }
    if (effect == Effect::smoothShading) {
        return "smooth_shading is reported only: each mesh chooses it with its \"smooth\" key";
    }
    return "";
}

void applyEffectList(const std::string& list, const std::string& flag, EffectRequests& requests) {
    std::vector<std::string> known = effectNames();
    known.insert(known.begin(), "all");
    std::size_t start = 0;
    while (start <= list.size()) {
        const std::size_t comma = std::min(list.find(',', start), list.size());
        std::string item = list.substr(start, comma - start);
        start = comma + 1;
        item.erase(0, item.find_first_not_of(" \t"));
        item.erase(item.find_last_not_of(" \t") + 1);
        const bool off = !item.empty() && item[0] == '-';
        const std::string name = !item.empty() && (item[0] == '-' || item[0] == '+') ? item.substr(1) : item;
        if (name.empty()) {
            throw usageError(flag + ": empty effect name in " + quotedText(list) + "; use -name, +name or all");
        }
        if (name == "all" && off) {
            throw usageError(flag + ": '-all' is not an effect list item: 'all' forces every effect; turn effects "
                                    "off one at a time with -name");
        }
        if (name == "all") {
            for (const Effect effect : allEffects) {
                if (effectModeProblem(effect, EffectMode::forced).empty()) {
                    requests[indexOf(effect)] = {EffectMode::forced, flag + "=all"};
                }
            }
            continue;
        }
        Effect effect = Effect::shadows;
        if (!findEffect(name, effect)) {
            std::string hint = suggestion(name, known);
            if (hint.empty()) {
                hint = "; known: all";
                for (const char* n : names) {
                    hint += std::string(", ") + n;
                }
            }
            throw usageError(flag + ": unknown effect " + quotedText(item) + hint);
        }
        const EffectMode mode = off ? EffectMode::off : EffectMode::forced;
        const std::string problem = effectModeProblem(effect, mode);
        if (!problem.empty()) {
            throw usageError(flag + ": " + problem);
        }
        requests[indexOf(effect)] = {mode, flag};
    }
}

EffectRequests combineRequests(const EffectRequests& earlier, const EffectRequests& later) {
    EffectRequests combined = earlier;
    for (std::size_t i = 0; i < effectCount; ++i) {
        if (later[i].mode != EffectMode::automatic) {
            combined[i] = later[i];
        }
    }
    return combined;
}

}  // namespace tessera
