#pragma once

#include "tessera/core/Transform.hpp"
#include "tessera/scene/Camera.hpp"

#include <glm/vec3.hpp>

#include <cstddef>
#include <string>
#include <vector>

namespace tessera {

class Scene;

// The most frames an animation may have (frame files are numbered with at least four digits).
constexpr int maxAnimationFrames = 1000000;

// How a track moves between two keyframes.
enum class Interpolation {
    linear,      // straight lines: constant speed between keys, a kink at each key
    catmullRom,  // a C1 Hermite spline through the keys (Catmull & Rom 1974), tangents by central differences
    ease,        // smoothstep between each pair of keys: at rest at every key, fastest half-way
};

// The name in scene files: "linear", "catmull_rom", "ease".
const char* interpolationName(Interpolation interpolation);
std::vector<std::string> interpolationNames();
// False for an unknown name.
bool findInterpolation(const std::string& name, Interpolation& interpolation);

template <class Value>
struct Keyframe {
    double frame = 1.0;  // frame number (frames count from 1); need not be whole
    Value value{};
};

// A value that changes over the frames of an animation: keyframes and how to move between them.
// Before the first key it holds the first key's value, after the last the last key's.
// At a key's frame it is exactly that key's value.
template <class Value>
class Track {
public:
    Track() = default;  // empty: animates nothing
    // Contract: at least one key, frames finite and strictly increasing.
    Track(std::vector<Keyframe<Value>> keys, Interpolation interpolation);

    bool empty() const { return keys_.empty(); }
    const std::vector<Keyframe<Value>>& keys() const { return keys_; }
    Interpolation interpolation() const { return interpolation_; }
    // Contract: !empty().
    Value at(double frame) const;

private:
    std::vector<Keyframe<Value>> keys_;
    Interpolation interpolation_ = Interpolation::linear;
};

extern template class Track<float>;
extern template class Track<glm::vec3>;

// An object's placement by parts, as the scene file's `transform` writes it.
struct TransformParts {
    glm::vec3 translate{0.0f};
    glm::vec3 rotateDegrees{0.0f};
    glm::vec3 scale{1.0f};

    Transform toTransform() const { return Transform::fromComponents(translate, rotateDegrees, scale); }
};

// Tracks of the camera; an empty track leaves that setting as the scene file has it.
struct CameraTracks {
    Track<glm::vec3> eye;
    Track<glm::vec3> lookAt;
    Track<glm::vec3> up;
    Track<float> fovDegrees;
};

// Tracks of one object's transform; an empty track leaves that part as `still` (the file's transform).
struct ObjectTracks {
    std::size_t object = 0;  // index in the scene's objects, in file order
    TransformParts still;
    Track<glm::vec3> translate;
    Track<glm::vec3> rotateDegrees;
    Track<glm::vec3> scale;

    TransformParts at(double frame) const;
};

// Tracks of one light; an empty track leaves that property as the scene file has it.
struct LightTracks {
    std::size_t light = 0;  // index in the scene's lights, in file order
    Track<glm::vec3> position;
    Track<glm::vec3> color;
    Track<float> intensity;
};

// A scene file's `animation` block (docs/scene-format.md): the frame count, the frame rate and the
// tracks. Frames are numbered 1 to frameCount.
struct Animation {
    int frameCount = 0;  // 0: the scene is not animated
    double fps = 24.0;
    CameraTracks camera;
    std::vector<ObjectTracks> objects;
    std::vector<LightTracks> lights;

    bool animated() const { return frameCount > 0; }
    // The camera at `frame`, starting from `still` (the file's camera) for the settings with no track.
    CameraSettings cameraAt(double frame, const CameraSettings& still) const;

    // Poses the scene and the camera at `frame`: every animated object gets its transform and every
    // animated light its properties for that frame, then the scene's top-level tree is rebuilt. The
    // meshes' own trees are untouched (a moving mesh moves by its instance transform). The result
    // depends only on `frame`, never on the frames posed before. Contract: the tracks refer to
    // objects and lights of `scene`, and `stillCamera` is the file's camera.
    void pose(double frame, Scene& scene, const CameraSettings& stillCamera, CameraSettings& camera) const;
};


}  // namespace tessera
