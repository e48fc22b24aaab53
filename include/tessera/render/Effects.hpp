#pragma once

#include "tessera/appearance/Light.hpp"
#include "tessera/appearance/Material.hpp"
#include "tessera/scene/EffectRequests.hpp"

#include <array>
#include <cstddef>
#include <string>
#include <vector>

namespace tessera {

class Scene;
struct RenderSettings;

struct EffectState {
    bool on = false;
    std::string reason;  // "no transparent material", "turned off by --effects", ...
};

// The effects one render traces, and the data the choice fixes.
struct EffectSet {
    std::array<EffectState, effectCount> states;
    // The lights shading visits: every light of the scene when shadows are forced, else only those
    // that can light a surface (intensity > 0 and color > 0), so that the others cost nothing.
    std::vector<PointLight> lights;
    int bouncesUsed = 0;       // the deepest max_depth a path can use: max_depth, or 0 without secondary rays
    std::string bouncesReason;

    bool on(Effect effect) const { return states[static_cast<std::size_t>(effect)].on; }
    const EffectState& state(Effect effect) const { return states[static_cast<std::size_t>(effect)]; }
    // One "name: on (reason)" line per effect, then "max_depth: ...", each line after the first
    // starting with `indent`.
    std::string describe(const std::string& indent) const;
};

// The effect that turns lookups of a kind of texture map on or off (TextureMapKind::effect).
Effect mapEffect(MapSlot slot);

// Decides each effect from the scene's content (only materials that some object uses count) and
// the render settings, then applies the requests. Contract: the scene is built.
EffectSet analyzeEffects(const Scene& scene, const RenderSettings& settings, const EffectRequests& requests = {});

}  // namespace tessera
