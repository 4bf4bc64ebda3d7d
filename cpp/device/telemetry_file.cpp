#include "device/telemetry_file.hpp"

#include <fcntl.h>
#include <hdf5.h>
#include <sys/stat.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>

#include "common/config_error.hpp"
#include "common/io_error.hpp"

namespace activeseat {
namespace {

// An IoError for the failed call that set errno: "path <where><strerror>)".
IoError IoErrorFromErrno(const std::string& where, const std::string& path) {
  const int err = errno;
  return IoError("path", where + std::strerror(err) + ")", path, err);
}

using json = nlohmann::json;

double D(std::uint64_t v) { return static_cast<double>(v); }
double D(std::int64_t v) { return static_cast<double>(v); }

constexpr hsize_t kChunkRows = 1024;

std::string Dump(const json& j) { return j.dump(-1, ' ', false, json::error_handler_t::replace); }

std::string DirOf(const std::string& path) {
  const auto slash = path.rfind('/');
  if (slash == std::string::npos) return ".";
  return slash == 0 ? "/" : path.substr(0, slash);
}

}  // namespace

const std::vector<TelemetryColumn>& TelemetryColumns() {
  using R = LogRecord;
  static const std::vector<TelemetryColumn> cols = {
      {"time", "s", [](const R& r, double T) { return D(r.cycle + r.missed_total) * T; }},
      {"deformation", "m", [](const R& r, double) { return r.sample.stroke_m(); }},
      {"platform_displacement", "m",
       [](const R& r, double) { return r.sample.platform_displacement_m; }},
      {"seat_displacement", "m", [](const R& r, double) { return r.sample.seat_displacement_m; }},
      {"seat_acceleration", "m/s²",
       [](const R& r, double) { return r.sample.seat_acceleration_m_per_s2; }},
      {"driver_acceleration", "m/s²",
       [](const R& r, double) { return r.sample.driver_acceleration_m_per_s2; }},
      {"command", "V", [](const R& r, double) { return r.command.command_V; }},
      {"cycle", "1", [](const R& r, double) { return D(r.cycle); }},
      {"sequence", "1", [](const R& r, double) { return D(std::uint64_t{r.sample.seq}); }},
      {"t_scheduled_ns", "ns", [](const R& r, double) { return D(r.t_scheduled_ns); }},
      {"t_wake_ns", "ns", [](const R& r, double) { return D(r.t_wake_ns); }},
      {"t_host_ns", "ns", [](const R& r, double) { return D(r.sample.t_host_ns); }},
      {"t_device_ns", "ns", [](const R& r, double) { return D(r.sample.t_device_ns); }},
      {"latency_ns", "ns", [](const R& r, double) { return D(r.latency_ns); }},
      {"exec_ns", "ns", [](const R& r, double) { return D(r.prev_exec_ns); }},
      {"missed_cycles", "1",
       [](const R& r, double) { return static_cast<double>(r.missed_cycles); }},
      {"read_status", "1",
       [](const R& r, double) { return static_cast<double>(static_cast<int>(r.read_status)); }},
      {"write_status", "1",
       [](const R& r, double) { return static_cast<double>(static_cast<int>(r.write_status)); }},
      {"sample_status", "1", [](const R& r, double) { return D(std::uint64_t{r.sample.status}); }},
      {"last_command_seq", "1",
       [](const R& r, double) { return D(std::uint64_t{r.sample.last_command_seq}); }},
      {"drive_enable", "1", [](const R& r, double) { return r.command.drive_enable ? 1.0 : 0.0; }},
      {"dac_counts", "1",
       [](const R& r, double) { return static_cast<double>(r.command.dac_counts); }},
      {"supervisor_state", "1",
       [](const R& r, double) { return static_cast<double>(static_cast<int>(r.state)); }},
      {"faults", "1", [](const R& r, double) { return D(std::uint64_t{r.faults}); }},
      {"latched_faults", "1",
       [](const R& r, double) { return D(std::uint64_t{r.latched_faults}); }},
      {"ramp_gain", "1", [](const R& r, double) { return r.ramp_gain; }},
      {"controller_command", "V", [](const R& r, double) { return r.controller_command_V; }},
      {"controller_status", "1",
       [](const R& r, double) {
         return static_cast<double>(static_cast<int>(r.controller_status));
       }},
      {"rho", "1", [](const R& r, double) { return r.controller_rho; }},
      {"controller_deformation_rate", "m/s",
       [](const R& r, double) { return r.controller_signals.deformation_rate_m_per_s; }},
      {"controller_acceleration", "m/s²",
       [](const R& r, double) { return r.controller_signals.acceleration_m_per_s2; }},
      {"controller_x3", "m/s²",
       [](const R& r, double) { return r.controller_signals.x3_m_per_s2; }},
      {"controller_x4", "m", [](const R& r, double) { return r.controller_signals.x4_m; }},
      {"controller_command_unsaturated", "V",
       [](const R& r, double) { return r.controller_signals.command_unsaturated_V; }},
      {"controller_enable_gain", "1",
       [](const R& r, double) { return r.controller_signals.enable_gain; }},
  };
  return cols;
}

// ---- The common part: buffering, the free-space check, the reserve, failure handling ----------

TelemetryFile::TelemetryFile(std::string path, double period_s, const TelemetryFileOptions& o)
    : path_(std::move(path)), final_path_(path_), period_s_(period_s), options_(o) {
  buffers_.resize(TelemetryColumns().size());
  reserve_path_ = path_ + ".reserve";
}

TelemetryFile::~TelemetryFile() { ReleaseReserve(); }

void TelemetryFile::Append(const LogRecord& r) {
  if (failed_) return;
  const auto& cols = TelemetryColumns();
  for (std::size_t c = 0; c < cols.size(); ++c) buffers_[c].push_back(cols[c].value(r, period_s_));
  ++buffered_;
}

bool TelemetryFile::CreateReserve(std::string* why) {
  if (options_.reserve_bytes == 0) return true;
  const int fd =
      ::open(reserve_path_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC | O_NOFOLLOW, 0600);
  if (fd < 0) {
    *why = "creating the space reserve " + reserve_path_ + ": " + std::strerror(errno);
    return false;
  }
  const int rc = ::posix_fallocate(fd, 0, static_cast<off_t>(options_.reserve_bytes));
  ::close(fd);
  if (rc != 0) {
    ::unlink(reserve_path_.c_str());
    *why = "low disk space: cannot reserve " + std::to_string(options_.reserve_bytes) +
           " bytes next to " + path_ + " (" + std::strerror(rc) + ")";
    return false;
  }
  reserve_held_ = true;
  return true;
}

void TelemetryFile::ReleaseReserve() {
  if (reserve_held_) ::unlink(reserve_path_.c_str());
  reserve_held_ = false;
}

bool TelemetryFile::EnoughSpace(std::uint64_t need, std::string* why) const {
  struct statvfs vfs {};
  if (::statvfs(DirOf(path_).c_str(), &vfs) != 0) return true;  // unknown: try the write
  const std::uint64_t avail =
      static_cast<std::uint64_t>(vfs.f_bavail) * static_cast<std::uint64_t>(vfs.f_frsize);
  const std::uint64_t margin = reserve_held_ ? 0 : options_.reserve_bytes;
  if (avail >= need + margin) return true;
  *why = "low disk space: " + std::to_string(avail) + " bytes free in " + DirOf(path_) +
         ", the next flush needs about " + std::to_string(need + margin);
  return false;
}

void TelemetryFile::SetFailed(const std::string& why) {
  if (failed_) return;
  failed_ = true;
  error_ = why;
}

void TelemetryFile::Fail(const std::string& why, const json& meta_in) {
  if (failed_) return;
  SetFailed(why);
  Rollback();
  ReleaseReserve();  // the space for the metadata below
  json meta = meta_in;
  meta["records"] = durable_;
  meta["complete"] = false;
  meta["write_error"] = error_;
  std::string ignored;
  if (WriteMeta(meta, &ignored)) Sync(&ignored);
  for (auto& b : buffers_) b.clear();
  buffered_ = 0;
}

bool TelemetryFile::Flush(json meta) {
  if (failed_) return false;
  meta["records"] = durable_ + buffered_;
  if (!meta.contains("complete")) meta["complete"] = false;
  const std::string text = Dump(meta);
  std::string why;
  if (!EnoughSpace(BytesNeeded(buffered_, text.size()), &why) || !WriteRows(&why) ||
      !WriteMeta(meta, &why) || !Sync(&why)) {
    json m = meta;
    m.erase("complete");
    Fail(why, m);
    return false;
  }
  durable_ += buffered_;
  buffered_ = 0;
  for (auto& b : buffers_) b.clear();
  Commit();
  return true;
}

bool TelemetryFile::Close(json meta) {
  std::string why;
  bool ok = !failed_;
  if (ok) {
    json m = meta;
    m["complete"] = false;
    ok = Flush(m);
  }
  if (ok) {
    // The final metadata: written in the space of the reserve, so it fits even on a disk that
    // another process filled meanwhile.
    ReleaseReserve();
    meta["records"] = durable_;
    meta["complete"] = true;
    if (!WriteMeta(meta, &why) || !Sync(&why)) {
      SetFailed(why);
      ok = false;
    }
  } else if (failed_) {
    // Fail() wrote the metadata of the failure; the events since then are written once more.
    meta["records"] = durable_;
    meta["complete"] = false;
    meta["write_error"] = error_;
    std::string ignored;
    if (WriteMeta(meta, &ignored)) Sync(&ignored);
  }
  ReleaseReserve();
  if (!Finish(ok, &why)) {
    if (failed_)
      error_ += "; then " + why;
    else
      SetFailed(why);
    ok = false;
  }
  return ok;
}

// ---- HDF5 -------------------------------------------------------------------------------------

namespace {

// Writes (or replaces) a scalar UTF-8 string attribute; false on any failure. A replacement is
// written under a temporary name first and renamed over the old one only once it is complete,
// so a failure leaves the old attribute in place.
bool WriteStringAttribute(hid_t obj, const char* name, const std::string& value) {
  const bool replace = H5Aexists(obj, name) > 0;
  const std::string tmp = std::string(name) + ".new";
  if (H5Aexists(obj, tmp.c_str()) > 0) H5Adelete(obj, tmp.c_str());
  const char* target = replace ? tmp.c_str() : name;
  const hid_t type = H5Tcopy(H5T_C_S1);
  bool ok = type >= 0 && H5Tset_size(type, std::max<std::size_t>(1, value.size())) >= 0 &&
            H5Tset_cset(type, H5T_CSET_UTF8) >= 0;
  const hid_t space = H5Screate(H5S_SCALAR);
  const hid_t attr =
      ok && space >= 0 ? H5Acreate2(obj, target, type, space, H5P_DEFAULT, H5P_DEFAULT) : -1;
  ok = attr >= 0 && H5Awrite(attr, type, value.c_str()) >= 0;
  if (attr >= 0) ok = H5Aclose(attr) >= 0 && ok;
  if (space >= 0) H5Sclose(space);
  if (type >= 0) H5Tclose(type);
  if (!ok) {
    if (replace && H5Aexists(obj, tmp.c_str()) > 0) H5Adelete(obj, tmp.c_str());
    return false;
  }
  if (replace) ok = H5Adelete(obj, name) >= 0 && H5Arename(obj, tmp.c_str(), name) >= 0;
  return ok;
}

class Hdf5File final : public TelemetryFile {
 public:
  Hdf5File(const std::string& path, double period_s, const TelemetryFileOptions& o)
      : TelemetryFile(path, period_s, o) {}
  ~Hdf5File() override {
    std::string ignored;
    Finish(false, &ignored);
  }

