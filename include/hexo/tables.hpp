// The per-sample results of `hexo id` as a table of named numeric columns (units in the names), and
// its CSV form (id.csv). The Python package returns the same columns as NumPy arrays.
#pragma once

#include <hexo/inverse_dynamics.hpp>
#include <hexo/io.hpp>

#include <Eigen/Core>

#include <cstdint>
#include <iosfwd>
#include <string>
#include <vector>

namespace hexo {

/// Which feet are loaded, as a number: 1 right only, 2 left only, 3 both (double support), 0
/// neither (a flight phase). id.csv writes it as `support_code` beside the text `support`.
int supportCode(const SupportState& s);
/// "right", "left", "double" or "none", for the same states.
const char* supportName(const SupportState& s);

/// Rows [first, last] of an inverse dynamics (a gait cycle), every row when not given.
/// `names[c]` names column c of `values` (rows x columns), units in the name; `support` is the
/// text of each row's support phase (the numeric code is the column `support_code`). A foot that
/// carries nothing has force 0 and centre of pressure 0 (`grf_*_cop_x_m`): no empty cells.
struct IdTable {
  std::vector<std::string> names;
  Eigen::MatrixXd values;
  std::vector<std::string> support;
  /// Index of the column `name`, or -1.
  int column(const std::string& name) const;
};
IdTable idTable(const System& sys, const GaitKinematics& kin, const IdResult& r, size_t first = 0, size_t last = SIZE_MAX);

/// The per-sample CSV of `hexo id`: time_s, the text support phase, then idTable's other columns
/// (one header row, units in the column names).
std::string idCsv(const System& sys, const GaitKinematics& kin, const IdResult& r, size_t first = 0, size_t last = SIZE_MAX);
/// The same, streamed: its header row, then one row per sample k (as hexo id writes it, sample by
/// sample, without holding the results of the whole gait). The same columns and values as idTable.
void idCsvHeader(std::ostream& os, const System& sys);
void idCsvRow(std::ostream& os, const GaitKinematics& kin, size_t k, const IdSample& s);

/// Reads an id.csv (hexo id's, or one a user computed or edited with its columns): its numeric
/// columns, the text column `support` left out. Throws InputError naming the file, line and column.
CsvTable readIdCsv(const std::string& path);

}  // namespace hexo
