#pragma once

#include <vector>

namespace tessera {

// The instruction sets the ray kernel is compiled for, in one binary: the kernel for the best one
// the CPU has is chosen at start-up (TreeSettings::isa), so tessera runs on any x86-64 and needs no
// -march flag. sse2 is part of every x86-64 CPU: 4-wide tree and blocks of four triangles. avx2:
// 8-wide tree and blocks of eight, in 256-bit registers (src/geometry/WideKernelAvx2.cpp). avx512
// (AVX-512 F, VL, DQ): the same 8-wide tree and blocks as avx2, walked with AVX-512VL instructions,
// and packets tested sixteen rays to a 512-bit register (src/geometry/WideKernelAvx512.cpp).
enum class Isa { sse2, avx2, avx512 };

const char* isaName(Isa isa);
// The width of the wide tree and of the triangle blocks the kernel of `isa` walks: 4 or 8. Inline:
// every mesh query asks it (out of line it was 1 % of the kitchen's single-ray instructions).
inline int treeWidth(Isa isa) {
    return isa == Isa::sse2 ? 4 : 8;
}
// Every instruction set of the kernel that this CPU can run (CPUID, through the compiler's
// __builtin_cpu_supports), baseline first.
std::vector<Isa> supportedIsas();
// The kernel chosen at start-up: the fastest this CPU runs as measured (docs/performance.md,
// "AVX-512"), unless the environment variable TESSERA_ISA names one (sse2, avx2 or avx512), which
// this CPU must run; otherwise a usage Error (exit code 2) names the variable and what is wrong.
Isa bestIsa();

}  // namespace tessera
