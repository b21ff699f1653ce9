// The shared data set (../shared/data, or HEXO_SHARED_DATA): where its real trial is, and what a test
// does when it is missing. A missing data set is never a pass: under ctest, which sets
// HEXO_SKIP_RETURN_CODE for the tests tagged [data] (tests/CMakeLists.txt), the process ends with that
// code and ctest reports a skip; in CI (CI=true), which has the data, and when run directly, the test
// fails.
#pragma once

#include <catch2/catch.hpp>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

namespace hexo::test {

/// The shared OpenSim trial's folder (subject01's walk).
inline std::filesystem::path trialDir() {
  const char* e = std::getenv("HEXO_SHARED_DATA");
  return std::filesystem::path(e && *e ? e : HEXO_TEST_SHARED_DATA) / "opensim_gait10dof_subject01_walk";
}

/// True if `file` of the shared data is there; otherwise a skip under ctest, a failure elsewhere.
inline bool haveSharedFile(const std::filesystem::path& file) {
  if (std::filesystem::exists(file)) return true;
  const char* ci = std::getenv("CI");
  if (ci && std::string(ci) == "true") FAIL("shared data not found: " << file.string() << ": CI has the data, a skip fails there");
  if (const char* code = std::getenv("HEXO_SKIP_RETURN_CODE"); code && *code) {
    std::printf("SKIP: shared data not found: %s (set HEXO_SHARED_DATA to its folder)\n", file.string().c_str());
    std::fflush(stdout);
    std::_Exit(std::atoi(code));
  }
  FAIL("shared data not found: " << file.string() << " (set HEXO_SHARED_DATA to its folder; ctest reports this as a skip)");
  return false;
}

}  // namespace hexo::test
