// expander-fewshot: the words the expander understands and how a sentence is read.
//
// The vocabulary comes from the known tasks (their instructions) and from the synonym rules
// of the config. An instruction's first word is its action, the word after its first "the"
// its object, its other content words are context. A sentence is normalised by the synonym
// rules ("shut" -> "close", "pull ... out" -> "open") and read against that vocabulary.
#pragma once

#include <set>
#include <string>
#include <vector>

#include "demogen/prompt_expander.h"
#include "demogen/status.h"

namespace demogen::expander_fewshot {

/// A sentence read against the vocabulary, canonical words in sentence order.
struct Reading {
  std::vector<std::string> objects;
  std::vector<std::string> actions;
  std::vector<std::string> context;
  std::vector<std::string> unknown;  // content words the vocabulary lacks
};

/// What a known task's instruction says.
struct TaskWords {
  KnownTask task;
  std::string action;               // the instruction's first word
  std::string object;               // the word after its first "the"
  std::set<std::string> objects;    // every object word of the instruction
  std::set<std::string> context;    // the other content words
};

/// A known task scored against a reading.
struct TaskMatch {
  std::string task;
  double score = 0;
};

/// The vocabulary. Copyable.
class Lexicon {
 public:
  /// Parses synonym rules "words = canonical words" (the left side matches as an ordered
  /// subsequence within six words) and antonym pairs "a = b". InvalidArgument names the
  /// rule and its config key.
  static Expected<Lexicon> Create(const std::vector<std::string>& synonyms, const std::vector<std::string>& antonyms,
                                  const std::vector<std::string>& stopwords);

  /// Learns the known tasks' words (replacing earlier ones). InvalidArgument for an
  /// instruction without an action and an object ("<verb> the <object> ...").
  Status SetTasks(const std::vector<KnownTask>& tasks);

  /// Lower-case words of `text` with the synonym rules applied.
  std::vector<std::string> Normalise(const std::string& text) const;
  /// `text` read against the vocabulary.
  Reading Read(const std::string& text) const;

  /// Every known task whose object the reading names, best first. A task scores +3 when the
  /// reading has its action (-3 when the reading has only other actions), +1 per context word
  /// both share, -1 per context word only one has.
  std::vector<TaskMatch> Rank(const Reading& reading) const;

  /// Known tasks ranked by how many words their instruction shares with `text` (for errors).
  std::vector<std::string> ClosestTasks(const std::string& text, size_t n) const;
  /// A known word within edit distance 2 of `word`, or "".
  std::string ClosestWord(const std::string& word) const;

  bool AreAntonyms(const std::string& a, const std::string& b) const;
  const TaskWords* Find(const std::string& task) const;
  const std::vector<TaskWords>& tasks() const { return tasks_; }
  const std::set<std::string>& objects() const { return objects_; }
  const std::set<std::string>& actions() const { return actions_; }
  const std::set<std::string>& context() const { return context_; }

 private:
  struct Rule {
    std::vector<std::string> from;
    std::vector<std::string> to;
  };
  std::vector<Rule> rules_;
  std::vector<std::pair<std::string, std::string>> antonyms_;
  std::set<std::string> stopwords_;
  std::vector<TaskWords> tasks_;
  std::set<std::string> objects_, actions_, context_;
};

/// "door" -> "Door".
std::string Capitalised(const std::string& word);

}  // namespace demogen::expander_fewshot
