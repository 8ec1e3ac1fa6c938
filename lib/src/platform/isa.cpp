#include "ibvs/platform/isa.hpp"

#include <cstdlib>
#include <string_view>

namespace ibvs::isa {
namespace {

Isa choose() {
  Isa b = Isa::generic;
  for (int i = kCount - 1; i > 0; --i)
    if (supported(Isa(i))) {
      b = Isa(i);
      break;
    }
  for (const char* var : {"IBVS_ISA", "IBVS_GPF_ISA"}) {
    if (const char* cap = std::getenv(var)) {
      for (int i = 0; i < kCount; ++i)
        if (std::string_view(cap) == name(Isa(i)) && int(b) > i) b = Isa(i);
    }
  }
  return b;
}

}  // namespace

bool supported(Isa isa) {
  switch (isa) {
    case Isa::generic: return true;
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
    case Isa::avx2: return __builtin_cpu_supports("avx2");
    case Isa::avx512: return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vl");
#endif
    default: return false;
  }
}

Isa best() {
  static const Isa b = choose();
  return b;
}

const char* name(Isa isa) {
  switch (isa) {
    case Isa::avx2: return "avx2";
    case Isa::avx512: return "avx512";
    default: return "generic";
  }
}

}  // namespace ibvs::isa
