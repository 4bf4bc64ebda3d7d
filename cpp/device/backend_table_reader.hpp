// Typed, strict reading of one backend's TOML table (internal to the backends' .cpp files: it
// includes toml++, a private dependency of activeseat_core, so no public header includes it).
#pragma once

#include <toml++/toml.h>

#include <initializer_list>
#include <string>
#include <string_view>

static_assert(TOML_LIB_MAJOR == 3, "the backend headers forward-declare toml::v3::table");

namespace activeseat {

/// Reads keys of `table`; every error is a ConfigError naming prefix.key and the value. Keys not
/// read are left at the caller's default; CheckKnown rejects keys outside a list.
class BackendTableReader {
 public:
  BackendTableReader(const toml::table& table, std::string_view prefix);

  /// Throws ConfigError("<prefix>.<key>", "unknown key ...") for a key not in `known`.
  void CheckKnown(std::initializer_list<const char*> known) const;
  bool Has(const char* key) const { return table_.contains(key); }
  /// Full name of a key, "<prefix>.<key>".
  std::string Name(const char* key) const;

  /// A number (integer or float) into `out` if present.
  void Number(const char* key, double* out) const;
  /// An integer into `out` if present; must lie in [lo, hi].
  void Integer(const char* key, int* out, long lo, long hi) const;
  void Bool(const char* key, bool* out) const;
  void String(const char* key, std::string* out) const;
  /// The sub-table `key`, or nullptr if absent (ConfigError if not a table).
  const toml::table* Table(const char* key) const;

 private:
  [[noreturn]] void TypeError(const char* key, const char* want) const;
  const toml::table& table_;
  std::string prefix_;
};

}  // namespace activeseat
