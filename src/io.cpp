#include <hexo/errors.hpp>
#include <hexo/io.hpp>

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include <charconv>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <map>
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
  std::string text = ss.str();
  // a UTF-8 byte order mark (what spreadsheet programs put before a CSV's first column name) is no text
  if (text.rfind("\xEF\xBB\xBF", 0) == 0) text.erase(0, 3);
  return text;
}

namespace {
std::string slurp(const std::string& path) { return readInputFile(path, "table file"); }
/// Two columns of one name: a reader would take one of them silently.
void requireDistinctNames(const std::vector<std::string>& header, const std::string& path, int lineno) {
  std::map<std::string, size_t> seen;
  for (size_t c = 0; c < header.size(); ++c) {
    const auto [it, fresh] = seen.emplace(header[c], c);
    if (!fresh)
      throw InputError(path + ": line " + std::to_string(lineno) + ": columns " + std::to_string(it->second + 1) + " and " +
                       std::to_string(c + 1) + " are both named '" + header[c] + "'; expected distinct column names");
  }
}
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
      requireDistinctNames(t.header, path, lineno);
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
  long n_rows = -1;  // the header's nRows (or the older format's datarows), when it has one
  int n_rows_line = 0;
  while (std::getline(in, line)) {
    ++lineno;
    const std::string s = trim(line);
    if (!header_done) {
      if (s.rfind("inDegrees", 0) == 0) t.in_degrees = s.find("yes") != std::string::npos, t.in_degrees_given = true;
      for (const char* key : {"nRows=", "datarows "})
        if (s.rfind(key, 0) == 0) {
          const std::string v = trim(s.substr(std::strlen(key)));
          char* end = nullptr;
          const long n = std::strtol(v.c_str(), &end, 10);
          if (v.empty() || *end != '\0' || n < 0)
            throw InputError(path + ": line " + std::to_string(lineno) + ": '" + s + "'; expected a count of rows");
          n_rows = n, n_rows_line = lineno;
        }
      if (s == "endheader") header_done = true;
      continue;
    }
    if (s.empty()) continue;
    std::istringstream is(s);
    std::vector<std::string> cells;
    for (std::string c; is >> c;) cells.push_back(c);
    if (t.header.empty()) {
      t.header = cells;
      requireDistinctNames(t.header, path, lineno);
      continue;
    }
    addRow(t, cells, path, lineno);
  }
  if (!header_done) throw InputError(path + ": no 'endheader' line: not an OpenSim .mot/.sto file");
  if (t.header.empty()) throw InputError(path + ": no column names after 'endheader'");
  // a file cut short at a line's end reads as a shorter recording: its header says otherwise
  if (n_rows >= 0 && static_cast<size_t>(n_rows) != t.rows.size())
    throw InputError(path + ": line " + std::to_string(n_rows_line) + " of the header gives " + std::to_string(n_rows) + " rows, but the file has " +
                     std::to_string(t.rows.size()) + " data rows: the file is cut short, or its header is wrong");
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

namespace {
// What the interrupt handler removes: the paths of the OutputDir alive (one per process: the CLI's).
constexpr size_t kPathMax = 4096;
char g_lock[kPathMax], g_staging[kPathMax], g_dir[kPathMax];
volatile std::sig_atomic_t g_active = 0, g_created = 0;

extern "C" void removeOutputsOnSignal(int sig) {
  // only async-signal-safe calls here: unlink, rmdir, signal, raise
  if (g_active) {
    ::unlink(g_lock);
    ::rmdir(g_staging);  // empty unless files were being written: then the next run removes it
    if (g_created) ::rmdir(g_dir);
  }
  std::signal(sig, SIG_DFL);
  std::raise(sig);
}

bool copyPath(char (&to)[kPathMax], const fs::path& p) {
  const std::string s = p.string();
  if (s.size() >= kPathMax) return false;
  std::memcpy(to, s.c_str(), s.size() + 1);
  return true;
}

bool allDigits(const std::string& s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
}

/// Left by a run that was killed: a staging folder, a temporary file of writeFileAtomic, a probe.
bool isLeftover(const std::string& name) {
  if (name.rfind(".hexo-run-", 0) == 0 || name.rfind(".hexo_write_test", 0) == 0) return true;
  const size_t t = name.rfind(".tmp");
  return name.size() > 1 && name[0] == '.' && t != std::string::npos && allDigits(name.substr(t + 4));
}
}  // namespace

bool OutputDir::isResultFile(const std::string& name) {
  if (name == "id.csv" || name == "summary.json" || name == "verify.csv" || name == "index.html") return true;
  // the OpenSim files of --sto (hexo id's and hexo verify's)
  for (const char* sto : {"id_moments.sto", "id_motion.mot", "id_grf.mot", "id_grf_exo.mot", "verify_reference.mot", "verify_replay.mot"})
    if (name == sto) return true;
  // the pictures (docs/pictures.md)
  for (const char* ext : {".png", ".svg", ".gif"}) {
    const std::string e(ext);
    if (name.size() > e.size() && name.compare(name.size() - e.size(), e.size(), e) == 0) return true;
  }
  for (const char* side : {"id_right_", "id_left_"}) {
    const std::string p(side);
    if (name.rfind(p, 0) == 0 && name.size() > p.size() + 4 && name.compare(name.size() - 4, 4, ".csv") == 0 &&
        allDigits(name.substr(p.size(), name.size() - p.size() - 4)))
      return true;
  }
  return false;
}

OutputDir::OutputDir(const fs::path& dir, bool overwrite) : dir_(dir) {
  const std::string where = "--out " + dir.string() + ": ";
  std::error_code ec;
  created_ = !fs::exists(dir_, ec);
  fs::create_directories(dir_, ec);
  if (ec || !fs::is_directory(dir_)) throw InputError(where + "cannot create the output folder (" + ec.message() + ")");
  lock_ = dir_ / ".hexo.lock";
  staging_ = dir_ / (".hexo-run-" + std::to_string(::getpid()));
  try {
    // the lock: flock on .hexo.lock, which holds the holder's process id. The holder removes it
    // when done; one who locked the removed file (it opened it just before) tries again.
    for (int attempt = 0; lock_fd_ < 0; ++attempt) {
      const int fd = ::open(lock_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
      if (fd < 0) throw InputError(where + "folder is not writable (" + std::strerror(errno) + ")");
      if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
        char buf[32] = {};
        const ssize_t n = ::pread(fd, buf, sizeof buf - 1, 0);
        ::close(fd);
        std::string pid = n > 0 ? trim(std::string(buf, static_cast<size_t>(n))) : "";
        throw InputError(where + "in use by process " + (allDigits(pid) ? pid : std::string("(not known yet)")) +
                         ", another hexo run writing there; wait for it to end or choose another --out");
      }
      struct stat held {}, named {};
      if (::fstat(fd, &held) == 0 && ::stat(lock_.c_str(), &named) == 0 && held.st_ino == named.st_ino && held.st_dev == named.st_dev) {
        lock_fd_ = fd;
      } else {
        ::close(fd);
        if (attempt > 100) throw InputError(where + "cannot lock the folder (its .hexo.lock keeps changing)");
      }
    }
    const std::string pid = std::to_string(::getpid()) + "\n";
    if (::ftruncate(lock_fd_, 0) != 0 || ::pwrite(lock_fd_, pid.data(), pid.size(), 0) != static_cast<ssize_t>(pid.size()))
      throw InputError(where + "folder is not writable (" + std::strerror(errno) + ")");
    // results of an earlier run are kept unless --force; what a killed run left goes
    std::vector<fs::path> leftovers;
    for (const fs::directory_entry& e : fs::directory_iterator(dir_)) {
      const std::string name = e.path().filename().string();
      if (!overwrite && isResultFile(name)) throw InputError(where + "already holds results (" + name + "); pass --force to replace them");
      if (isLeftover(name)) leftovers.push_back(e.path());
    }
    for (const fs::path& p : leftovers) fs::remove_all(p, ec);
  } catch (...) {
    release();
    throw;
  }
  g_active = 0;
  if (copyPath(g_lock, lock_) && copyPath(g_staging, staging_) && copyPath(g_dir, dir_)) {
    g_created = created_;
    g_active = 1;
  }
}

OutputDir::~OutputDir() { release(); }

std::ostream& OutputDir::open(const std::string& name) {
  if (staged_.empty()) {
    std::error_code ec;
    fs::create_directory(staging_, ec);
    if (ec) throw std::runtime_error(staging_.string() + ": cannot create the staging folder (" + ec.message() + ")");
  }
  discard(name);
  const fs::path p = staging_ / name;
  auto out = std::make_unique<std::ofstream>(p, std::ios::binary | std::ios::trunc);
  if (!*out) throw std::runtime_error(p.string() + ": cannot write");
  staged_.emplace_back(name, std::move(out));
  return *staged_.back().second;
}

void OutputDir::write(const std::string& name, const std::string& content) {
  std::ostream& out = open(name);
  out << content;
  out.flush();
  if (!out) throw std::runtime_error((dir_ / name).string() + ": write failed (disk full?)");
}

void OutputDir::discard(const std::string& name) {
  for (auto it = staged_.begin(); it != staged_.end(); ++it)
    if (it->first == name) {
      it->second->close();
      std::error_code ec;
      fs::remove(staging_ / name, ec);
      staged_.erase(it);
      return;
    }
}

void OutputDir::commit() {
  std::error_code ec;
  for (auto& [name, stream] : staged_) {
    stream->close();
    if (!*stream) throw std::runtime_error((dir_ / name).string() + ": write failed (disk full?)");
  }
  for (const auto& entry : staged_) {
    fs::rename(staging_ / entry.first, dir_ / entry.first, ec);
    if (ec) throw std::runtime_error((dir_ / entry.first).string() + ": cannot move the new file into place (" + ec.message() + ")");
  }
  // the earlier run's results that this one did not write (a verify.csv beside a new hexo id
  // summary, the cycle files of an earlier --cycle each)
  auto written = [&](const std::string& name) {
    return std::any_of(staged_.begin(), staged_.end(), [&](const auto& e) { return e.first == name; });
  };
  std::vector<fs::path> stale;
  for (const fs::directory_entry& e : fs::directory_iterator(dir_)) {
    const std::string name = e.path().filename().string();
    if (isResultFile(name) && !written(name)) stale.push_back(e.path());
  }
  for (const fs::path& p : stale) fs::remove(p, ec);
  fs::remove(staging_, ec);
  committed_ = true;
}

void OutputDir::release() noexcept {
  g_active = 0;
  std::error_code ec;
  if (!committed_) {
    staged_.clear();  // closes the streams
    fs::remove_all(staging_, ec);
  }
  if (lock_fd_ >= 0) {
    ::unlink(lock_.c_str());  // before the lock goes: see the constructor
    ::close(lock_fd_);
    lock_fd_ = -1;
  }
  if (created_ && !committed_) fs::remove(dir_, ec);  // only if empty
}

void OutputDir::cleanUpOnInterrupt() {
  // a signal ignored on entry stays ignored (nohup, a background job's SIGINT)
  for (int sig : {SIGINT, SIGTERM, SIGHUP})
    if (std::signal(sig, removeOutputsOnSignal) == SIG_IGN) std::signal(sig, SIG_IGN);
}

std::string fmt(double x) {
  char buf[32];
  const auto [ptr, ec] = std::to_chars(buf, buf + sizeof buf, x);
  return ec == std::errc() ? std::string(buf, ptr) : std::string("nan");
}

std::string fmtTime(double t) { return std::isfinite(t) ? fmt(std::round(t * 1e9) / 1e9 + 0.0) : fmt(t); }

std::string fmtFixed(double x, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, x);
  return buf;
}

}  // namespace hexo
