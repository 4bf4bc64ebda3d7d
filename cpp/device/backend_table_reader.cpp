#include "device/backend_table_reader.hpp"

#include <sstream>

#include "common/config_error.hpp"

namespace activeseat {

namespace {
std::string NodeText(const toml::node& n) {
  std::ostringstream os;
  if (n.is_string())
    os << '"' << n.value<std::string>().value_or("") << '"';
  else if (n.is_table())
    os << "{table}";
  else if (n.is_array())
    os << "[array]";
  else
    n.visit([&os](const auto& v) { os << v; });
  return os.str();
}
}  // namespace

BackendTableReader::BackendTableReader(const toml::table& table, std::string_view prefix)
    : table_(table), prefix_(prefix) {}

std::string BackendTableReader::Name(const char* key) const {
  return prefix_.empty() ? std::string(key) : prefix_ + "." + key;
}

void BackendTableReader::CheckKnown(std::initializer_list<const char*> known) const {
  for (const auto& [k, v] : table_) {
    bool ok = false;
    std::string list;
    for (const char* n : known) {
      ok = ok || k.str() == n;
      list += std::string(list.empty() ? "" : ", ") + n;
    }
    if (!ok)
      throw ConfigError(
          prefix_.empty() ? std::string(k.str()) : prefix_ + "." + std::string(k.str()),
          "= " + NodeText(v) + " (unknown key; allowed: " + list + ")");
  }
}

void BackendTableReader::TypeError(const char* key, const char* want) const {
  throw ConfigError(Name(key), "= " + NodeText(*table_.get(key)) + " (must be " + want + ")");
}

void BackendTableReader::Number(const char* key, double* out) const {
  const toml::node* n = table_.get(key);
  if (!n) return;
  if (auto i = n->value_exact<std::int64_t>())
    *out = static_cast<double>(*i);
  else if (auto d = n->value_exact<double>())
    *out = *d;
  else
    TypeError(key, "a number");
}

void BackendTableReader::Integer(const char* key, int* out, long lo, long hi) const {
  const toml::node* n = table_.get(key);
  if (!n) return;
  auto i = n->value_exact<std::int64_t>();
  if (!i) TypeError(key, "an integer");
  if (*i < lo || *i > hi)
    throw ConfigError(Name(key), "= " + std::to_string(*i) + " (must be in [" + std::to_string(lo) +
                                     ", " + std::to_string(hi) + "])");
  *out = static_cast<int>(*i);
}

void BackendTableReader::Bool(const char* key, bool* out) const {
  const toml::node* n = table_.get(key);
  if (!n) return;
  auto b = n->value_exact<bool>();
  if (!b) TypeError(key, "true or false");
  *out = *b;
}

void BackendTableReader::String(const char* key, std::string* out) const {
  const toml::node* n = table_.get(key);
  if (!n) return;
  auto s = n->value_exact<std::string>();
  if (!s) TypeError(key, "a string");
  *out = *s;
}

const toml::table* BackendTableReader::Table(const char* key) const {
  const toml::node* n = table_.get(key);
  if (!n) return nullptr;
  if (!n->is_table()) TypeError(key, "a table");
  return n->as_table();
}

}  // namespace activeseat
