#include "sweep_plot.hpp"

#include "sweep.hpp"

#include <hexo/errors.hpp>
#include <hexo/plot.hpp>

#include <CLI/CLI.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <ostream>
#include <sstream>

namespace hexo::cli {

namespace {
bool number(const std::string& s, double& v) {
  char* end = nullptr;
  v = std::strtod(s.c_str(), &end);
  return !s.empty() && end == s.c_str() + s.size() && std::isfinite(v);
}

/// Draws each --y column against the --x parameter, one line per combination of the other parameters
/// (the cases that did not run left out).
void plotSweep(const std::string& csv_path, const std::string& x, const std::vector<std::string>& ys, const std::string& out_path, std::ostream& out) {
  std::ifstream in(csv_path, std::ios::binary);
  if (!in) throw InputError("hexo sweep plot: cannot read " + csv_path);
  std::string line;
  if (!std::getline(in, line) || line.rfind("case,cases,status,", 0) != 0) throw InputError("hexo sweep plot: " + csv_path + " is not a hexo sweep CSV");
  const std::vector<std::string> header = csvFields(line);
  const auto first_result = std::find(header.begin(), header.end(), kFirstResultColumn);
  if (first_result == header.end()) throw InputError("hexo sweep plot: " + csv_path + " has no result columns");
  const size_t p0 = 6, p1 = static_cast<size_t>(first_result - header.begin());  // the parameters: [p0, p1)
  auto column = [&](const std::string& name, bool parameter) -> size_t {
    const auto it = std::find(header.begin() + static_cast<long>(parameter ? p0 : p1), parameter ? first_result : header.end(), name);
    if (it == (parameter ? first_result : header.end())) {
      std::string list;
      for (size_t i = parameter ? p0 : p1; i < (parameter ? p1 : header.size()); ++i) list += (list.empty() ? "" : ", ") + header[i];
      throw InputError("hexo sweep plot: " + std::string(parameter ? "--x " : "--y ") + name + ": not a " + (parameter ? "swept parameter" : "result column") +
                       " of " + csv_path + "; expected one of " + list);
    }
    return static_cast<size_t>(it - header.begin());
  };
  const size_t cx = column(x, true);
  std::vector<size_t> cy;
  for (const std::string& y : ys) cy.push_back(column(y, false));
  // line label (the other parameters' values) -> points (x, y per column)
  std::map<std::string, std::vector<std::vector<double>>> lines;
  size_t used = 0, skipped = 0;
  for (size_t n = 2; std::getline(in, line); ++n) {
    const std::vector<std::string> f = csvFields(line);
    if (f.size() != header.size()) throw InputError("hexo sweep plot: " + csv_path + ": line " + std::to_string(n) + " has " + std::to_string(f.size()) + " fields, the header " + std::to_string(header.size()));
    if (f[2] != "ok") {
      ++skipped;
      continue;
    }
    std::vector<double> pt(1 + cy.size());
    if (!number(f[cx], pt[0])) throw InputError("hexo sweep plot: --x " + x + ": value '" + f[cx] + "' on line " + std::to_string(n) + " is not a number");
    for (size_t i = 0; i < cy.size(); ++i)
      if (!number(f[cy[i]], pt[1 + i])) throw InputError("hexo sweep plot: " + ys[i] + " on line " + std::to_string(n) + " is not a number");
    std::string label;
    for (size_t c = p0; c < p1; ++c)
      if (c != cx) label += (label.empty() ? "" : ", ") + header[c] + " " + f[c];
    lines[label].push_back(pt);
    ++used;
  }
  if (used == 0) throw InputError("hexo sweep plot: " + csv_path + " has no case that ran");
  const plot::Color pal[6] = {plot::colors::human, plot::colors::exo, plot::colors::green, plot::colors::purple, plot::colors::red, plot::colors::reference};
  plot::Figure fig("hexo sweep: " + std::filesystem::path(csv_path).filename().string(), static_cast<int>(ys.size()), 1, 960,
                   std::max(360.0, 300.0 * static_cast<double>(ys.size())));
  fig.note = std::to_string(used) + " cases" + (skipped ? " (" + std::to_string(skipped) + " that did not run left out)" : "") + "; one line per combination of the other parameters";
  for (size_t i = 0; i < ys.size(); ++i) {
    plot::Axes& ax = fig.at(static_cast<int>(i), 0);
    ax.ylabel = ys[i];
    if (i + 1 == ys.size()) ax.xlabel = x;
    size_t k = 0;
    for (auto& [label, pts] : lines) {
      std::sort(pts.begin(), pts.end());
      std::vector<double> xs, vs;
      for (const auto& pt : pts) xs.push_back(pt[0]), vs.push_back(pt[1 + i]);
      ax.line(label, xs, vs, pal[k % 6], k / 6 % 2 ? plot::Dash::Dashed : plot::Dash::Solid);
      ++k;
    }
  }
  plot::save(fig, out_path, 1.0);
  out << "hexo sweep plot: " << used << " cases, " << lines.size() << " line" << (lines.size() > 1 ? "s" : "") << " per plot; wrote " << out_path << "\n";
}
}  // namespace

int sweepPlotMain(int argc, const char* const* argv, std::ostream& out, std::ostream& err) {
  CLI::App app{"hexo sweep plot: result columns of a sweep's CSV against one of its parameters, one line per combination of the others"};
  app.name("hexo sweep plot");
  std::string csv, x, out_path;
  std::vector<std::string> ys;
  app.add_option("csv", csv, "The sweep's CSV (hexo sweep --out, or hexo sweep merge's)")->required()->check(CLI::ExistingFile);
  app.add_option("--x", x, "The swept parameter on the horizontal axis (its values numbers)")->required();
  app.add_option("--y", ys, "Result columns, one plot each (e.g. human_hip_r_positive_work_J)")->required()->delimiter(',');
  app.add_option("--out", out_path, "The picture: .png or .svg")->required();
  bool force = false;
  app.add_flag("--force", force, "Replace the picture --out if it exists");
  std::vector<std::string> args;
  for (int i = argc - 1; i >= 3; --i) args.push_back(argv[i]);
  try {
    app.parse(args);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e, out, err);
  } catch (const CLI::ParseError& e) {
    app.exit(e, err, err);
    return 2;
  }
  try {
    const std::string ext = std::filesystem::path(out_path).extension().string();
    if (ext != ".png" && ext != ".svg") throw InputError("--out " + out_path + ": expected a .png or .svg file");
    if (std::filesystem::exists(out_path) && !force) throw InputError("--out " + out_path + " exists: --force to replace it");
    plotSweep(csv, x, ys, out_path, out);
    return 0;
  } catch (const InputError& e) {
    err << "hexo: error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    err << "hexo: failed: " << e.what() << "\n";
    return 3;
  }
}

}  // namespace hexo::cli
