// demogen/toml_parse.h (the engine's, not installed with the SDK): toml::parse for every TOML text the
// engine reads (run configs, --set, task files, schemas, plugin configs), without the undefined
// behaviour of toml++ 3.3.0 on non-ASCII text.
//
// toml++ 3.3.0 (Debian 12) asks is_non_ascii_horizontal_whitespace() about code points after
// values, in keys and after a line-ending backslash; for most of U+00A1..U+0499 ("é", "§",
// Cyrillic), U+2C8E..U+3087 and U+FB36..U+FEFE that function reaches __builtin_unreachable()
// (marzer/tomlplusplus#295, fixed upstream by #305). ParseToml() hands toml++ a text in which
// each such code point is replaced by one of the private-use block U+E000..U+EC1B, which
// toml++ classifies without reaching it, and puts the original code points back in every key,
// string and error message of the result. Columns stay right (one code point for one). A text
// that holds both a code point to replace and one of that private-use block is refused (the
// swap could not be undone).
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <toml++/toml.h>

namespace demogen::toml_text {

// the code points toml++ 3.3.0 cannot classify (its table's unlisted children 0, 11 and 63)
inline bool Unclassifiable(char32_t c) {
  if (c <= 0xA0 || c > 0xFEFF || c == 0x3000 || c == 0xFEFF) return false;
  const uint64_t child = (static_cast<uint64_t>(c) - 0xA0) / 0x3FA;
  if ((uint64_t{1} << child) & 0x7FFFFFFFFFFFF75Eull) return false;
  return child != 5 && child != 7;
}

inline constexpr char32_t kStandInFirst = 0xE000;
inline constexpr char32_t kStandInLast = 0xEC1B;

// the stand-in of an unclassifiable code point, and back
inline char32_t StandIn(char32_t c) {
  if (c < 0x49A) return kStandInFirst + (c - 0xA1);                 // 1017 code points
  if (c < 0x3088) return kStandInFirst + 1017 + (c - 0x2C8E);       // 1018
  return kStandInFirst + 1017 + 1018 + (c - 0xFB36);                // 969
}
inline char32_t Original(char32_t s) {
  const char32_t k = s - kStandInFirst;
  if (k < 1017) return 0xA1 + k;
  if (k < 1017 + 1018) return 0x2C8E + (k - 1017);
  return 0xFB36 + (k - 1017 - 1018);
}

// UTF-8 decoding of one code point at text[i]; 0 bytes when it is not well-formed (toml++
// reports those itself)
inline size_t Decode(std::string_view text, size_t i, char32_t* c) {
  const auto b = static_cast<unsigned char>(text[i]);
  size_t n = b < 0x80 ? 1 : (b >> 5) == 0x6 ? 2 : (b >> 4) == 0xE ? 3 : (b >> 3) == 0x1E ? 4 : 0;
  if (n == 0 || i + n > text.size()) return 0;
  char32_t v = n == 1 ? b : n == 2 ? (b & 0x1F) : n == 3 ? (b & 0x0F) : (b & 0x07);
  for (size_t k = 1; k < n; ++k) {
    const auto cont = static_cast<unsigned char>(text[i + k]);
    if ((cont >> 6) != 0x2) return 0;
    v = (v << 6) | (cont & 0x3F);
  }
  *c = v;
  return n;
}

inline void Encode(char32_t c, std::string* out) {
  if (c < 0x80) {
    out->push_back(static_cast<char>(c));
  } else if (c < 0x800) {
    out->push_back(static_cast<char>(0xC0 | (c >> 6)));
    out->push_back(static_cast<char>(0x80 | (c & 0x3F)));
  } else if (c < 0x10000) {
    out->push_back(static_cast<char>(0xE0 | (c >> 12)));
    out->push_back(static_cast<char>(0x80 | ((c >> 6) & 0x3F)));
    out->push_back(static_cast<char>(0x80 | (c & 0x3F)));
  } else {
    out->push_back(static_cast<char>(0xF0 | (c >> 18)));
    out->push_back(static_cast<char>(0x80 | ((c >> 12) & 0x3F)));
    out->push_back(static_cast<char>(0x80 | ((c >> 6) & 0x3F)));
    out->push_back(static_cast<char>(0x80 | (c & 0x3F)));
  }
}

// `text` with every code point mapped by `map` (malformed bytes kept as they are)
template <typename Map>
std::string MapCodePoints(std::string_view text, Map map) {
  std::string out;
  out.reserve(text.size());
  for (size_t i = 0; i < text.size();) {
    char32_t c = 0;
    const size_t n = Decode(text, i, &c);
    if (n == 0) {
      out.push_back(text[i++]);
      continue;
    }
    Encode(map(c), &out);
    i += n;
  }
  return out;
}

inline std::string Restore(std::string_view text) {
  return MapCodePoints(text, [](char32_t c) { return c >= kStandInFirst && c <= kStandInLast ? Original(c) : c; });
}

// puts the original code points back in every key and string under `node`
inline void RestoreNode(toml::node& node) {
  if (auto* s = node.as_string()) {
    s->get() = Restore(s->get());
  } else if (auto* array = node.as_array()) {
    for (auto& element : *array) RestoreNode(element);
  } else if (auto* table = node.as_table()) {
    std::vector<std::pair<std::string, std::string>> renamed;
    for (auto&& [key, value] : *table) {
      RestoreNode(value);
      std::string original = Restore(key.str());
      if (original != key.str()) renamed.emplace_back(std::string(key.str()), std::move(original));
    }
    for (auto& [from, to] : renamed) {
      auto it = table->find(from);
      toml::key restored(std::move(to), it->first.source());
      // moves the node out by its type (its source region goes with it), then re-keys it
      it->second.visit([&](auto& node_of_type) {
        auto moved = std::move(node_of_type);
        table->erase(it);
        table->insert_or_assign(std::move(restored), std::move(moved));
      });
    }
  }
}

}  // namespace demogen::toml_text

