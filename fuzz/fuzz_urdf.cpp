// libFuzzer target: the URDF loader must reject any input with hexo::InputError, never crash.
#include <hexo/system.hpp>

#include <cstddef>
#include <cstdint>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    hexo::loadSystemFromString(std::string(reinterpret_cast<const char*>(data), size), "fuzz.urdf");
  } catch (const hexo::InputError&) {
  }
  return 0;
}