  void Open(const json& meta) {
    const std::string where = "= \"" + path_ + "\" (";
    std::string why;
    if (!CreateReserve(&why)) throw IoError("path", where + why + ")", path_, 0);
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    // File format of HDF5 1.8 (readable by every h5py 3.x): attributes larger than 64 KiB go
    // to dense storage, so the metadata (config, controller file, events) has no size cap.
    const hid_t fapl = H5Pcreate(H5P_FILE_ACCESS);
    H5Pset_libver_bounds(fapl, H5F_LIBVER_V18, H5F_LIBVER_V18);
    file_ = H5Fcreate(path_.c_str(), H5F_ACC_EXCL, H5P_DEFAULT, fapl);  // never overwrites
    H5Pclose(fapl);
    if (file_ < 0) throw IoError("path", where + "cannot create the HDF5 file)", path_, 0);
    created_ = true;
    void* handle = nullptr;
    if (H5Fget_vfd_handle(file_, H5P_DEFAULT, &handle) >= 0 && handle) {
      const int fd = *static_cast<int*>(handle);
      ::fchmod(fd, options_.mode);
      if (options_.group != static_cast<gid_t>(-1) &&
          ::fchown(fd, static_cast<uid_t>(-1), options_.group) != 0)
        throw IoErrorFromErrno(where + "cannot set the group: ", path_);
    }
    group_ = H5Gcreate2(file_, "signals", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    if (group_ < 0) throw IoError("path", where + "cannot create /signals)", path_, 0);
    const hsize_t dims[1] = {0}, maxdims[1] = {H5S_UNLIMITED}, chunk[1] = {kChunkRows};
    for (const auto& c : TelemetryColumns()) {
      const hid_t space = H5Screate_simple(1, dims, maxdims);
      const hid_t dcpl = H5Pcreate(H5P_DATASET_CREATE);
      H5Pset_chunk(dcpl, 1, chunk);
      const hid_t ds =
          H5Dcreate2(group_, c.name, H5T_IEEE_F64LE, space, H5P_DEFAULT, dcpl, H5P_DEFAULT);
      H5Pclose(dcpl);
      H5Sclose(space);
      if (ds < 0) throw IoError("path", where + "cannot create /signals/" + c.name + ")", path_, 0);
      datasets_.push_back(ds);
      if (!WriteStringAttribute(ds, "unit", c.unit))
        throw IoError("path", where + "cannot write /signals/" + c.name + " unit)", path_, 0);
    }
    if (!WriteMeta(meta, &why) || !Sync(&why))
      throw IoError("path", where + "cannot write the metadata)", path_, 0);
  }
  /// A file that could not be set up completely is removed (nothing half-made stays).
  void Discard() {
    std::string ignored;
    Finish(false, &ignored);
    if (created_) ::unlink(path_.c_str());
    ReleaseReserve();
  }

 protected:
  bool WriteRows(std::string* why) override {
    if (buffered_ == 0) return true;
    for (std::size_t c = 0; c < datasets_.size(); ++c) {
      const hsize_t size[1] = {static_cast<hsize_t>(durable_ + buffered_)};
      bool ok = H5Dset_extent(datasets_[c], size) >= 0;
      const hid_t fspace = ok ? H5Dget_space(datasets_[c]) : -1;
      const hsize_t start[1] = {static_cast<hsize_t>(durable_)};
      const hsize_t count[1] = {static_cast<hsize_t>(buffered_)};
      ok = ok && fspace >= 0 &&
           H5Sselect_hyperslab(fspace, H5S_SELECT_SET, start, nullptr, count, nullptr) >= 0;
      const hid_t mspace = H5Screate_simple(1, count, nullptr);
      ok = ok && H5Dwrite(datasets_[c], H5T_NATIVE_DOUBLE, mspace, fspace, H5P_DEFAULT,
                          buffers_[c].data()) >= 0;
      H5Sclose(mspace);
      if (fspace >= 0) H5Sclose(fspace);
      if (!ok) {
        *why = "writing rows to " + path_;
        return false;
      }
    }
    return true;
  }
  bool WriteMeta(const json& meta, std::string* why) override {
    if (file_ < 0) return false;
    if (WriteStringAttribute(file_, "metadata", Dump(meta))) return true;
    *why = "writing the metadata of " + path_;
    return false;
  }
  bool Sync(std::string* why) override {
    if (file_ >= 0 && H5Fflush(file_, H5F_SCOPE_GLOBAL) >= 0) return true;
    *why = "flushing " + path_;
    return false;
  }
  std::uint64_t BytesNeeded(std::uint64_t rows, std::uint64_t meta_bytes) const override {
    const std::uint64_t cols = datasets_.size();
    const std::uint64_t chunks_before = (durable_ + kChunkRows - 1) / kChunkRows;
    const std::uint64_t chunks_after = (durable_ + rows + kChunkRows - 1) / kChunkRows;
    return (chunks_after - chunks_before) * kChunkRows * 8 * cols + 2 * meta_bytes + 64 * 1024;
  }
  bool Finish(bool /*ok*/, std::string* why) override {
    if (file_ < 0) return true;
    bool closed = true;
    for (hid_t& d : datasets_)
      if (d >= 0) {
        closed = H5Dclose(d) >= 0 && closed;
        d = -1;
      }
    if (group_ >= 0) closed = H5Gclose(group_) >= 0 && closed;
    group_ = -1;
    haddr_t eoa = 0;
    const bool have_eoa = H5Fget_eoa(file_, &eoa) >= 0;
    closed = H5Fclose(file_) >= 0 && closed;
    file_ = -1;
    // After a failed write the file may end before the address its superblock records as the
    // end (HDF5 then refuses it: "truncated file"); a sparse extension needs no disk space.
    struct stat sb {};
    if (have_eoa && ::stat(path_.c_str(), &sb) == 0 && static_cast<haddr_t>(sb.st_size) < eoa)
      closed = ::truncate(path_.c_str(), static_cast<off_t>(eoa)) == 0 && closed;
    if (!closed) *why = "closing " + path_;
    return closed;
  }

 private:
  hid_t file_ = -1;
  hid_t group_ = -1;
  std::vector<hid_t> datasets_;
  bool created_ = false;
};

// ---- CSV --------------------------------------------------------------------------------------

// The metadata keys a CSV file rewrites in place, with the width reserved for each value.
struct PaddedKey {
  const char* key;
  std::size_t width;
};
constexpr PaddedKey kPaddedKeys[] = {
    {"records", 24},      {"log_overflows", 24},  {"complete", 8},       {"end_utc", 32},
    {"rows_dropped", 24}, {"events_dropped", 24}, {"write_error", 2048}, {"events", 96 * 1024},
};

// The JSON text of `value`, shortened to fit in `width` bytes: a string is cut (and marked),
// an array loses its last entries (the first ones stay), anything else becomes null.
std::string FitJson(const json& value, std::size_t width) {
  std::string s = Dump(value);
  if (s.size() <= width) return s;
  if (value.is_string()) {
    std::string v = value.get<std::string>();
    while (!v.empty() && Dump(v + "...").size() > width) v.resize(v.size() * 3 / 4);
    return Dump(v + "...");
  }
  if (value.is_array()) {
    json a = value;
    while (!a.empty() && Dump(a).size() > width) a.erase(a.size() - 1);
    return Dump(a);
  }
  return "null";
}

class CsvFile final : public TelemetryFile {
 public:
  CsvFile(const std::string& path, double period_s, const TelemetryFileOptions& o)
      : TelemetryFile(path, period_s, o), part_(path + ".part") {
    final_path_ = part_;
  }
  ~CsvFile() override {
    if (fd_ >= 0) ::close(fd_);
  }

