#include "tessera/io/MaterialReader.hpp"

#include "tessera/appearance/TextureMaps.hpp"
#include "tessera/core/Error.hpp"
#include "tessera/io/TextureFile.hpp"

#include <memory>
#include <string>

namespace tessera {

using nlohmann::json;

namespace {

std::shared_ptr<const Texture> readCheckerboard(Parameters& p) {
    const float scale = p.number("scale", 1.0f, Range::positive());
    const glm::vec3 odd = p.color("odd", glm::vec3(0.1f));
    const glm::vec3 even = p.color("even", glm::vec3(0.9f));
    p.finish();
    return std::make_shared<CheckerboardTexture>(scale, even, odd);
}

std::shared_ptr<const Texture> readStripes(Parameters& p) {
    const float scale = p.number("scale", 1.0f, Range::positive());
    const float fraction = p.number("fraction", 0.5f, Range::closed(0.0f, 1.0f));
    StripesTexture::Axis axis = StripesTexture::Axis::u;
    if (p.has("axis")) {
        const std::string name = p.string("axis");
        if (name == "v") {
            axis = StripesTexture::Axis::v;
        } else if (name != "u") {
            p.fail(p.at("axis"), "unknown axis " + quotedText(name) + " (use 'u' or 'v')");
        }
    }
    const glm::vec3 odd = p.color("odd", glm::vec3(0.1f));
    const glm::vec3 even = p.color("even", glm::vec3(0.9f));
    p.finish();
    return std::make_shared<StripesTexture>(scale, fraction, axis, even, odd);
}

// An image map: checked and found now, requested for `material`'s `slot`, decoded later.
void requestImage(Parameters& p, int material, MapSlot slot, SceneFile& file) {
    TextureRequest request;
    request.material = material;
    request.slot = slot;
    request.written = p.string("file");
    request.source = file.source;
    request.where = p.at("file");
    request.required = true;
    request.mapping.scale = p.numberOrPair("scale", 1.0f);
    if (request.mapping.scale.x == 0.0f || request.mapping.scale.y == 0.0f) {
        p.fail(p.at("scale"), "must not be zero");
    }
    request.mapping.offset = p.numberOrPair("offset", 0.0f);
    if (p.has("wrap") && p.choice("wrap", "wrap mode", {"repeat", "clamp"}) == 1) {
        request.mapping.wrap = WrapMode::clamp;
    }
    request.space = textureMapKind(slot).colorSpace;
    if (p.has("color_space")) {
        request.space = p.choice("color_space", "color space", {"srgb", "linear"}) == 0 ? ColorSpace::srgb
                                                                                          : ColorSpace::linear;
    }
    p.finish();
    TextureMatch match = TextureMatch::exact;
    request.path = findTextureFile(file.folder, request.written, match);
    if (request.path.empty()) {
        p.fail(p.at("file"), "texture file " + quotedText(request.written) + " not found (relative to " +
                                 (file.folder.empty() ? std::string("the current folder") : quotedText(file.folder)) +
                                 ")");
    }
    if (auto warning = textureMatchWarning(file.source + ": " + p.at("file"), request.written, request.path, match)) {
        file.textureWarnings.push_back(std::move(*warning));
    }
    file.textureRequests.push_back(std::move(request));
}

// A texture object: a procedural texture, or nullptr for an image, which is requested for
// `material`'s `slot`. Every reader of a type finishes the parameters.
std::shared_ptr<const Texture> readTexture(const json& value, const std::string& where, int material, MapSlot slot,
                                           SceneFile& file) {
    Parameters p = file.parameters(value, where);
    if (!p.has("type")) {
        p.fail(where, "missing key 'type'");
    }
    const std::string type = p.string("type");
    std::shared_ptr<const Texture> texture;
    if (type == "checkerboard") {
        texture = readCheckerboard(p);
    } else if (type == "stripes") {
        texture = readStripes(p);
    } else if (type == "constant") {
        texture = std::make_shared<ConstantTexture>(p.color("color", glm::vec3(0.8f)));
        p.finish();
    } else if (type == "image") {
        requestImage(p, material, slot, file);
    } else {
        p.fail(p.at("type"), "unknown texture type " + quotedText(type) +
                                 suggestion(type, {"checkerboard", "constant", "stripes", "image"}));
    }
    return texture;
}

void readMaps(Parameters& p, int materialIndex, Material& material, SceneFile& file) {
    for (const TextureMapKind& kind : textureMapKinds()) {
        const json* texture = p.value(kind.sceneKey);
        if (texture == nullptr) {
            continue;
        }
        // roughness: a number sets the exponent once; a texture sets it per hit.
        if (kind.slot == MapSlot::roughness && texture->is_number()) {
            if (p.has("shininess")) {
                p.fail(p.at(kind.sceneKey), "give either 'roughness' or 'shininess', not both");
            }
            material.shininess = blinnPhongExponent(p.number(kind.sceneKey, 0.5f, Range::closed(0.0f, 1.0f)));
            continue;
        }
        mapOf(material, kind.slot) = readTexture(*texture, p.at(kind.sceneKey), materialIndex, kind.slot, file);
        material.mapFiles[static_cast<std::size_t>(kind.slot)] =
            texture->contains("file") ? texture->at("file").get<std::string>()
                                      : texture->at("type").get<std::string>() + " texture";
    }
    material.bumpScale = p.number("bump_scale", material.bumpScale);
    material.normalConvention = readNormalConvention(p);
}

}  // namespace

NormalMapConvention readNormalConvention(Parameters& parameters) {
    if (!parameters.has("normal_convention")) {
        return NormalMapConvention::opengl;
    }
    return parameters.choice("normal_convention", "normal map convention", {"opengl", "directx"}) == 0
               ? NormalMapConvention::opengl
               : NormalMapConvention::directx;
}

void readMaterials(const json& materials, SceneFile& file) {
    if (!materials.is_object()) {
        throw inputError(file.source, "/materials",
                         "expected an object of named materials, got " + describeJson(materials));
    }
    Scene& scene = file.description.scene;
    for (const auto& item : materials.items()) {
        Parameters p = file.parameters(item.value(), "/materials/" + readable(item.key()));
        Material material;
        material.name = item.key();
        material.ambient = p.color("ambient", material.ambient);
        material.diffuse = p.color("diffuse", material.diffuse);
        material.specular = p.color("specular", material.specular);
        material.shininess = p.number("shininess", material.shininess, Range::closed(0.0f, maxShininess));
        material.reflectivity = p.number("reflectivity", 0.0f, Range::closed(0.0f, 1.0f));
        material.transparency = p.number("transparency", 0.0f, Range::closed(0.0f, 1.0f));
        material.ior = p.number("ior", material.ior, Range::openClosed(0.0f, 100.0f));
        // MTL's Tf: what refracted light keeps at each surface it crosses, per channel.
        material.transmissionFilter = p.color("transmission_filter", material.transmissionFilter);
        if (material.transmissionFilter.x > 1.0f || material.transmissionFilter.y > 1.0f ||
            material.transmissionFilter.z > 1.0f) {
            p.fail(p.at("transmission_filter"), "a filter keeps at most all of the light: components must be <= 1");
        }
        if (material.reflectivity + material.transparency > 1.0f) {
            p.fail(p.path(), "reflectivity + transparency must be <= 1");
        }
        material.emission = p.color("emission", material.emission);
        readMaps(p, static_cast<int>(scene.materials().size()), material, file);
        p.finish();
        scene.addMaterial(std::move(material));
    }
}

}  // namespace tessera
