// Schema validation of configuration tables.
#include "demogen/core/schema.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <set>
#include <sstream>

#include "demogen/core/text.h"
#include "demogen/toml_parse.h"

namespace demogen::core {
namespace {

const std::set<std::string> kTypes = {"bool", "int", "float", "string", "float[]", "int[]", "string[]", "table"};

bool IsNumber(const toml::node& n) { return n.is_integer() || n.is_floating_point(); }

std::string DescribeValue(const toml::node& n) {
  switch (n.type()) {
    case toml::node_type::string: return "a string";
    case toml::node_type::integer: return "an integer";
    case toml::node_type::floating_point: return "a float";
    case toml::node_type::boolean: return "a boolean";
    case toml::node_type::array: return "an array";
    case toml::node_type::table: return "a table";
    default: return "a date/time";
  }
}

std::string Expectation(const std::string& type) {
  if (type == "bool") return "a boolean (true or false)";
  if (type == "int") return "an integer";
  if (type == "float") return "a number";
  if (type == "string") return "a string (in quotes)";
  if (type == "float[]") return "an array of numbers";
  if (type == "int[]") return "an array of integers";
  if (type == "string[]") return "an array of strings";
  return "a table";
}

// True when `n` has the declared type. Integers given for floats are converted in place.
bool CheckType(const std::string& type, toml::node& n) {
  auto elements_are = [&](auto pred) {
    const toml::array* a = n.as_array();
    if (a == nullptr) return false;
    for (const auto& e : *a) {
      if (!pred(e)) return false;
    }
    return true;
  };
  if (type == "bool") return n.is_boolean();
  if (type == "int") return n.is_integer();
  if (type == "float") return IsNumber(n);
  if (type == "string") return n.is_string();
  if (type == "table") return n.is_table();
  if (type == "float[]") return elements_are([](const toml::node& e) { return IsNumber(e); });
  if (type == "int[]") return elements_are([](const toml::node& e) { return e.is_integer(); });
  if (type == "string[]") return elements_are([](const toml::node& e) { return e.is_string(); });
  return false;
}

std::string Text(const toml::node& n) {
  if (auto d = n.value_exact<double>()) {
    // the shortest text that reads back exactly, always with a decimal point
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.15g", *d);
    if (std::strtod(buf, nullptr) != *d) std::snprintf(buf, sizeof buf, "%.17g", *d);
    std::string t = buf;
    if (t.find_first_of(".eEn") == std::string::npos) t += ".0";
    return t;
  }
  std::ostringstream s;
  n.visit([&](const auto& v) { s << v; });
  return s.str();
}

// The numbers in `n` (one, or each element of an array).
std::vector<double> Numbers(const toml::node& n) {
  std::vector<double> out;
  auto add = [&](const toml::node& e) {
    if (auto i = e.value_exact<int64_t>()) out.push_back(static_cast<double>(*i));
    else if (auto d = e.value_exact<double>()) out.push_back(*d);
  };
  if (const toml::array* a = n.as_array()) {
    for (const auto& e : *a) add(e);
  } else {
    add(n);
  }
  return out;
}

}  // namespace

std::string JoinPath(const std::string& prefix, std::string_view key) {
  return prefix.empty() ? std::string(key) : prefix + "." + std::string(key);
}

Expected<Schema> Schema::Parse(std::string_view text, std::string_view source) {
  Schema schema;
  toml::parse_result result = demogen::ParseToml(text, source);
  if (!result) {
    const auto& e = result.error();
    return InvalidArgumentError(std::string(source) + ":" + std::to_string(e.source().begin.line) +
                                ": config schema does not parse: " + std::string(e.description()));
  }
  schema.table_ = std::move(result).table();
  // keys in declaration order: toml::table is sorted, so order by source line
  std::vector<std::pair<uint32_t, std::string>> ordered;
  for (const auto& [key, node] : schema.table_) {
    std::string k(key.str());
    const toml::table* entry = node.as_table();
    if (entry == nullptr) {
      return InvalidArgumentError(std::string(source) + ": config schema entry '" + k + "' is not a table");
    }
    auto type = entry->get_as<std::string>("type");
    if (type == nullptr || kTypes.count(type->get()) == 0) {
      return InvalidArgumentError(std::string(source) + ": config schema entry '" + k +
                                  "' has no known type (one of bool, int, float, string, float[], int[], "
                                  "string[], table)");
    }
    if (const toml::node* def = entry->get("default")) {
      toml::table probe;
      probe.insert_or_assign("v", *def);
      if (!CheckType(type->get(), *probe.get("v"))) {
        return InvalidArgumentError(std::string(source) + ": config schema entry '" + k + "': default " +
                                    Text(*def) + " is not " + Expectation(type->get()));
      }
    }
    ordered.emplace_back(node.source().begin.line, k);
  }
  std::stable_sort(ordered.begin(), ordered.end());
  for (auto& [line, k] : ordered) schema.keys_.push_back(std::move(k));
  return schema;
}

void Schema::Validate(toml::table* table, const std::string& path, const SourceMap& sources,
                      std::vector<std::string>* errors) const {
  auto where = [&](const std::string& p) {
    std::string loc = sources.Get(p);
    return loc.empty() ? std::string() : loc + ": ";
  };
  // every given key must be declared and of its declared type, range and choices
  std::vector<std::pair<uint32_t, std::string>> by_line;
  for (const auto& [key, node] : *table) by_line.emplace_back(key.source().begin.line, std::string(key.str()));
  std::stable_sort(by_line.begin(), by_line.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<std::string> given;
  for (auto& [line, key] : by_line) given.push_back(std::move(key));
  for (const std::string& key : given) {
    std::string p = JoinPath(path, key);
    const toml::table* entry = table_.get_as<toml::table>(key);
    if (entry == nullptr) {
      std::string hint = DidYouMean(key, keys_);
      if (hint.empty()) hint = keys_.empty() ? "; this table takes no keys" : "; known keys: " + Join(keys_);
      errors->push_back(where(p) + p + ": unknown key" + hint);
      continue;
    }
    const std::string type = entry->get_as<std::string>("type")->get();
    toml::node& value = *table->get(key);
    if (!CheckType(type, value)) {
      errors->push_back(where(p) + p + ": expected " + Expectation(type) + ", got " + DescribeValue(value) + " (" +
                        Text(value) + ")");
      continue;
    }
    if (type == "float" && value.is_integer()) {
      double d = static_cast<double>(value.as_integer()->get());
      table->insert_or_assign(key, d);
    } else if (type == "float[]") {
      toml::array floats;
      for (double x : Numbers(value)) floats.push_back(x);
      table->insert_or_assign(key, std::move(floats));
    }
    const toml::node& checked = *table->get(key);
    auto lo = entry->get("min");
    auto hi = entry->get("max");
    for (double x : Numbers(checked)) {
      double min = lo ? Numbers(*lo).at(0) : -INFINITY;
      double max = hi ? Numbers(*hi).at(0) : INFINITY;
      if (!(x >= min && x <= max)) {
        std::ostringstream msg;
        msg << where(p) << p << ": " << Text(checked) << " is out of range; allowed ["
            << (lo ? Text(*lo) : "-inf") << ", " << (hi ? Text(*hi) : "inf") << "]";
        errors->push_back(msg.str());
        break;
      }
    }
    if (const toml::array* choices = entry->get_as<toml::array>("choices")) {
      if (auto s = checked.value<std::string>()) {
        std::vector<std::string> allowed;
        for (const auto& c : *choices) {
          if (auto v = c.value<std::string>()) allowed.push_back(*v);
        }
        if (std::find(allowed.begin(), allowed.end(), *s) == allowed.end()) {
          std::string hint = DidYouMean(*s, allowed);
          errors->push_back(where(p) + p + ": \"" + *s + "\" is not one of " + Join(allowed) + hint);
        }
      }
    }
  }
  // required keys must be present; absent optional keys get their defaults
  for (const std::string& key : keys_) {
    if (table->contains(key)) continue;
    const toml::table* entry = table_.get_as<toml::table>(key);
    if (entry->get("required") && entry->get("required")->value_or(false)) {
      std::string doc = entry->get("doc") ? entry->get("doc")->value_or(std::string()) : std::string();
      std::string p = JoinPath(path, key);
      errors->push_back(where(path) + (path.empty() ? std::string("config") : path) + ": missing required key '" +
                        key + "'" + (doc.empty() ? "" : " (" + doc + ")"));
    } else if (const toml::node* def = entry->get("default")) {
      table->insert_or_assign(key, *def);
    }
  }
}

std::string Schema::Describe() const {
  std::ostringstream out;
  for (const auto& key : keys_) {
    const toml::table& e = *table_.get_as<toml::table>(key);
    out << "  " << key << " (" << e.get_as<std::string>("type")->get() << ")";
    if (e.get("required") && e.get("required")->value_or(false)) out << " required";
    if (const toml::node* d = e.get("default")) out << " = " << Text(*d);
    if (const toml::node* lo = e.get("min")) out << "  min " << Text(*lo);
    if (const toml::node* hi = e.get("max")) out << "  max " << Text(*hi);
    if (const toml::node* c = e.get("choices")) out << "  one of " << Text(*c);
    out << "\n";
    if (auto doc = e.get_as<std::string>("doc"); doc && !doc->get().empty()) out << "      " << doc->get() << "\n";
  }
  return out.str();
}

}  // namespace demogen::core