  void Open(const json& meta) {
    const std::string where = "= \"" + path_ + "\" (";
    std::string why;
    if (!CreateReserve(&why)) throw IoError("path", where + why + ")", path_, 0);
    fd_ =
        ::open(part_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC | O_NOFOLLOW, options_.mode);
    if (fd_ < 0) throw IoErrorFromErrno(where + "cannot create " + part_ + ": ", path_);
    created_ = true;
    ::fchmod(fd_, options_.mode);
    if (options_.group != static_cast<gid_t>(-1) &&
        ::fchown(fd_, static_cast<uid_t>(-1), options_.group) != 0)
      throw IoErrorFromErrno(where + "cannot set the group: ", path_);
    // The fixed lines first, then the padded ones, then the header row.
    std::string head;
    for (auto it = meta.begin(); it != meta.end(); ++it) {
      bool padded = false;
      for (const auto& p : kPaddedKeys) padded = padded || it.key() == p.key;
      if (!padded) head += "# " + it.key() + " = " + Dump(it.value()) + "\n";
    }
    for (const auto& p : kPaddedKeys) {
      head += std::string("# ") + p.key + " = ";
      offsets_.push_back(head.size());
      head += std::string(p.width, ' ') + "\n";
    }
    const auto& cols = TelemetryColumns();
    for (std::size_t c = 0; c < cols.size(); ++c)
      head += std::string(cols[c].name) + (c + 1 < cols.size() ? "," : "\n");
    if (!PWriteAll(head, 0, &why) || !WriteMeta(meta, &why))
      throw IoError("path", where + why + ")", path_, 0);
    end_ = committed_end_ = head.size();
  }
  void Discard() {
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
    if (created_) ::unlink(part_.c_str());
    ReleaseReserve();
  }

