// libFuzzer target: the CSV and OpenSim readers, the gait builders on top of them, the gait
// bounds, the force-plate reader and the assist profile reader must reject any input with
// hexo::InputError, never crash. The first byte picks the format: bit 3 set, an assist torque
// profile splined at four times; otherwise bit 2 set, a force-plate file (OpenSim _grf.mot) read at
// three times; otherwise bit 0 set, an OpenSim motion file, clear, a CSV gait.
#include <hexo/assist_profile.hpp>
#include <hexo/bounds.hpp>
#include <hexo/gait.hpp>
#include <hexo/inverse_dynamics.hpp>
#include <hexo/io.hpp>

#include <cstddef>
#include <cstdint>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  const std::string text(reinterpret_cast<const char*>(data) + 1, size - 1);
  try {
    if (data[0] & 8) {
      const hexo::AssistProfile p = hexo::parseAssistProfile(text, "fuzz_profile.csv");
      hexo::assistTorques(p, {0.0, 0.3, 0.7, 1.1}, 0.0, 1.0, 70.0, 0.5);
    } else if (data[0] & 4) {
      const hexo::StorageTable t = hexo::parseStorage(text, "fuzz_grf.mot");
      hexo::grfFromStorage(t, {0.0, 0.05, 0.1});
    } else if (data[0] & 1) {
      const hexo::StorageTable t = hexo::parseStorage(text, "fuzz.mot");
      hexo::bounds::checkGait(hexo::gaitFromStorage(t));
    } else {
      const hexo::CsvTable t = hexo::parseCsv(text, "fuzz.csv");
      hexo::bounds::checkGait(hexo::gaitFromCsv(t));
    }
  } catch (const hexo::InputError&) {
  }
  return 0;
}
