// File input and output at the edges: CSV tables in, CSV/JSON out written atomically.
#pragma once

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

namespace hexo {

/// A numeric table with a header row.
struct CsvTable {
  std::string source;
  std::vector<std::string> header;
  std::vector<std::vector<double>> rows;
  /// Index of the column named `name`, or -1.
  int column(const std::string& name) const;
};

/// Reads a comma-separated table (a header row, then numbers; '#' lines are comments).
/// Throws InputError naming the file, the line and the column for empty or non-numeric
/// fields, NaN, or rows of the wrong length.
CsvTable readCsv(const std::string& path);
/// The same, from text; `source` names it in messages.
CsvTable parseCsv(const std::string& text, const std::string& source);

/// Reads an OpenSim motion or storage file (.mot, .sto): header lines up to `endheader` (with
/// `inDegrees=yes|no`), then a row of column names and numbers separated by tabs or spaces.
/// Throws InputError naming the file, the line and the column on bad input.
struct StorageTable : CsvTable {
  bool in_degrees = false;
  bool in_degrees_given = false;  // the header has an inDegrees line (without one, OpenSim's default: radians)
};
StorageTable readStorage(const std::string& path);
StorageTable parseStorage(const std::string& text, const std::string& source);

/// The whole content of an input file. Only regular files of at most `max_bytes` are read (a
/// device such as /dev/zero, a pipe or a folder is rejected); throws InputError naming the file and `what`.
std::string readInputFile(const std::string& path, const std::string& what, std::uintmax_t max_bytes = 256u << 20);

/// Writes `content` to `path` through a temporary file in the same folder and a rename, so
/// that a reader never sees a half-written file. Throws std::runtime_error on I/O failure.
void writeFileAtomic(const std::filesystem::path& path, const std::string& content);

/// A results folder held by one run, so that it ends up holding exactly that run's files
/// (docs/design.md, "Outputs"):
///  - the constructor creates the folder (and parents), locks it (`.hexo.lock`, flock: a second
///    run into the same folder gets InputError "in use by process N"), refuses it if it holds
///    results of an earlier run (id.csv, id_<side>_<n>.csv, summary.json, verify.csv) unless
///    `overwrite`, and removes what an earlier run killed on the way left (staging folders,
///    temporary files);
///  - write() puts a file into a staging folder inside it;
///  - commit() moves the staged files into place (each by a rename) and removes the earlier
///    results that this run did not write;
///  - the destructor releases the lock and, without commit(), removes the staging folder and the
///    folder itself if this run created it.
class OutputDir {
 public:
  OutputDir(const std::filesystem::path& dir, bool overwrite);
  ~OutputDir();
  OutputDir(const OutputDir&) = delete;
  OutputDir& operator=(const OutputDir&) = delete;
  /// Stages `content` as file `name` (no folder part). Throws std::runtime_error on I/O failure.
  void write(const std::string& name, const std::string& content);
  /// Stages file `name` to be written as the run goes (valid until commit() or discard()); its
  /// stream is checked by commit(), which throws std::runtime_error if a write failed.
  std::ostream& open(const std::string& name);
  /// Leaves a staged file out of the results.
  void discard(const std::string& name);
  void commit();
  const std::filesystem::path& path() const { return dir_; }
  /// Whether `name` is a file that hexo writes into a results folder.
  static bool isResultFile(const std::string& name);
  /// On SIGINT, SIGTERM or SIGHUP: the folders of the OutputDir alive then (its lock, an empty
  /// staging folder, the folder if that run created it and it is empty) are removed before the
  /// signal ends the process; a signal ignored on entry (nohup) stays ignored. For a program's
  /// main (a library does not take signals).
  static void cleanUpOnInterrupt();

 private:
  void release() noexcept;
  std::filesystem::path dir_, staging_, lock_;
  int lock_fd_ = -1;
  bool created_ = false, committed_ = false;
  std::vector<std::pair<std::string, std::unique_ptr<std::ofstream>>> staged_;
};

/// Formats a number for CSV output (shortest round-trip form).
std::string fmt(double x);
/// A number with `decimals` decimals, for reading ("0.868", not "0.868028").
std::string fmtFixed(double x, int decimals);
/// A time (s) for a message: rounded to the nanosecond, then as fmt (0.8348600000000002 -> "0.83486").
std::string fmtTime(double t);

}  // namespace hexo
