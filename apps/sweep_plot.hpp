// hexo sweep plot: a sweep's outputs against one of its parameters (cairo, through hexo/plot.hpp; apart
// from apps/sweep.cpp so that the library the Python package links needs no picture code).
#pragma once

#include <iosfwd>

namespace hexo::cli {

/// `hexo sweep plot CSV --x PARAM --y COLUMN[,COLUMN...] --out FILE.png|svg` (argv[1] == "sweep",
/// argv[2] == "plot"): exit code 0, 2 bad input, 3 the picture could not be written.
int sweepPlotMain(int argc, const char* const* argv, std::ostream& out, std::ostream& err);

}  // namespace hexo::cli
