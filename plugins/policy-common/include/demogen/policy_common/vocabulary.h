// policy-common: instructions as words, and the vocabulary an instruction encoder embeds.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace demogen::policy_common {

/// The lower-case words of a sentence: runs of letters and digits, everything else separates.
std::vector<std::string> Tokenize(const std::string& sentence);

/// Words to embedding rows. Row 0 is <unk>, which every word not seen in training maps to
/// (encoders leave it out: a mean skips it, a token sequence masks it). Copyable.
class Vocabulary {
 public:
  static constexpr const char* kUnknown = "<unk>";

  Vocabulary() : words_{kUnknown} { index_[kUnknown] = 0; }

  /// Every word of the sentences, in order of first appearance after <unk>.
  static Vocabulary Build(const std::vector<std::string>& sentences);
  /// From the word list of a checkpoint; the first word must be <unk> and none may repeat.
  static bool FromWords(const std::vector<std::string>& words, Vocabulary* out);

  /// The rows of the sentence's words; {0} (<unk>) for a sentence without words.
  std::vector<int64_t> Ids(const std::string& sentence) const;
  const std::vector<std::string>& words() const { return words_; }
  int64_t size() const { return static_cast<int64_t>(words_.size()); }

 private:
  std::vector<std::string> words_;
  std::map<std::string, int64_t> index_;
};

}  // namespace demogen::policy_common
