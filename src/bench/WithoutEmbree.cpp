// EmbreeBench.hpp in a build without Embree (CMake compiles this file instead of EmbreeBench.cpp):
// there is nothing to compare with, so no command offers the comparison and asking for one fails.
#include "tessera/bench/EmbreeBench.hpp"

#include "tessera/core/Error.hpp"

namespace tessera {

bool embreeIsBuiltIn() {
    return false;
}

EmbreeComparison compareWithEmbree(const std::string&, int, int, const LoadOptions&) {
    throw Error(ExitCode::failure, "this tessera is built without Embree (libembree-dev)");
}

std::string EmbreeComparison::toText() const {
    return {};  // no comparison exists to print: compareWithEmbree never returns one here
}

}  // namespace tessera
