// joinDistribution in a build without MPI (CMake compiles this file instead of MpiDistribution.cpp):
// every run is one process alone.
#include "tessera/app/Distribution.hpp"

namespace tessera {

std::unique_ptr<Distribution> joinDistribution(int&, char**&) {
    return std::make_unique<SingleProcess>();
}

}  // namespace tessera
