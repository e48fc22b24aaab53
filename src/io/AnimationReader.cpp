#include "tessera/io/AnimationReader.hpp"

#include "tessera/core/Error.hpp"
#include "tessera/io/ObjectReaders.hpp"
#include "tessera/scene/Animation.hpp"
#include "tessera/scene/Camera.hpp"

#include <sstream>
#include <string>

namespace tessera {

using nlohmann::json;

namespace {

// A track under `key` of `parent`: an interpolation and keys {frame, value} in increasing frames,
// each value read by `readValue(key's Parameters)`. Empty when `parent` has no `key`.
template <class Value, class ReadValue>
Track<Value> readTrack(Parameters& parent, const char* key, int frameCount, const SceneFile& file,
                       ReadValue&& readValue) {
    const json* written = parent.value(key);
    if (written == nullptr) {
        return {};
    }
    Parameters track = file.parameters(*written, parent.at(key));
    Interpolation interpolation = Interpolation::linear;
    if (track.has("interpolation")) {
        const std::string name = track.string("interpolation");
        if (!findInterpolation(name, interpolation)) {
            track.fail(track.at("interpolation"), "unknown interpolation " + quotedText(name) +
                                                      " (use linear, catmull_rom or ease)" +
                                                      suggestion(name, interpolationNames()));
        }
    }
    track.require("keys");
    const json& keys = *track.value("keys");
    if (!keys.is_array() || keys.empty()) {
        track.fail(track.at("keys"), "expected a non-empty array of keys, got " +
                                         (keys.is_array() ? std::string("an empty array") : describeJson(keys)));
    }
    std::vector<Keyframe<Value>> keyframes;
    for (std::size_t i = 0; i < keys.size(); ++i) {
        Parameters keyParameters = file.parameters(keys[i], track.at("keys") + "/" + std::to_string(i));
        keyParameters.require("frame");
        keyParameters.require("value");
        Keyframe<Value> keyframe;
        keyframe.frame =
            keyParameters.number("frame", 1.0f, Range::closed(1.0f, static_cast<float>(frameCount)));
        if (!keyframes.empty() && !(keyframe.frame > keyframes.back().frame)) {
            std::ostringstream previous;
            previous << keyframes.back().frame;
            keyParameters.fail(keyParameters.at("frame"),
                               "must be greater than the previous key's frame " + previous.str());
        }
        keyframe.value = readValue(keyParameters);
        keyParameters.finish();
        keyframes.push_back(keyframe);
    }
    track.finish();
    return Track<Value>(std::move(keyframes), interpolation);
}

// The entries of the array `arrayKey` ("objects" or "lights"): each names its target by
// `indexKey`, at most once, among `available`; `readOne(entry, index)` reads its tracks.
template <class ReadOne>
void readTargets(Parameters& block, const char* arrayKey, const char* indexKey, std::size_t available,
                 const SceneFile& file, ReadOne&& readOne) {
    const json* entries = block.value(arrayKey);
    if (entries == nullptr) {
        return;
    }
    if (!entries->is_array()) {
        block.fail(block.at(arrayKey), "expected an array, got " + describeJson(*entries));
    }
    std::vector<std::string> seen(available);
    for (std::size_t i = 0; i < entries->size(); ++i) {
        Parameters entry = file.parameters((*entries)[i], block.at(arrayKey) + "/" + std::to_string(i));
        entry.require(indexKey);
        if (available == 0) {
            entry.fail(entry.at(indexKey), std::string("the scene has no ") + arrayKey + " to animate");
        }
        const auto index =
            static_cast<std::size_t>(entry.integer(indexKey, 0, 0, static_cast<long long>(available) - 1));
        if (!seen[index].empty()) {
            entry.fail(entry.at(indexKey),
                       std::string(indexKey) + " " + std::to_string(index) + " is animated already by " + seen[index]);
        }
        seen[index] = entry.path();
        readOne(entry, index);
        entry.finish();
    }
}

// Keys can each be valid while the curve between them is not: a camera that passes through its
// look_at point, a scale that crosses zero, a Catmull-Rom overshoot that takes an intensity below
// zero. Every whole frame is checked, so that a render never meets one.
void checkAnimatedFrames(const SceneDescription& scene, const std::string& source) {
    const Animation& animation = scene.animation;
    const auto fail = [&source](const std::string& where, const std::string& what) {
        throw inputError(source, where, what);
    };
    for (int frame = 1; frame <= animation.frameCount; ++frame) {
        const std::string when = " at frame " + std::to_string(frame);
        if (const CameraDefect defect = findCameraDefect(animation.cameraAt(frame, scene.camera))) {
            fail("/animation/camera", "the camera's " + defect.key + " " + defect.problem + when);
        }
        for (std::size_t i = 0; i < animation.objects.size(); ++i) {
            const glm::vec3 scale = animation.objects[i].at(frame).scale;
            if (scale.x == 0.0f || scale.y == 0.0f || scale.z == 0.0f) {
                fail("/animation/objects/" + std::to_string(i) + "/scale", "is zero on an axis" + when);
            }
        }
        for (std::size_t i = 0; i < animation.lights.size(); ++i) {
            const LightTracks& tracks = animation.lights[i];
            const std::string at = "/animation/lights/" + std::to_string(i);
            if (!tracks.intensity.empty() && !(tracks.intensity.at(frame) >= 0.0f)) {
                fail(at + "/intensity", "goes below 0" + when + " (a Catmull-Rom overshoot? try ease)");
            }
            if (!tracks.color.empty()) {
                const glm::vec3 c = tracks.color.at(frame);
                if (!(c.x >= 0.0f && c.y >= 0.0f && c.z >= 0.0f)) {
                    fail(at + "/color", "goes below 0" + when + " (a Catmull-Rom overshoot? try ease)");
                }
            }
        }
    }
}

}  // namespace

void readAnimation(Parameters& block, const json* objects, SceneFile& file) {
    SceneDescription& scene = file.description;
    block.require("frames");
    Animation& animation = scene.animation;
    animation.frameCount = static_cast<int>(block.integer("frames", 0, 1, maxAnimationFrames));
    animation.fps = block.number("fps", 24.0f, Range::openClosed(0.0f, 1000.0f));
    const int frames = animation.frameCount;

    const auto vec3Key = [](Parameters& key) { return key.vec3("value", glm::vec3(0.0f)); };
    // Keyed positions (eye, look_at, translate, light position) are world positions, read into
    // render space like the still ones.
    const auto positionKey = [&](Parameters& key) { return key.position("value", glm::dvec3(0.0), scene.renderSpace); };
    const auto numberKey = [](Parameters& key) { return key.number("value", 0.0f); };
    const auto colorKey = [](Parameters& key) { return key.color("value", glm::vec3(0.0f)); };
    const auto scaleKey = [](Parameters& key) { return key.numberOrVec3("value", 1.0f); };

    if (block.has("camera")) {
        Parameters camera = block.object("camera");
        animation.camera.eye = readTrack<glm::vec3>(camera, "eye", frames, file, positionKey);
        animation.camera.lookAt = readTrack<glm::vec3>(camera, "look_at", frames, file, positionKey);
        animation.camera.up = readTrack<glm::vec3>(camera, "up", frames, file, vec3Key);
        animation.camera.fovDegrees = readTrack<float>(camera, "fov", frames, file, numberKey);
        camera.finish();
    }

    const json noTransform = json::object();
    readTargets(block, "objects", "object", file.objects.size(), file, [&](Parameters& entry, std::size_t index) {
        ObjectTracks tracks;
        tracks.object = index;
        const json& object = (*objects)[index];
        const bool placed = object.contains("transform");
        // Without a file transform the still placement is the identity in world space, which is a
        // translation by -eye in render space (see readObjects).
        Parameters still = file.parameters(placed ? object.at("transform") : noTransform,
                                           "/objects/" + std::to_string(index) + "/transform");
        tracks.still = readTransformParts(still, scene.renderSpace);
        tracks.translate = readTrack<glm::vec3>(entry, "translate", frames, file, positionKey);
        tracks.rotateDegrees = readTrack<glm::vec3>(entry, "rotate", frames, file, vec3Key);
        tracks.scale = readTrack<glm::vec3>(entry, "scale", frames, file, scaleKey);
        animation.objects.push_back(std::move(tracks));
    });
    readTargets(block, "lights", "light", scene.scene.lights().size(), file, [&](Parameters& entry, std::size_t index) {
        LightTracks tracks;
        tracks.light = index;
        tracks.position = readTrack<glm::vec3>(entry, "position", frames, file, positionKey);
        tracks.color = readTrack<glm::vec3>(entry, "color", frames, file, colorKey);
        tracks.intensity = readTrack<float>(entry, "intensity", frames, file, numberKey);
        animation.lights.push_back(std::move(tracks));
    });
    block.finish();
    checkAnimatedFrames(scene, file.source);
}

std::vector<bool> animatedObjects(const json& root, std::size_t count) {
    std::vector<bool> animated(count, false);
    if (!root.contains("animation") || !root.at("animation").is_object() ||
        !root.at("animation").contains("objects") || !root.at("animation").at("objects").is_array()) {
        return animated;
    }
    for (const json& entry : root.at("animation").at("objects")) {
        if (entry.is_object() && entry.contains("object") && entry.at("object").is_number_integer()) {
            const long long index = entry.at("object").get<long long>();
            if (index >= 0 && static_cast<std::size_t>(index) < count) {
                animated[static_cast<std::size_t>(index)] = true;
            }
        }
    }
    return animated;
}

}  // namespace tessera
