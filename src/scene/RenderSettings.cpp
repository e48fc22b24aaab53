#include "tessera/scene/RenderSettings.hpp"

namespace tessera {

const char* samplingName(Sampling sampling) {
    switch (sampling) {
        case Sampling::jittered: return "jittered";
        case Sampling::regular: return "regular";
        case Sampling::random: return "random";
    }
    return "jittered";
}

std::optional<Sampling> samplingFromName(const std::string& name) {
    for (const Sampling sampling : {Sampling::jittered, Sampling::regular, Sampling::random}) {
        if (name == samplingName(sampling)) {
            return sampling;
        }
    }
    return std::nullopt;
}

}  // namespace tessera
