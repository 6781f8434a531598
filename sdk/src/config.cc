// Config: a read-only view over a toml++ table.
#include "demogen/config.h"

#include <sstream>

#include "config_impl.h"
#include "demogen/toml_parse.h"

namespace demogen {
inline namespace v1 {
namespace {

const toml::node* Find(const Config::Impl* impl, std::string_view key) {
  if (impl == nullptr) return nullptr;
  return impl->table.at_path(key).node();
}

std::string TypeName(const toml::node& n) {
  switch (n.type()) {
    case toml::node_type::string: return "string";
    case toml::node_type::integer: return "integer";
    case toml::node_type::floating_point: return "float";
    case toml::node_type::boolean: return "boolean";
    case toml::node_type::array: return "array";
    case toml::node_type::table: return "table";
    case toml::node_type::date: return "date";
    case toml::node_type::time: return "time";
    case toml::node_type::date_time: return "date-time";
    default: return "none";
  }
}

Status Missing(std::string_view key) { return NotFoundError("no key '" + std::string(key) + "'"); }
Status WrongType(std::string_view key, const toml::node& n, std::string_view want) {
  return InvalidArgumentError("'" + std::string(key) + "' is " + TypeName(n) + ", expected " +
                              std::string(want));
}

template <typename T, typename Get>
Expected<std::vector<T>> GetArray(const Config::Impl* impl, std::string_view key, std::string_view want,
                                  Get get) {
  const toml::node* n = Find(impl, key);
  if (n == nullptr) return Missing(key);
  const toml::array* a = n->as_array();
  if (a == nullptr) return WrongType(key, *n, want);
  std::vector<T> out;
  out.reserve(a->size());
  for (const toml::node& e : *a) {
    std::optional<T> v = get(e);
    if (!v) {
      return InvalidArgumentError("'" + std::string(key) + "' holds a " + TypeName(e) + ", expected " +
                                  std::string(want));
    }
    out.push_back(*v);
  }
  return out;
}

}  // namespace

Config::Config() : impl_(std::make_shared<const Impl>()) {}
Config::~Config() = default;
Config::Config(const Config&) = default;
Config& Config::operator=(const Config&) = default;
Config::Config(Config&&) noexcept = default;
Config& Config::operator=(Config&&) noexcept = default;
Config::Config(std::shared_ptr<const Impl> impl) : impl_(std::move(impl)) {
  if (!impl_) impl_ = std::make_shared<const Impl>();
}

Expected<Config> Config::Parse(std::string_view toml_text, std::string_view source) {
  toml::parse_result result = demogen::ParseToml(toml_text, source);
  if (!result) {
    const toml::parse_error& e = result.error();
    std::ostringstream msg;
    msg << source << ":" << e.source().begin.line << ":" << e.source().begin.column << ": "
        << e.description();
    return InvalidArgumentError(msg.str());
  }
  return ConfigFromTable(std::move(result).table());
}

bool Config::Has(std::string_view key) const { return Find(impl_.get(), key) != nullptr; }

std::vector<std::string> Config::Keys() const {
  std::vector<std::string> keys;
  for (const auto& [k, v] : impl_->table) keys.emplace_back(k.str());
  return keys;
}

Expected<bool> Config::GetBool(std::string_view key) const {
  const toml::node* n = Find(impl_.get(), key);
  if (n == nullptr) return Missing(key);
  if (auto v = n->value_exact<bool>()) return *v;
  return WrongType(key, *n, "boolean");
}

Expected<int64_t> Config::GetInt(std::string_view key) const {
  const toml::node* n = Find(impl_.get(), key);
  if (n == nullptr) return Missing(key);
  if (auto v = n->value_exact<int64_t>()) return *v;
  return WrongType(key, *n, "integer");
}

Expected<double> Config::GetDouble(std::string_view key) const {
  const toml::node* n = Find(impl_.get(), key);
  if (n == nullptr) return Missing(key);
  if (auto v = n->value_exact<double>()) return *v;
  if (auto v = n->value_exact<int64_t>()) return static_cast<double>(*v);
  return WrongType(key, *n, "float");
}

Expected<std::string> Config::GetString(std::string_view key) const {
  const toml::node* n = Find(impl_.get(), key);
  if (n == nullptr) return Missing(key);
  if (auto v = n->value_exact<std::string>()) return *v;
  return WrongType(key, *n, "string");
}

Expected<std::vector<double>> Config::GetDoubleArray(std::string_view key) const {
  return GetArray<double>(impl_.get(), key, "an array of floats", [](const toml::node& e) -> std::optional<double> {
    if (auto v = e.value_exact<double>()) return *v;
    if (auto v = e.value_exact<int64_t>()) return static_cast<double>(*v);
    return std::nullopt;
  });
}

Expected<std::vector<int64_t>> Config::GetIntArray(std::string_view key) const {
  return GetArray<int64_t>(impl_.get(), key, "an array of integers",
                           [](const toml::node& e) { return e.value_exact<int64_t>(); });
}

Expected<std::vector<std::string>> Config::GetStringArray(std::string_view key) const {
  return GetArray<std::string>(impl_.get(), key, "an array of strings",
                               [](const toml::node& e) { return e.value_exact<std::string>(); });
}

Expected<Config> Config::GetTable(std::string_view key) const {
  const toml::node* n = Find(impl_.get(), key);
  if (n == nullptr) return Missing(key);
  if (const toml::table* t = n->as_table()) return ConfigFromTable(*t);
  return WrongType(key, *n, "table");
}

std::string Config::TypeOf(std::string_view key) const {
  const toml::node* n = Find(impl_.get(), key);
  return n == nullptr ? std::string() : TypeName(*n);
}

std::string Config::ToToml() const {
  std::ostringstream out;
  out << impl_->table;
  return out.str();
}

}  // namespace v1
}  // namespace demogen
