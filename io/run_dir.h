// The run directory (docs/DESIGN.md §3.1 -o rules, §3.2 contents): preparing it, run.json, log.csv, probes.csv.
#pragma once

#include <nlohmann/json.hpp>

#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace vksph::io {

// A -o DIR that cannot be used (exit 2 at the command line, nothing written).
struct RunDirError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Validates DIR without touching anything: DIR may be missing (its nearest existing parent must
// be a writable directory), an empty directory, or an earlier vksph run (holds run.json).
// Throws RunDirError otherwise.
void check_run_dir(const std::string& dir);

// check_run_dir, then: creates a missing DIR, or removes an earlier run's vksph outputs
// (particles/, particles.pvd, log.csv, probes.csv, run.json, checkpoint/, surface*, boundary.vtu)
// and keeps anything else. Throws RunDirError.
void prepare_run_dir(const std::string& dir);

// DIR/run.json, pretty-printed, replaced atomically.
void write_run_json(const std::string& dir, const nlohmann::json& j);
// Parses DIR/run.json; throws std::runtime_error naming the file.
nlohmann::json read_run_json(const std::string& dir);

// The columns of a CSV with a header row (log.csv, probes.csv) by name; cells that are not numbers
// (dt_limit) read as NaN. Empty when the file cannot be read.
std::map<std::string, std::vector<double>> read_csv_columns(const std::string& path);

// A CSV table kept in memory and rewritten atomically, whole, on every append (log.csv,
// probes.csv). Numbers are printed with %.9g; the first column is the simulated time t. Columns
// named in text_columns hold words (log.csv's dt_limit); every other cell is a number.
class CsvLog {
 public:
  // Writes the header row at once.
  CsvLog(std::string path, std::vector<std::string> columns, std::vector<std::string> text_columns = {});

  // Appends one row (as many values as columns; std::invalid_argument otherwise) and rewrites.
  void append(std::vector<double> row);
  // Appends a row of cells as written; numeric columns must hold numbers (std::invalid_argument).
  void append_cells(std::vector<std::string> cells);
  // Appends rows (as append) and rewrites the file once (probes.csv's batches).
  void append_rows(const std::vector<std::vector<double>>& rows);

  const std::string& path() const { return path_; }
  const std::vector<std::string>& columns() const { return columns_; }
  // Numeric values of every row (NaN in text columns).
  const std::vector<std::vector<double>>& rows() const { return rows_; }

  // Resume: reads an existing file, keeps the rows before t (and the row at t when keep_row_at_t),
  // rewrites it. t is compared as the file prints it (%.9g), so a row written at t is the row at t
  // whichever way the printing rounded it. Throws std::runtime_error naming path when the file is
  // missing or malformed.
  static CsvLog resume(const std::string& path, double t, std::vector<std::string> text_columns = {},
                       bool keep_row_at_t = true);

 private:
  CsvLog() = default;
  bool is_text(size_t column) const;
  // Parses a row's cells; returns an error text, or "" when the row is valid.
  std::string parse(const std::vector<std::string>& cells, std::vector<double>* values) const;
  void write() const;

  std::string path_;
  std::vector<std::string> columns_, text_columns_;
  std::vector<std::vector<std::string>> cells_;
  std::vector<std::vector<double>> rows_;
};

}  // namespace vksph::io
