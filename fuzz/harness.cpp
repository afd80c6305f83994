// One libFuzzer harness: built once per target as fuzz_NAME with
// TOONFACE_FUZZ_TARGET="NAME" (fuzz/CMakeLists.txt).
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string_view>

#include "fuzz/targets.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const toonface::fuzz::Target* const target = [] {
    const toonface::fuzz::Target* t = toonface::fuzz::find_target(TOONFACE_FUZZ_TARGET);
    if (t == nullptr) {
      std::fprintf(stderr, "fuzz: no target '%s' in fuzz/targets.cpp\n", TOONFACE_FUZZ_TARGET);
      std::abort();
    }
    return t;
  }();
  target->run(std::string_view(reinterpret_cast<const char*>(data), size));
  return 0;
}
