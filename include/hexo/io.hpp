// File input and output at the edges: CSV tables in, CSV/JSON out written atomically.
#pragma once

#include <cstdint>
#include <filesystem>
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
};
StorageTable readStorage(const std::string& path);
StorageTable parseStorage(const std::string& text, const std::string& source);

/// The whole content of an input file. Only regular files of at most `max_bytes` are read (a
/// device such as /dev/zero, a pipe or a folder is rejected); throws InputError naming the file and `what`.
std::string readInputFile(const std::string& path, const std::string& what, std::uintmax_t max_bytes = 256u << 20);

/// Writes `content` to `path` through a temporary file in the same folder and a rename, so
/// that a reader never sees a half-written file. Throws std::runtime_error on I/O failure.
void writeFileAtomic(const std::filesystem::path& path, const std::string& content);

/// Creates the output folder (and parents). Throws InputError if it cannot be created or
/// written to, or if it already holds hexo results and `overwrite` is false.
void prepareOutputDir(const std::filesystem::path& dir, bool overwrite);

/// Formats a number for CSV output (shortest round-trip form).
std::string fmt(double x);

}  // namespace hexo