namespace demogen {

/// toml::parse(text, source), with the text's unclassifiable code points swapped out for
/// toml++ and back in the result (see above). Same result type and error positions.
inline toml::parse_result ParseToml(std::string_view text, std::string_view source) {
  using namespace toml_text;
  bool needs_swap = false;
  bool has_stand_in = false;
  size_t line = 1, column = 1, stand_in_line = 0, stand_in_column = 0;
  for (size_t i = 0; i < text.size();) {
    char32_t c = 0;
    const size_t n = Decode(text, i, &c);
    if (n == 0) {
      ++i;
      continue;
    }
    if (Unclassifiable(c)) needs_swap = true;
    if (c >= kStandInFirst && c <= kStandInLast && !has_stand_in) {
      has_stand_in = true;
      stand_in_line = line;
      stand_in_column = column;
    }
    if (c == U'\n') {
      ++line;
      column = 1;
    } else {
      ++column;
    }
    i += n;
  }
  if (!needs_swap) return toml::parse(text, source);
  if (has_stand_in) {
    const toml::source_position at{static_cast<toml::source_index>(stand_in_line),
                                   static_cast<toml::source_index>(stand_in_column)};
    return toml::parse_result(toml::parse_error(
        "a private-use character (U+E000..U+EC1B) in a text that also holds characters such as U+00A1..U+0499: "
        "DemoGen cannot read both in one file (a toml++ 3.3.0 defect); remove the private-use character",
        toml::source_region{at, at, std::make_shared<const std::string>(source)}));
  }
  const std::string swapped = MapCodePoints(text, [](char32_t c) { return Unclassifiable(c) ? StandIn(c) : c; });
  toml::parse_result result = toml::parse(swapped, source);
  if (!result) {
    const toml::parse_error& e = result.error();
    const std::string description = Restore(e.description());
    return toml::parse_result(toml::parse_error(description.c_str(), e.source()));
  }
  toml::table table = std::move(result).table();
  RestoreNode(table);
  return toml::parse_result(std::move(table));
}

}  // namespace demogen
