#include <hexo/errors.hpp>
#include <hexo/io.hpp>

#include <unistd.h>

#include <charconv>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace hexo {

namespace fs = std::filesystem;

int CsvTable::column(const std::string& name) const {
  for (size_t i = 0; i < header.size(); ++i)
    if (header[i] == name) return static_cast<int>(i);
  return -1;
}

namespace {
std::string trim(const std::string& s) {
  const auto a = s.find_first_not_of(" \t\r\n");
  if (a == std::string::npos) return "";
  const auto b = s.find_last_not_of(" \t\r\n");
  return s.substr(a, b - a + 1);
}
std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::string cell;
  std::istringstream is(line);
  while (std::getline(is, cell, ',')) out.push_back(trim(cell));
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}
/// The field as a finite number, or InputError naming the file, the line and the column.
double parseField(const std::string& f, const std::string& path, int lineno, const std::string& column) {
  double v = 0;
  const auto [ptr, ec] = std::from_chars(f.data(), f.data() + f.size(), v);
  if (f.empty() || ec != std::errc() || ptr != f.data() + f.size() || !std::isfinite(v))
    throw InputError(path + ": line " + std::to_string(lineno) + ", column '" + column + "': \"" + f + "\" is not a finite number");
  return v;
}
}  // namespace

std::string readInputFile(const std::string& path, const std::string& what, std::uintmax_t max_bytes) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (ec || !fs::exists(st)) throw InputError(path + ": cannot open the " + what + " (no such file)");
  // a device, a pipe or a folder could block or never end: only regular files are read
  if (!fs::is_regular_file(st)) throw InputError(path + ": the " + what + " is not a regular file");
  const std::uintmax_t size = fs::file_size(path, ec);
  if (ec) throw InputError(path + ": cannot read the size of the " + what);
  if (size > max_bytes)
    throw InputError(path + ": the " + what + " has " + std::to_string(size) + " bytes; at most " + std::to_string(max_bytes) + " expected");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open the " + what + " (not readable)");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

namespace {
std::string slurp(const std::string& path) { return readInputFile(path, "table file"); }
/// Appends one data row: one finite number per header column.
void addRow(CsvTable& t, const std::vector<std::string>& cells, const std::string& path, int lineno) {
  if (cells.size() != t.header.size())
    throw InputError(path + ": line " + std::to_string(lineno) + ": " + std::to_string(cells.size()) + " fields, expected " +
                     std::to_string(t.header.size()) + " (one per header column)");
  std::vector<double> row(cells.size());
  for (size_t c = 0; c < cells.size(); ++c) row[c] = parseField(cells[c], path, lineno, t.header[c]);
  t.rows.push_back(std::move(row));
}
}  // namespace

CsvTable readCsv(const std::string& path) { return parseCsv(slurp(path), path); }
StorageTable readStorage(const std::string& path) { return parseStorage(slurp(path), path); }

CsvTable parseCsv(const std::string& text, const std::string& path) {
  std::istringstream in(text);
  CsvTable t;
  t.source = path;
  std::string line;
  int lineno = 0;
  while (std::getline(in, line)) {
    ++lineno;
    const std::string s = trim(line);
    if (s.empty() || s[0] == '#') continue;
    if (t.header.empty()) {
      t.header = split(s);
      for (size_t c = 0; c < t.header.size(); ++c)
        if (t.header[c].empty()) throw InputError(path + ": line " + std::to_string(lineno) + ": column " + std::to_string(c + 1) + " has no name");
      continue;
    }
    addRow(t, split(s), path, lineno);
  }
  if (t.header.empty()) throw InputError(path + ": empty file, expected a header row");
  return t;
}

StorageTable parseStorage(const std::string& text, const std::string& path) {
  std::istringstream in(text);
  StorageTable t;
  t.source = path;
  std::string line;
  int lineno = 0;
  bool header_done = false;
  while (std::getline(in, line)) {
    ++lineno;
    const std::string s = trim(line);
    if (!header_done) {
      if (s.rfind("inDegrees", 0) == 0) t.in_degrees = s.find("yes") != std::string::npos;
      if (s == "endheader") header_done = true;
      continue;
    }
    if (s.empty()) continue;
    std::istringstream is(s);
    std::vector<std::string> cells;
    for (std::string c; is >> c;) cells.push_back(c);
    if (t.header.empty()) {
      t.header = cells;
      continue;
    }
    addRow(t, cells, path, lineno);
  }
  if (!header_done) throw InputError(path + ": no 'endheader' line: not an OpenSim .mot/.sto file");
  if (t.header.empty()) throw InputError(path + ": no column names after 'endheader'");
  return t;
}

void writeFileAtomic(const fs::path& path, const std::string& content) {
  // (built by appending: GCC 12 warns falsely, -Wrestrict, on a chain of string '+')
  std::string name = ".";
  name += path.filename().string();
  name += ".tmp";
  name += std::to_string(::getpid());
  const fs::path tmp = path.parent_path() / name;
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error(tmp.string() + ": cannot write");
    out << content;
    out.flush();
    if (!out) {
      std::error_code ec;
      fs::remove(tmp, ec);
      throw std::runtime_error(path.string() + ": write failed");
    }
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw std::runtime_error(path.string() + ": cannot rename the temporary file into place");
  }
}

void prepareOutputDir(const fs::path& dir, bool overwrite) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir)) throw InputError("--out " + dir.string() + ": cannot create the output folder (" + ec.message() + ")");
  if (!overwrite)
    for (const char* f : {"id.csv", "summary.json"})
      if (fs::exists(dir / f))
        throw InputError("--out " + dir.string() + ": already holds results (" + f + "); pass --force to replace them");
  const fs::path probe = dir / (".hexo_write_test" + std::to_string(::getpid()));
  {
    std::ofstream p(probe);
    if (!p) throw InputError("--out " + dir.string() + ": folder is not writable");
  }
  fs::remove(probe, ec);
}

std::string fmt(double x) {
  char buf[32];
  const auto [ptr, ec] = std::to_chars(buf, buf + sizeof buf, x);
  return ec == std::errc() ? std::string(buf, ptr) : std::string("nan");
}

}  // namespace hexo
