#include "tessera/core/Isa.hpp"

#include "tessera/core/Error.hpp"

#include <cstdlib>
#include <cstring>
#include <string>

namespace tessera {

const char* isaName(Isa isa) {
    switch (isa) {
    case Isa::avx512:
        return "avx512";
    case Isa::avx2:
        return "avx2";
    case Isa::sse2:
        break;
    }
    return "sse2";
}

std::vector<Isa> supportedIsas() {
    std::vector<Isa> isas{Isa::sse2};
#if defined(__x86_64__) || defined(__i386__)
    if (__builtin_cpu_supports("avx2")) {
        isas.push_back(Isa::avx2);
        // The AVX-512 kernel's instructions: F (512-bit registers, mask compares), VL (the same on
        // 256-bit registers, for the 8-wide tree), DQ (vpmovd2m, the sign bits to a mask).
        if (__builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vl") &&
            __builtin_cpu_supports("avx512dq")) {
            isas.push_back(Isa::avx512);
        }
    }
#endif
    return isas;
}

Isa bestIsa() {
    const std::vector<Isa> isas = supportedIsas();
    const char* const forced = std::getenv("TESSERA_ISA");
    if (forced != nullptr && *forced != '\0') {
        for (const Isa isa : {Isa::sse2, Isa::avx2, Isa::avx512}) {
            if (std::strcmp(forced, isaName(isa)) == 0) {
                for (const Isa supported : isas) {
                    if (supported == isa) {
                        return isa;
                    }
                }
                throw usageError(std::string("TESSERA_ISA=") + forced +
                                         ": this CPU cannot run that ray kernel");
            }
        }
        throw usageError(std::string("TESSERA_ISA=") + forced +
                                 ": not a ray kernel (expected sse2, avx2 or avx512)");
    }
    return isas.back();
}

}  // namespace tessera
