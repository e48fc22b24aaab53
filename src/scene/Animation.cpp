#include "tessera/scene/Animation.hpp"

#include "tessera/scene/Scene.hpp"

#include <glm/geometric.hpp>

#include <algorithm>
#include <array>

namespace tessera {

namespace {

struct InterpolationEntry {
    Interpolation interpolation;
    const char* name;
};

constexpr std::array<InterpolationEntry, 3> interpolationTable = {{
    {Interpolation::linear, "linear"},
    {Interpolation::catmullRom, "catmull_rom"},
    {Interpolation::ease, "ease"},
}};

}  // namespace

const char* interpolationName(Interpolation interpolation) {
    for (const InterpolationEntry& entry : interpolationTable) {
        if (entry.interpolation == interpolation) {
            return entry.name;
        }
    }
    return "linear";
}

std::vector<std::string> interpolationNames() {
    std::vector<std::string> names;
    for (const InterpolationEntry& entry : interpolationTable) {
        names.emplace_back(entry.name);
    }
    return names;
}

bool findInterpolation(const std::string& name, Interpolation& interpolation) {
    for (const InterpolationEntry& entry : interpolationTable) {
        if (name == entry.name) {
            interpolation = entry.interpolation;
            return true;
        }
    }
    return false;
}

template <class Value>
Track<Value>::Track(std::vector<Keyframe<Value>> keys, Interpolation interpolation)
    : keys_(std::move(keys)), interpolation_(interpolation) {}

template <class Value>
Value Track<Value>::at(double frame) const {
    if (frame <= keys_.front().frame) {
        return keys_.front().value;
    }
    if (frame >= keys_.back().frame) {
        return keys_.back().value;
    }
    // The segment [keys_[i], keys_[i + 1]) that holds the frame; a frame equal to a key's lands at
    // the start of that key's segment, where every curve below gives the key's value exactly
    // (weight 1 on it, 0 on the others).
    const auto next = std::upper_bound(keys_.begin(), keys_.end(), frame,
                                       [](double f, const Keyframe<Value>& key) { return f < key.frame; });
    const std::size_t i = static_cast<std::size_t>(next - keys_.begin()) - 1;
    const Keyframe<Value>& a = keys_[i];
    const Keyframe<Value>& b = keys_[i + 1];
    const double span = b.frame - a.frame;
    const float u = static_cast<float>((frame - a.frame) / span);
    switch (interpolation_) {
        case Interpolation::linear: break;
        case Interpolation::ease: return a.value + (b.value - a.value) * (u * u * (3.0f - 2.0f * u));
        case Interpolation::catmullRom: {
            // Cubic Hermite form of the Catmull-Rom spline (Catmull & Rom 1974, "A Class of Local
            // Interpolating Splines"), for keys at uneven frames: the tangent at a key is the slope
            // between its neighbours, (p[k+1] - p[k-1]) / (t[k+1] - t[k-1]), and at the first and
            // last key the slope to its one neighbour. Tangents are per frame, so they are scaled
            // by the segment's length in frames.
            const auto slope = [&](std::size_t k) {
                const std::size_t lo = k == 0 ? 0 : k - 1;
                const std::size_t hi = std::min(k + 1, keys_.size() - 1);
                return (keys_[hi].value - keys_[lo].value) / static_cast<float>(keys_[hi].frame - keys_[lo].frame);
            };
            const float length = static_cast<float>(span);
            const float u2 = u * u;
            const float u3 = u2 * u;
            const float h00 = 2.0f * u3 - 3.0f * u2 + 1.0f;
            const float h10 = u3 - 2.0f * u2 + u;
            const float h01 = -2.0f * u3 + 3.0f * u2;
            const float h11 = u3 - u2;
            return h00 * a.value + h01 * b.value + (h10 * length) * slope(i) + (h11 * length) * slope(i + 1);
        }
    }
    return a.value + (b.value - a.value) * u;
}

template class Track<float>;
template class Track<glm::vec3>;

TransformParts ObjectTracks::at(double frame) const {
    TransformParts parts = still;
    if (!translate.empty()) {
        parts.translate = translate.at(frame);
    }
    if (!rotateDegrees.empty()) {
        parts.rotateDegrees = rotateDegrees.at(frame);
    }
    if (!scale.empty()) {
        parts.scale = scale.at(frame);
    }
    return parts;
}

CameraSettings Animation::cameraAt(double frame, const CameraSettings& still) const {
    CameraSettings settings = still;
    if (!camera.eye.empty()) {
        settings.eye = camera.eye.at(frame);
    }
    if (!camera.lookAt.empty()) {
        settings.lookAt = camera.lookAt.at(frame);
    }
    if (!camera.up.empty()) {
        settings.up = camera.up.at(frame);
    }
    if (!camera.fovDegrees.empty()) {
        settings.fovDegrees = camera.fovDegrees.at(frame);
    }
    return settings;
}

void Animation::pose(double frame, Scene& scene, const CameraSettings& stillCamera, CameraSettings& cameraOut) const {
    cameraOut = cameraAt(frame, stillCamera);
    for (const ObjectTracks& tracks : objects) {
        scene.setObjectTransform(tracks.object, tracks.at(frame).toTransform());
    }
    // A light's properties without a track are never written, so they keep the file's values.
    for (const LightTracks& tracks : lights) {
        PointLight light = scene.lights()[tracks.light];
        if (!tracks.position.empty()) {
            light.position = tracks.position.at(frame);
        }
        if (!tracks.color.empty()) {
            light.color = tracks.color.at(frame);
        }
        if (!tracks.intensity.empty()) {
            light.intensity = tracks.intensity.at(frame);
        }
        scene.setLight(tracks.light, light);
    }
    scene.build();
}

}  // namespace tessera
