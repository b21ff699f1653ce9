// libFuzzer target: the CSV and OpenSim readers and the gait builders on top of them must reject
// any input with hexo::InputError, never crash. The first byte picks the format.
#include <hexo/gait.hpp>
#include <hexo/io.hpp>

#include <cstddef>
#include <cstdint>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  const std::string text(reinterpret_cast<const char*>(data) + 1, size - 1);
  try {
    if (data[0] & 1) {
      const hexo::StorageTable t = hexo::parseStorage(text, "fuzz.mot");
      hexo::gaitFromStorage(t);
    } else {
      const hexo::CsvTable t = hexo::parseCsv(text, "fuzz.csv");
      hexo::gaitFromCsv(t);
    }
  } catch (const hexo::InputError&) {
  }
  return 0;
}
