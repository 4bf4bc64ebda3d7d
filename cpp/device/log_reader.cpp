#include "device/log_reader.hpp"

#include <hdf5.h>
#include <sys/stat.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <utility>

#include "common/config_error.hpp"
#include "common/io_error.hpp"

namespace activeseat {

namespace {

using nlohmann::json;

// io.py COLUMN_UNITS.
constexpr std::pair<const char*, const char*> kUnits[] = {
    {"time", "s"},
    {"deformation", "m"},
    {"height", "m"},
    {"deformation_rate", "m/s"},
    {"force", "N"},
    {"platform_acceleration", "m/s²"},
    {"platform_velocity", "m/s"},
    {"platform_displacement", "m"},
    {"seat_displacement", "m"},
    {"seat_acceleration", "m/s²"},
    {"driver_acceleration", "m/s²"},
    {"command", "V"},
    {"actuator_force", "N"},
};

std::string Trim(const std::string& s) {
  const std::size_t a = s.find_first_not_of(" \t\r\n");
  if (a == std::string::npos) return "";
  const std::size_t b = s.find_last_not_of(" \t\r\n");
  return s.substr(a, b - a + 1);
}

std::string Join(const std::vector<std::string>& v) {
  std::string s;
  for (const std::string& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

void CheckUnit(const std::string& path, const std::string& column, const std::string& unit) {
  const char* want = LogColumnUnit(column);
  if (want != nullptr && unit != want)
    throw ConfigError(path, "column '" + column + "' has unit '" + unit +
                                "' (the schema's unit is '" + want + "')");
}

// Checks the metadata object and fills the derived fields of `log`.
void FinishMetadata(LogData& log, const json& meta) {
  if (!meta.is_object()) throw ConfigError(log.path, "the metadata is not a JSON object");
  if (meta.contains("format_version") && meta["format_version"] != json(1))
    throw ConfigError(log.path,
                      "format_version = " + meta["format_version"].dump() + " (supported: 1)");
  log.sample_rate_hz = std::nan("");
  if (meta.contains("sample_rate_hz") && meta["sample_rate_hz"].is_number())
    log.sample_rate_hz = meta["sample_rate_hz"].get<double>();
  if (meta.contains("units")) {
    if (!meta["units"].is_object())
      throw ConfigError(log.path, "metadata 'units' is not a JSON object");
    for (const auto& [col, unit] : meta["units"].items())
      if (unit.is_string()) CheckUnit(log.path, col, unit.get<std::string>());
  }
  log.metadata_json = meta.dump();
}

// ---- CSV ------------------------------------------------------------------------------------

std::vector<std::string> SplitCommas(const std::string& line) {
  std::vector<std::string> out;
  std::size_t start = 0;
  for (;;) {
    const std::size_t comma = line.find(',', start);
    out.push_back(Trim(line.substr(start, comma - start)));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return out;
}

LogData ReadCsv(const std::string& path) {
  std::ifstream in(path);
  if (!in) {
    const int err = errno;
    throw IoError(path, "cannot open the log file (" + std::string(strerror(err)) + ")", path, err);
  }
  LogData log;
  log.path = path;
  json meta = json::object();
  std::string line;
  long lineno = 0;
  bool header = false;
  while (std::getline(in, line)) {
    ++lineno;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (!line.empty() && line[0] == '#') {
      if (header) continue;  // pandas' comment="#" skips later comment lines too
      const std::string body = Trim(line.substr(1));
      if (body.empty()) continue;
      const std::size_t eq = body.find('=');
      if (eq == std::string::npos)
        throw ConfigError(
            path, "line " + std::to_string(lineno) + ": metadata line without '=': " + body);
      try {
        meta[Trim(body.substr(0, eq))] = json::parse(body.substr(eq + 1));
      } catch (const json::exception& e) {
        throw ConfigError(path, "line " + std::to_string(lineno) +
                                    ": metadata value is not JSON (" + e.what() + ")");
      }
      continue;
    }
    if (Trim(line).empty()) continue;
    std::vector<std::string> fields = SplitCommas(line);
    if (!header) {
      header = true;
      for (std::string& f : fields) {
        if (f.size() >= 2 && f.front() == '"' && f.back() == '"') f = f.substr(1, f.size() - 2);
        if (f.empty())
          throw ConfigError(path, "line " + std::to_string(lineno) + ": empty column name");
        log.columns.push_back(f);
      }
      log.values.resize(log.columns.size());
      continue;
    }
    if (fields.size() != log.columns.size())
      throw ConfigError(path, "line " + std::to_string(lineno) + ": " +
                                  std::to_string(fields.size()) + " fields (the header has " +
                                  std::to_string(log.columns.size()) + ")");
    for (std::size_t i = 0; i < fields.size(); ++i) {
      double v = std::nan("");
      if (!fields[i].empty()) {
        char* end = nullptr;
        v = std::strtod(fields[i].c_str(), &end);
        if (end == fields[i].c_str() || *end != '\0')
          throw ConfigError(path, "line " + std::to_string(lineno) + ": column '" + log.columns[i] +
                                      "' value '" + fields[i] + "' is not numeric");
      }
      log.values[i].push_back(v);
    }
  }
  if (!header) throw ConfigError(path, "no header row (the file has no columns)");
  FinishMetadata(log, meta);
  return log;
}

// ---- HDF5 -----------------------------------------------------------------------------------

// Closes an HDF5 handle on scope exit.
class H5Handle {
 public:
  H5Handle(hid_t id, herr_t (*close)(hid_t)) : id_(id), close_(close) {}
  ~H5Handle() {
    if (id_ >= 0) close_(id_);
  }
  H5Handle(const H5Handle&) = delete;
  H5Handle& operator=(const H5Handle&) = delete;
  hid_t get() const { return id_; }
  bool ok() const { return id_ >= 0; }

 private:
  hid_t id_;
  herr_t (*close_)(hid_t);
};

// Silences the HDF5 error stack printing while in scope (the reader reports its own errors).
class QuietHdf5 {
 public:
  QuietHdf5() {
    H5Eget_auto2(H5E_DEFAULT, &func_, &data_);
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  }
  ~QuietHdf5() { H5Eset_auto2(H5E_DEFAULT, func_, data_); }

 private:
  H5E_auto2_t func_ = nullptr;
  void* data_ = nullptr;
};

// Reads a string attribute (variable-length, as h5py writes str, or fixed-length).
bool ReadStringAttribute(hid_t obj, const char* name, std::string* out) {
  if (H5Aexists(obj, name) <= 0) return false;
  H5Handle attr(H5Aopen(obj, name, H5P_DEFAULT), H5Aclose);
  if (!attr.ok()) return false;
  H5Handle type(H5Aget_type(attr.get()), H5Tclose);
  if (!type.ok() || H5Tget_class(type.get()) != H5T_STRING) return false;
  H5Handle mem(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_cset(mem.get(), H5Tget_cset(type.get()));
  if (H5Tis_variable_str(type.get()) > 0) {
    H5Tset_size(mem.get(), H5T_VARIABLE);
    char* s = nullptr;
    if (H5Aread(attr.get(), mem.get(), &s) < 0 || s == nullptr) return false;
    *out = s;
    H5free_memory(s);
    return true;
  }
  const std::size_t n = H5Tget_size(type.get());
  std::string buf(n + 1, '\0');
  H5Tset_size(mem.get(), n + 1);
  if (H5Aread(attr.get(), mem.get(), buf.data()) < 0) return false;
  *out = std::string(buf.c_str());
  return true;
}

// Link names of `group` by `index` (H5Lget_name_by_idx exists in HDF5 1.10 and 1.14 alike).
std::vector<std::string> LinkNames(hid_t group, H5_index_t index) {
  std::vector<std::string> names;
  H5G_info_t info{};
  if (H5Gget_info(group, &info) < 0) return names;
  for (hsize_t i = 0; i < info.nlinks; ++i) {
    const ssize_t n =
        H5Lget_name_by_idx(group, ".", index, H5_ITER_INC, i, nullptr, 0, H5P_DEFAULT);
    if (n < 0) return {};
    std::string name(static_cast<std::size_t>(n) + 1, '\0');
    H5Lget_name_by_idx(group, ".", index, H5_ITER_INC, i, name.data(), name.size(), H5P_DEFAULT);
    name.resize(static_cast<std::size_t>(n));
    names.push_back(name);
  }
  return names;
}

LogData ReadHdf5(const std::string& path) {
  QuietHdf5 quiet;
#if H5_VERSION_GE(1, 12, 0)
  const htri_t is_hdf5 = H5Fis_accessible(path.c_str(), H5P_DEFAULT);
#else
  const htri_t is_hdf5 = H5Fis_hdf5(path.c_str());
#endif
  if (is_hdf5 <= 0) throw ConfigError(path, "not an HDF5 file");
  H5Handle file(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
  if (!file.ok()) throw ConfigError(path, "cannot open the HDF5 file");
  LogData log;
  log.path = path;
  std::string text;
  if (!ReadStringAttribute(file.get(), "metadata", &text))
    throw ConfigError(path, "no 'metadata' string attribute at the root");
  json meta;
  try {
    meta = json::parse(text);
  } catch (const json::exception& e) {
    throw ConfigError(path, std::string("the 'metadata' attribute is not JSON (") + e.what() + ")");
  }
  if (H5Lexists(file.get(), "signals", H5P_DEFAULT) <= 0)
    throw ConfigError(path, "no '/signals' group");
  H5Handle group(H5Gopen2(file.get(), "signals", H5P_DEFAULT), H5Gclose);
  if (!group.ok()) throw ConfigError(path, "'/signals' is not a group");
  std::vector<std::string> order;
  if (meta.is_object() && meta.contains("columns") && meta["columns"].is_array()) {
    for (const json& c : meta["columns"]) {
      if (!c.is_string()) throw ConfigError(path, "metadata 'columns' holds a non-string");
      order.push_back(c.get<std::string>());
    }
  } else {
    order = LinkNames(group.get(), H5_INDEX_CRT_ORDER);
    if (order.empty()) order = LinkNames(group.get(), H5_INDEX_NAME);  // no creation-order index
  }
  for (const std::string& name : order) {
    if (H5Lexists(group.get(), name.c_str(), H5P_DEFAULT) <= 0)
      throw ConfigError(path, "metadata lists column '" + name + "' missing in /signals");
    H5Handle ds(H5Dopen2(group.get(), name.c_str(), H5P_DEFAULT), H5Dclose);
    if (!ds.ok()) throw ConfigError(path, "column '" + name + "' is not a dataset");
    H5Handle type(H5Dget_type(ds.get()), H5Tclose);
    const H5T_class_t cls = H5Tget_class(type.get());
    if (cls != H5T_FLOAT && cls != H5T_INTEGER)
      throw ConfigError(path, "column '" + name + "' is not numeric");
    H5Handle space(H5Dget_space(ds.get()), H5Sclose);
    if (H5Sget_simple_extent_ndims(space.get()) != 1)
      throw ConfigError(path, "column '" + name + "' is not a 1-D dataset");
    hsize_t n = 0;
    H5Sget_simple_extent_dims(space.get(), &n, nullptr);
    std::vector<double> v(static_cast<std::size_t>(n));
    if (n > 0 && H5Dread(ds.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()) < 0)
      throw ConfigError(path, "column '" + name + "' cannot be read");
    std::string unit;
    if (ReadStringAttribute(ds.get(), "unit", &unit)) CheckUnit(path, name, unit);
    if (!log.values.empty() && v.size() != log.values.front().size())
      throw ConfigError(path, "column '" + name + "' has " + std::to_string(v.size()) +
                                  " values, column '" + log.columns.front() + "' " +
                                  std::to_string(log.values.front().size()));
    log.columns.push_back(name);
    log.values.push_back(std::move(v));
  }
  FinishMetadata(log, meta);
  return log;
}

std::string LowerSuffix(const std::string& path) {
  const std::size_t slash = path.find_last_of('/');
  const std::size_t dot = path.find_last_of('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
  std::string s = path.substr(dot);
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

}  // namespace

const char* LogColumnUnit(const std::string& column) noexcept {
  for (const auto& [name, unit] : kUnits)
    if (column == name) return unit;
  return nullptr;
}

int LogData::find(const std::string& name) const noexcept {
  for (std::size_t i = 0; i < columns.size(); ++i)
    if (columns[i] == name) return static_cast<int>(i);
  return -1;
}

const std::vector<double>& LogData::column(const std::string& name) const {
  const int i = find(name);
  if (i < 0)
    throw ConfigError(path, "missing column '" + name + "' (columns: " + Join(columns) + ")");
  return values[static_cast<std::size_t>(i)];
}

LogData ReadLog(const std::string& path) {
  struct stat st {};
  if (stat(path.c_str(), &st) != 0 || !S_ISREG(st.st_mode))
    throw ConfigError(path, "log file not found");
  const std::string suffix = LowerSuffix(path);
  if (suffix == ".csv") return ReadCsv(path);
  if (suffix == ".h5" || suffix == ".hdf5") return ReadHdf5(path);
  throw ConfigError(path, "unknown log format '" + suffix + "' (use .csv, .h5 or .hdf5)");
}

}  // namespace activeseat
