// demogen/core/text.h: small text helpers for messages people read.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace demogen::core {

/// Levenshtein distance between two strings.
int EditDistance(std::string_view a, std::string_view b);

/// The candidates closest to `word` (at most `max` of them, within a distance that scales
/// with the word's length), best first.
std::vector<std::string> ClosestMatches(std::string_view word, const std::vector<std::string>& candidates,
                                        size_t max = 3);

/// "a, b, c".
std::string Join(const std::vector<std::string>& items, std::string_view separator = ", ");

/// `v` with `digits` decimals: Fixed(0.456, 2) == "0.46".
std::string Fixed(double v, int digits);

/// "; did you mean 'x'?" or "" when nothing is close.
std::string DidYouMean(std::string_view word, const std::vector<std::string>& candidates);

}  // namespace demogen::core
