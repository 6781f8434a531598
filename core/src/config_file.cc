// Run configuration files: extends chains, overrides, merging, canonical text and hashing.
#include "demogen/core/config_file.h"

#include <algorithm>
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "demogen/core/text.h"
#include "demogen/toml_parse.h"

namespace demogen::core {
namespace fs = std::filesystem;

std::string SourceMap::Get(std::string_view path) const {
  std::string p(path);
  while (true) {
    auto it = locations_.find(p);
    if (it != locations_.end()) return it->second;
    auto dot = p.rfind('.');
    if (dot == std::string::npos) break;
    p.resize(dot);
  }
  auto root = locations_.find("");
  return root == locations_.end() ? std::string() : root->second;
}

void SourceMap::Record(const toml::table& table, const std::string& prefix, const std::string& file) {
  for (const auto& [key, node] : table) {
    std::string path = prefix.empty() ? std::string(key.str()) : prefix + "." + std::string(key.str());
    // the key's own position (a value's position is after the '=')
    const auto& where = key.source().begin.line > 0 ? key.source().begin : node.source().begin;
    Set(path, file + ":" + std::to_string(where.line) + ":" + std::to_string(where.column));
    if (const toml::table* sub = node.as_table()) Record(*sub, path, file);
  }
}

void MergeInto(toml::table* base, const toml::table& overlay) {
  for (const auto& [key, node] : overlay) {
    toml::table* mine = base->get_as<toml::table>(key.str());
    const toml::table* theirs = node.as_table();
    if (mine != nullptr && theirs != nullptr) {
      MergeInto(mine, *theirs);
    } else {
      base->insert_or_assign(key.str(), node);
    }
  }
}

namespace {

Expected<toml::table> ParseFile(const std::string& path, std::string_view text) {
  toml::parse_result result = demogen::ParseToml(text, path);
  if (!result) {
    const auto& e = result.error();
    return InvalidArgumentError(path + ":" + std::to_string(e.source().begin.line) + ":" +
                                std::to_string(e.source().begin.column) + ": " +
                                std::string(e.description()));
  }
  return std::move(result).table();
}

Expected<std::string> ReadText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return NotFoundError("cannot read config file '" + path + "'");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// Loads `path`, then its bases, merging most-base first; records sources as it goes.
Status LoadChain(const std::string& path, std::string_view text, ConfigDocument* doc,
                 std::set<std::string>* seen) {
  if (!seen->insert(path).second) {
    return InvalidArgumentError("config 'extends' chain has a cycle through '" + path + "'");
  }
  DEMOGEN_ASSIGN_OR_RETURN(toml::table table, ParseFile(path, text));
  doc->chain.push_back(path);
  if (const toml::node* ext = table.get("extends")) {
    auto base = ext->value<std::string>();
    const auto& where = ext->source().begin;
    std::string loc = path + ":" + std::to_string(where.line) + ":" + std::to_string(where.column);
    if (!base) return InvalidArgumentError(loc + ": extends: expected a file name (a string)");
    fs::path base_path = fs::path(*base).is_absolute() ? fs::path(*base)
                                                       : fs::path(path).parent_path() / *base;
    std::error_code ec;
    fs::path canonical = fs::weakly_canonical(base_path, ec);
    std::string base_str = (ec ? base_path : canonical).string();
    auto base_text = ReadText(base_str);
    if (!base_text.ok()) return NotFoundError(loc + ": extends: " + base_text.status().message());
    DEMOGEN_RETURN_IF_ERROR(LoadChain(base_str, *base_text, doc, seen));
    table.erase("extends");
  }
  doc->sources.Record(table, "", path);
  MergeInto(&doc->table, table);
  return OkStatus();
}

}  // namespace

Expected<ConfigDocument> LoadConfigText(std::string_view text, const std::string& name) {
  ConfigDocument doc;
  doc.path = name;
  std::set<std::string> seen;
  DEMOGEN_RETURN_IF_ERROR(LoadChain(name, text, &doc, &seen));
  doc.sources.Set("", name);
  return doc;
}

Expected<ConfigDocument> LoadConfigFile(const std::string& path) {
  std::error_code ec;
  fs::path abs = fs::absolute(path, ec);
  std::string p = (ec ? fs::path(path) : abs.lexically_normal()).string();
  if (!fs::exists(p)) return NotFoundError("config file '" + path + "' does not exist");
  DEMOGEN_ASSIGN_OR_RETURN(std::string text, ReadText(p));
  return LoadConfigText(text, p);
}

Status ApplyOverride(ConfigDocument* doc, std::string_view assignment) {
  return ApplyOverride(doc, assignment, "--set " + std::string(assignment));
}

Status ApplyOverride(ConfigDocument* doc, std::string_view assignment, const std::string& source) {
  auto eq = assignment.find('=');
  if (eq == std::string_view::npos || eq == 0) {
    return InvalidArgumentError("--set '" + std::string(assignment) +
                                "': expected dotted.key=value, e.g. --set simulator.config.width=256");
  }
  std::string key(assignment.substr(0, eq));
  std::string value(assignment.substr(eq + 1));
  // split the dotted key; each part must be a bare TOML key
  std::vector<std::string> parts;
  std::stringstream ks(key);
  for (std::string part; std::getline(ks, part, '.');) {
    if (part.empty()) return InvalidArgumentError("--set '" + std::string(assignment) + "': empty key part");
    parts.push_back(part);
  }
  // the value: a TOML value if it parses as one, else a plain string
  toml::table holder;
  const std::string doc_text = "v = " + value;
  toml::parse_result parsed = demogen::ParseToml(std::string_view(doc_text), std::string_view("--set"));
  if (parsed && parsed.table().get("v") != nullptr) {
    holder.insert_or_assign("v", *parsed.table().get("v"));
  } else {
    holder.insert_or_assign("v", value);
  }
  toml::table* t = &doc->table;
  std::string path;
  for (size_t i = 0; i + 1 < parts.size(); ++i) {
    path = path.empty() ? parts[i] : path + "." + parts[i];
    toml::node* n = t->get(parts[i]);
    if (n == nullptr) {
      t->insert_or_assign(parts[i], toml::table{});
      n = t->get(parts[i]);
    }
    if (!n->is_table()) {
      return InvalidArgumentError("--set '" + std::string(assignment) + "': '" + path +
                                  "' is a value, not a table");
    }
    t = n->as_table();
  }
  t->insert_or_assign(parts.back(), *holder.get("v"));
  doc->sources.Set(key, source);
  doc->overrides.emplace_back(assignment);
  return OkStatus();
}

namespace {

// SHA-256 (FIPS 180-4), small and dependency free.
struct Sha256 {
  std::array<uint32_t, 8> h{0x6a09e667, 0xbb67ae85, 0x3c6ef372, 0xa54ff53a,
                            0x510e527f, 0x9b05688c, 0x1f83d9ab, 0x5be0cd19};
  static uint32_t Rotr(uint32_t x, int n) { return (x >> n) | (x << (32 - n)); }
  void Block(const unsigned char* p) {
    static const uint32_t k[64] = {
        0x428a2f98, 0x71374491, 0xb5c0fbcf, 0xe9b5dba5, 0x3956c25b, 0x59f111f1, 0x923f82a4, 0xab1c5ed5,
        0xd807aa98, 0x12835b01, 0x243185be, 0x550c7dc3, 0x72be5d74, 0x80deb1fe, 0x9bdc06a7, 0xc19bf174,
        0xe49b69c1, 0xefbe4786, 0x0fc19dc6, 0x240ca1cc, 0x2de92c6f, 0x4a7484aa, 0x5cb0a9dc, 0x76f988da,
        0x983e5152, 0xa831c66d, 0xb00327c8, 0xbf597fc7, 0xc6e00bf3, 0xd5a79147, 0x06ca6351, 0x14292967,
        0x27b70a85, 0x2e1b2138, 0x4d2c6dfc, 0x53380d13, 0x650a7354, 0x766a0abb, 0x81c2c92e, 0x92722c85,
        0xa2bfe8a1, 0xa81a664b, 0xc24b8b70, 0xc76c51a3, 0xd192e819, 0xd6990624, 0xf40e3585, 0x106aa070,
        0x19a4c116, 0x1e376c08, 0x2748774c, 0x34b0bcb5, 0x391c0cb3, 0x4ed8aa4a, 0x5b9cca4f, 0x682e6ff3,
        0x748f82ee, 0x78a5636f, 0x84c87814, 0x8cc70208, 0x90befffa, 0xa4506ceb, 0xbef9a3f7, 0xc67178f2};
    uint32_t w[64];
    for (int i = 0; i < 16; ++i) {
      w[i] = (uint32_t(p[4 * i]) << 24) | (uint32_t(p[4 * i + 1]) << 16) | (uint32_t(p[4 * i + 2]) << 8) |
             uint32_t(p[4 * i + 3]);
    }
    for (int i = 16; i < 64; ++i) {
      uint32_t s0 = Rotr(w[i - 15], 7) ^ Rotr(w[i - 15], 18) ^ (w[i - 15] >> 3);
      uint32_t s1 = Rotr(w[i - 2], 17) ^ Rotr(w[i - 2], 19) ^ (w[i - 2] >> 10);
      w[i] = w[i - 16] + s0 + w[i - 7] + s1;
    }
    uint32_t a = h[0], b = h[1], c = h[2], d = h[3], e = h[4], f = h[5], g = h[6], hh = h[7];
    for (int i = 0; i < 64; ++i) {
      uint32_t t1 = hh + (Rotr(e, 6) ^ Rotr(e, 11) ^ Rotr(e, 25)) + ((e & f) ^ (~e & g)) + k[i] + w[i];
      uint32_t t2 = (Rotr(a, 2) ^ Rotr(a, 13) ^ Rotr(a, 22)) + ((a & b) ^ (a & c) ^ (b & c));
      hh = g; g = f; f = e; e = d + t1; d = c; c = b; b = a; a = t1 + t2;
    }
    h[0] += a; h[1] += b; h[2] += c; h[3] += d; h[4] += e; h[5] += f; h[6] += g; h[7] += hh;
  }
};

}  // namespace

std::string CanonicalToml(const toml::table& table) {
  // toml::table keeps its keys sorted, so its text is already canonical
  std::ostringstream out;
  out << table << "\n";
  return out.str();
}

std::string Sha256Hex(std::string_view data) {
  Sha256 s;
  std::string msg(data);
  uint64_t bits = static_cast<uint64_t>(msg.size()) * 8;
  msg.push_back(static_cast<char>(0x80));
  while (msg.size() % 64 != 56) msg.push_back('\0');
  for (int i = 7; i >= 0; --i) msg.push_back(static_cast<char>((bits >> (8 * i)) & 0xff));
  for (size_t i = 0; i < msg.size(); i += 64) s.Block(reinterpret_cast<const unsigned char*>(msg.data() + i));
  char hex[65];
  for (int i = 0; i < 8; ++i) std::snprintf(hex + 8 * i, 9, "%08x", s.h[i]);
  return std::string(hex, 64);
}

}  // namespace demogen::core
