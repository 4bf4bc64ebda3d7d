// Reads a rig log (the CSV and HDF5 layouts of python/activeseat/io.py) into columns of doubles.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace activeseat {

/// One rig log as read from a file: the metadata JSON text, the column names in file order and
/// one vector of values per column (all of the same length; float32 datasets are widened to
/// double; empty CSV fields are NaN).
struct LogData {
  std::string path;                         ///< the file the log came from
  std::string metadata_json;                ///< the metadata as one JSON object text ("{}" if none)
  std::vector<std::string> columns;         ///< column names, in file order
  std::vector<std::vector<double>> values;  ///< values[i] belongs to columns[i]
  double sample_rate_hz = 0.0;              ///< metadata "sample_rate_hz" (NaN if absent)

  std::size_t rows() const noexcept { return values.empty() ? 0 : values.front().size(); }
  /// Index of column `name`, or -1.
  int find(const std::string& name) const noexcept;
  /// The values of column `name`; throws ConfigError(path, "missing column 'name' ...") listing
  /// the columns the file has.
  const std::vector<double>& column(const std::string& name) const;
};

/// The SI unit io.py fixes for a known column ("s", "m", ...), or nullptr for other columns.
const char* LogColumnUnit(const std::string& column) noexcept;

/// Reads `path` by its suffix: ".csv" (io.py CSV layout: `# key = <JSON value>` comment lines,
/// a header row, comma-separated rows) or ".h5"/".hdf5" (root attribute `metadata` with the JSON
/// text, one 1-D numeric dataset per column in the group `/signals`, in the order of the metadata
/// key "columns" when present, each with an optional `unit` attribute). Checks: the file exists
/// and parses, the metadata is a JSON object with format_version 1 (if given), every column is
/// numeric, all columns have the same length, and a known column's unit (metadata "units" or the
/// dataset's `unit` attribute) is io.py's. Any problem throws ConfigError whose field is the file
/// path and whose message names the column or line. Not RT-safe (reads and allocates).
LogData ReadLog(const std::string& path);

}  // namespace activeseat
