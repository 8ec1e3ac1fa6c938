#pragma once
// The instruction sets the hot kernels are compiled for, beside plain x86-64:
// one binary runs everywhere and takes the best path this CPU has, chosen once
// at run time (the gpf's particle kernels, docs/gpf-kernels.md; the
// pseudo-inverse's point path, docs/performance.md). Every path gives the
// same bits; tests compare each supported one with the generic one.

namespace ibvs::isa {

enum class Isa : int { generic = 0, avx2 = 1, avx512 = 2 };
inline constexpr int kCount = 3;

/// Whether this CPU runs the path (avx512: AVX-512 F and VL).
bool supported(Isa isa);
/// The best supported path, chosen once. IBVS_ISA=generic|avx2|avx512 caps it
/// (for measurements and for checking a path by hand); IBVS_GPF_ISA, its
/// former name, is still read, and the lower of the two caps wins.
Isa best();
const char* name(Isa isa);

}  // namespace ibvs::isa