 protected:
  bool WriteRows(std::string* why) override {
    if (buffered_ == 0) return true;
    std::string text;
    text.reserve(buffered_ * buffers_.size() * 24);
    char buf[64];
    for (std::uint64_t i = 0; i < buffered_; ++i)
      for (std::size_t c = 0; c < buffers_.size(); ++c) {
        std::snprintf(buf, sizeof buf, c + 1 < buffers_.size() ? "%.17g," : "%.17g\n",
                      buffers_[c][i]);
        text += buf;
      }
    if (!PWriteAll(text, end_, why)) return false;
    end_ += text.size();
    return true;
  }
  bool WriteMeta(const json& meta, std::string* why) override {
    for (std::size_t i = 0; i < std::size(kPaddedKeys); ++i) {
      const PaddedKey& p = kPaddedKeys[i];
      std::string v = meta.contains(p.key) ? FitJson(meta[p.key], p.width) : "null";
      v.resize(p.width, ' ');
      if (!PWriteAll(v, offsets_[i], why)) return false;
    }
    return true;
  }
  bool Sync(std::string* /*why*/) override { return true; }  // the page cache survives SIGKILL
  void Rollback() override {
    if (fd_ >= 0 && ::ftruncate(fd_, static_cast<off_t>(committed_end_)) == 0)
      end_ = committed_end_;
  }
  void Commit() override { committed_end_ = end_; }
  std::uint64_t BytesNeeded(std::uint64_t rows, std::uint64_t /*meta_bytes*/) const override {
    return rows * buffers_.size() * 24 + 64 * 1024;
  }
  bool Finish(bool /*ok*/, std::string* why) override {
    if (fd_ < 0) return true;
    const bool synced = ::fsync(fd_) == 0;
    const int err = errno;
    const bool closed = ::close(fd_) == 0 && synced;
    fd_ = -1;
    if (!closed) {
      *why = "writing " + part_ + ": " + std::strerror(err) + " (the rows are in " + part_ + ")";
      return false;
    }
    // link, not rename: a file that appeared at the path meanwhile is never replaced; it gets
    // the next free name instead.
    const std::string stem = path_.substr(0, path_.size() - 4);  // without ".csv"
    for (int n = 0; n < 1000; ++n) {
      const std::string target = n == 0 ? path_ : stem + "-" + std::to_string(n) + ".csv";
      if (::link(part_.c_str(), target.c_str()) == 0) {
        ::unlink(part_.c_str());
        final_path_ = target;
        return true;
      }
      if (errno != EEXIST) {
        *why = "moving " + part_ + " to " + target + ": " + std::strerror(errno) +
               " (the rows are in " + part_ + ")";
        return false;
      }
    }
    *why = "no free name for " + path_ + " (the rows are in " + part_ + ")";
    return false;
  }

