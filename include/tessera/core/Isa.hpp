#pragma once

#include <vector>

namespace tessera {

// The instruction sets the ray kernel is compiled for, in one binary: the kernel for the best one
// the CPU has is chosen at start-up (TreeSettings::isa), so tessera runs on any x86-64 and needs no
// -march flag. sse2 is part of every x86-64 CPU: 4-wide tree and blocks of four triangles. avx2:
// 8-wide tree and blocks of eight, in 256-bit registers (src/geometry/WideKernelAvx2.cpp).
enum class Isa { sse2, avx2 };

const char* isaName(Isa isa);
// The best instruction set this CPU has among the kernel's (CPUID, through the compiler's
// __builtin_cpu_supports).
Isa bestIsa();
// Every instruction set of the kernel that this CPU can run, baseline first.
std::vector<Isa> supportedIsas();

}  // namespace tessera
