// policy-common: tokenisation and the vocabulary.
#include "demogen/policy_common/vocabulary.h"

#include <cctype>

namespace demogen::policy_common {

std::vector<std::string> Tokenize(const std::string& sentence) {
  std::vector<std::string> words;
  std::string word;
  for (char c : sentence) {
    auto u = static_cast<unsigned char>(c);
    if (std::isalnum(u)) {
      word += static_cast<char>(std::tolower(u));
    } else if (!word.empty()) {
      words.push_back(std::move(word));
      word.clear();
    }
  }
  if (!word.empty()) words.push_back(std::move(word));
  return words;
}

Vocabulary Vocabulary::Build(const std::vector<std::string>& sentences) {
  Vocabulary v;
  for (const std::string& s : sentences) {
    for (std::string& w : Tokenize(s)) {
      if (v.index_.count(w)) continue;
      v.index_[w] = static_cast<int64_t>(v.words_.size());
      v.words_.push_back(std::move(w));
    }
  }
  return v;
}

bool Vocabulary::FromWords(const std::vector<std::string>& words, Vocabulary* out) {
  if (words.empty() || words[0] != kUnknown) return false;
  Vocabulary v;
  for (size_t i = 1; i < words.size(); ++i) {
    if (v.index_.count(words[i])) return false;
    v.index_[words[i]] = static_cast<int64_t>(i);
    v.words_.push_back(words[i]);
  }
  *out = std::move(v);
  return true;
}

std::vector<int64_t> Vocabulary::Ids(const std::string& sentence) const {
  std::vector<int64_t> ids;
  for (const std::string& w : Tokenize(sentence)) {
    auto it = index_.find(w);
    ids.push_back(it == index_.end() ? 0 : it->second);
  }
  if (ids.empty()) ids.push_back(0);
  return ids;
}

}  // namespace demogen::policy_common