 private:
  bool PWriteAll(const std::string& s, std::uint64_t at, std::string* why) {
    std::size_t done = 0;
    while (done < s.size()) {
      const ssize_t n =
          ::pwrite(fd_, s.data() + done, s.size() - done, static_cast<off_t>(at + done));
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) {
        *why = "writing " + part_ + ": " + std::strerror(n < 0 ? errno : ENOSPC);
        return false;
      }
      done += static_cast<std::size_t>(n);
    }
    return true;
  }

  std::string part_;
  int fd_ = -1;
  bool created_ = false;
  std::vector<std::size_t> offsets_;
  std::uint64_t end_ = 0;
  std::uint64_t committed_end_ = 0;
};

}  // namespace

namespace {

// `f` opened with `meta`; if opening fails, what it created is removed and the error goes on.
template <class F>
std::unique_ptr<TelemetryFile> OpenOrDiscard(std::unique_ptr<F> f, const json& meta) {
  try {
    f->Open(meta);
  } catch (...) {
    f->Discard();
    throw;
  }
  return f;
}

}  // namespace

std::unique_ptr<TelemetryFile> TelemetryFile::Create(const std::string& path, LogFormat format,
                                                     const json& meta, double period_s,
                                                     const TelemetryFileOptions& options) {
  struct stat sb {};
  if (::lstat(path.c_str(), &sb) == 0)
    throw IoError("path", "= \"" + path + "\" (exists; logs are never overwritten)", path, EEXIST);
  if (format == LogFormat::kHdf5)
    return OpenOrDiscard(std::unique_ptr<Hdf5File>(new Hdf5File(path, period_s, options)), meta);
  if (path.size() < 4 || path.compare(path.size() - 4, 4, ".csv") != 0)
    throw ConfigError("path", "= \"" + path + "\" (a CSV log's name ends in .csv)");
  if (::lstat((path + ".part").c_str(), &sb) == 0)
    throw IoError("path", "= \"" + path + "\" (" + path + ".part exists)", path, EEXIST);
  return OpenOrDiscard(std::unique_ptr<CsvFile>(new CsvFile(path, period_s, options)), meta);
}

}  // namespace activeseat
