#include "tessera/core/Isa.hpp"

namespace tessera {

const char* isaName(Isa isa) {
    return isa == Isa::avx2 ? "avx2" : "sse2";
}

Isa bestIsa() {
#if defined(__x86_64__) || defined(__i386__)
    if (__builtin_cpu_supports("avx2")) {
        return Isa::avx2;
    }
#endif
    return Isa::sse2;
}

std::vector<Isa> supportedIsas() {
    std::vector<Isa> isas{Isa::sse2};
    if (bestIsa() == Isa::avx2) {
        isas.push_back(Isa::avx2);
    }
    return isas;
}

}  // namespace tessera
