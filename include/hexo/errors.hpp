// Two tiers of checks (see docs/design.md):
//  - user input (files, options, argument sizes): always on, throws hexo::InputError
//    with a message that names the file/element/column, the value and what was expected;
//  - internal invariants: HEXO_ASSERT, compiled out with NDEBUG.
#pragma once

#include <cassert>
#include <sstream>
#include <stdexcept>
#include <string>

namespace hexo {

/// Bad user input: a file, an element, a column or an option. The CLI maps it to exit code 2.
class InputError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

/// Throws InputError("<what>: expected <expected>, got <got>") when sizes differ.
inline void require_size(long got, long expected, const char* what) {
  if (got != expected) {
    std::ostringstream os;
    os << what << ": wrong size, expected " << expected << ", got " << got;
    throw InputError(os.str());
  }
}

}  // namespace hexo

#define HEXO_ASSERT(cond, msg) assert((cond) && (msg))
