// libFuzzer target: hexo's command line. The input is split at newlines into arguments; parsing
// and the input checks that run before anything is written (model, gait, options) must either
// accept the command or reject it with an exit code or hexo::InputError, never crash or hang.
// Nothing is computed or written here.
#include "cli.hpp"

#include <hexo/errors.hpp>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::vector<std::string> args{"hexo"};
  std::string cur;
  for (size_t i = 0; i < size; ++i) {
    const char c = static_cast<char>(data[i]);
    if (c == '\n') {
      args.push_back(cur), cur.clear();
    } else {
      cur.push_back(c);
    }
  }
  if (!cur.empty()) args.push_back(cur);
  std::vector<const char*> argv;
  for (const std::string& a : args) argv.push_back(a.c_str());
  argv.push_back(nullptr);
  hexo::cli::Command cmd;
  std::ostringstream out, err;
  if (hexo::cli::parseCommandLine(static_cast<int>(args.size()), argv.data(), cmd, out, err) >= 0) return 0;
  if (cmd.which == hexo::cli::Command::Which::Model) {
    // hexo model: the wearer and its URDF, loaded back (nothing written)
    try {
      hexo::loadSystemFromString(hexo::cli::modelUrdf(cmd.model), "fuzz");
    } catch (const hexo::InputError&) {
    }
    return 0;
  }
  const bool verify = cmd.which == hexo::cli::Command::Which::Verify;
  hexo::cli::CommonOptions o = verify ? cmd.verify : cmd.id;
  // the checks do not depend on the sample count; fewer samples keep the fuzzer fast
  o.samples = std::min(o.samples, 40);
  // the motion fit is a numerical stage, not an input check (tests/test_motion_fit.cpp): left out,
  // it would make each run a Gauss-Newton solve
  o.fit = "none";
  try {
    const hexo::cli::Prepared p = hexo::cli::prepare(o);
    if (verify) hexo::cli::checkVerifyInput(o, cmd.verify_only, p);
  } catch (const hexo::InputError&) {
  }
  return 0;
}
