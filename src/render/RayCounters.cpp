#include "tessera/render/RayCounters.hpp"

namespace tessera {

RayCounters& RayCounters::operator+=(const RayCounters& other) {
    primary += other.primary;
    shadow += other.shadow;
    areaShadow += other.areaShadow;
    reflection += other.reflection;
    refraction += other.refraction;
    cutout += other.cutout;
    textureLookups += other.textureLookups;
    return *this;
}

}  // namespace tessera
