// expander-fewshot: tokenising, synonym rules and task matching.
#include "lexicon.h"

#include <algorithm>
#include <cctype>
#include <map>

namespace demogen::expander_fewshot {
namespace {

constexpr size_t kRuleWindow = 6;  // a rule's words must fall within this many words
constexpr double kActionWeight = 3;

std::vector<std::string> Words(const std::string& text) {
  std::vector<std::string> words;
  std::string w;
  for (char c : text) {
    if (std::isalnum(static_cast<unsigned char>(c))) {
      w += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    } else if (!w.empty()) {
      words.push_back(w);
      w.clear();
    }
  }
  if (!w.empty()) words.push_back(w);
  return words;
}

size_t EditDistance(const std::string& a, const std::string& b) {
  std::vector<size_t> row(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    size_t diag = row[0];
    row[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

// "a b = c" -> {a, b}, {c}
Expected<std::pair<std::vector<std::string>, std::vector<std::string>>> SplitRule(const std::string& rule,
                                                                                   const std::string& key) {
  size_t eq = rule.find('=');
  if (eq == std::string::npos) {
    return InvalidArgumentError(key + " rule \"" + rule + "\" has no '='; write \"words = canonical words\", e.g. \"shut = close\"");
  }
  auto from = Words(rule.substr(0, eq));
  auto to = Words(rule.substr(eq + 1));
  if (from.empty() || to.empty()) {
    return InvalidArgumentError(key + " rule \"" + rule + "\" needs words on both sides of '='");
  }
  return std::make_pair(from, to);
}

}  // namespace

std::string Capitalised(const std::string& word) {
  std::string s = word;
  if (!s.empty()) s[0] = static_cast<char>(std::toupper(static_cast<unsigned char>(s[0])));
  return s;
}

Expected<Lexicon> Lexicon::Create(const std::vector<std::string>& synonyms, const std::vector<std::string>& antonyms,
                                  const std::vector<std::string>& stopwords) {
  Lexicon lex;
  for (const std::string& s : synonyms) {
    DEMOGEN_ASSIGN_OR_RETURN(auto rule, SplitRule(s, "synonyms"));
    if (rule.first.size() > kRuleWindow) {
      return InvalidArgumentError("synonyms rule \"" + s + "\" has more than " + std::to_string(kRuleWindow) + " words on its left");
    }
    lex.rules_.push_back({rule.first, rule.second});
  }
  // longer rules first, so "pull out" wins over "pull"
  std::stable_sort(lex.rules_.begin(), lex.rules_.end(), [](const Rule& a, const Rule& b) { return a.from.size() > b.from.size(); });
  for (const std::string& s : antonyms) {
    DEMOGEN_ASSIGN_OR_RETURN(auto rule, SplitRule(s, "antonyms"));
    if (rule.first.size() != 1 || rule.second.size() != 1) {
      return InvalidArgumentError("antonyms pair \"" + s + "\" must be one word on each side, e.g. \"open = close\"");
    }
    lex.antonyms_.emplace_back(rule.first[0], rule.second[0]);
  }
  for (const std::string& s : stopwords) {
    for (const std::string& w : Words(s)) lex.stopwords_.insert(w);
  }
  return lex;
}

std::vector<std::string> Lexicon::Normalise(const std::string& text) const {
  std::vector<std::string> words = Words(text);
  for (const Rule& rule : rules_) {
    // every occurrence, left to right: the rule's words in order within the window
    for (size_t start = 0; start < words.size(); ++start) {
      if (words[start] != rule.from[0]) continue;
      std::vector<size_t> at{start};
      for (size_t k = 1; k < rule.from.size(); ++k) {
        for (size_t j = at.back() + 1; j < words.size() && j < start + kRuleWindow; ++j) {
          if (words[j] == rule.from[k]) {
            at.push_back(j);
            break;
          }
        }
        if (at.size() != k + 1) break;
      }
      if (at.size() != rule.from.size()) continue;
      for (size_t k = at.size(); k-- > 1;) words.erase(words.begin() + static_cast<std::ptrdiff_t>(at[k]));
      words.erase(words.begin() + static_cast<std::ptrdiff_t>(start));
      words.insert(words.begin() + static_cast<std::ptrdiff_t>(start), rule.to.begin(), rule.to.end());
      start += rule.to.size() - 1;
    }
  }
  return words;
}

Status Lexicon::SetTasks(const std::vector<KnownTask>& tasks) {
  tasks_.clear();
  objects_.clear();
  actions_.clear();
  context_.clear();
  // first pass: actions and objects of every instruction
  for (const KnownTask& t : tasks) {
    std::vector<std::string> words = Normalise(t.instruction);
    auto the = std::find(words.begin(), words.end(), "the");
    if (words.size() < 3 || the == words.end() || the + 1 == words.end()) {
      return InvalidArgumentError("task '" + t.name + "': instruction \"" + t.instruction +
                                  "\" should read \"<action> the <object> ...\" (e.g. \"open the door\")");
    }
    TaskWords tw;
    tw.task = t;
    tw.action = words[0];
    tw.object = *(the + 1);
    actions_.insert(tw.action);
    objects_.insert(tw.object);
    tasks_.push_back(std::move(tw));
  }
  // adjectives before the object ("the turned drawer", "the left window"): an object word only
  // this instruction has, followed (before the next stopword) by an object word other tasks
  // have, is a modifier of that object, which becomes the object
  for (TaskWords& tw : tasks_) {
    auto users = [&](const std::string& w) {
      return std::count_if(tasks_.begin(), tasks_.end(), [&](const TaskWords& o) { return o.object == w; });
    };
    if (users(tw.object) > 1) continue;
    std::vector<std::string> words = Normalise(tw.task.instruction);
    auto at = std::find(words.begin(), words.end(), tw.object);
    std::string head;
    for (auto w = at + 1; w != words.end() && !stopwords_.count(*w); ++w) {
      if (objects_.count(*w) && *w != tw.object) head = *w;
    }
    if (head.empty()) continue;
    std::string modifier = tw.object;
    tw.object = head;
    if (users(modifier) == 0) objects_.erase(modifier);
  }
  // second pass: everything else is context
  for (TaskWords& tw : tasks_) {
    for (const std::string& w : Normalise(tw.task.instruction)) {
      if (stopwords_.count(w) || w == tw.action) continue;
      if (objects_.count(w)) {
        tw.objects.insert(w);
      } else if (!actions_.count(w)) {
        tw.context.insert(w);
        context_.insert(w);
      }
    }
  }
  return OkStatus();
}

Reading Lexicon::Read(const std::string& text) const {
  Reading r;
  auto add = [](std::vector<std::string>* v, const std::string& w) {
    if (std::find(v->begin(), v->end(), w) == v->end()) v->push_back(w);
  };
  const std::vector<std::string> words = Normalise(text);
  for (size_t i = 0; i < words.size(); ++i) {
    const std::string& w = words[i];
    if (stopwords_.count(w)) continue;
    // an action word between "the" and an object word describes the object ("the open
    // drawer"): it is not what the sentence asks for
    const bool modifier = i > 0 && words[i - 1] == "the" && i + 1 < words.size() && objects_.count(words[i + 1]);
    if (modifier && actions_.count(w)) continue;
    if (actions_.count(w)) {
      add(&r.actions, w);
    } else if (objects_.count(w)) {
      add(&r.objects, w);
    } else if (context_.count(w)) {
      add(&r.context, w);
    } else {
      add(&r.unknown, w);
    }
  }
  return r;
}

std::vector<TaskMatch> Lexicon::Rank(const Reading& reading) const {
  std::vector<TaskMatch> out;
  for (const TaskWords& tw : tasks_) {
    bool object = std::find(reading.objects.begin(), reading.objects.end(), tw.object) != reading.objects.end();
    bool action = std::find(reading.actions.begin(), reading.actions.end(), tw.action) != reading.actions.end();
    if (!object) continue;
    // the action counts most; a sentence with another verb ("push the button") still reaches
    // the object's tasks, ranked by context
    double score = action ? kActionWeight : (reading.actions.empty() ? 0 : -kActionWeight);
    for (const std::string& c : tw.context) {
      score += std::find(reading.context.begin(), reading.context.end(), c) != reading.context.end() ? 1 : -1;
    }
    for (const std::string& c : reading.context) {
      if (!tw.context.count(c)) score -= 1;
    }
    out.push_back({tw.task.name, score});
  }
  std::stable_sort(out.begin(), out.end(), [](const TaskMatch& a, const TaskMatch& b) { return a.score > b.score; });
  return out;
}

std::vector<std::string> Lexicon::ClosestTasks(const std::string& text, size_t n) const {
  std::vector<std::string> words = Normalise(text);
  std::vector<std::pair<double, std::string>> scored;
  for (const TaskWords& tw : tasks_) {
    std::vector<std::string> tw_words = Normalise(tw.task.instruction);
    double shared = 0;
    for (const std::string& w : words) {
      if (stopwords_.count(w)) continue;
      for (const std::string& v : tw_words) {
        if (v == w) {
          shared += 1;
        } else if (w.size() > 3 && EditDistance(v, w) <= 1) {
          shared += 0.5;
        }
      }
    }
    scored.emplace_back(-shared, tw.task.name);
  }
  std::stable_sort(scored.begin(), scored.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<std::string> out;
  for (size_t i = 0; i < scored.size() && i < n; ++i) out.push_back(scored[i].second);
  return out;
}

std::string Lexicon::ClosestWord(const std::string& word) const {
  std::string best;
  size_t best_d = 3;
  for (const auto* set : {&actions_, &objects_, &context_}) {
    for (const std::string& w : *set) {
      size_t d = EditDistance(w, word);
      if (d < best_d && d < w.size()) {
        best_d = d;
        best = w;
      }
    }
  }
  return best;
}

bool Lexicon::AreAntonyms(const std::string& a, const std::string& b) const {
  for (const auto& [x, y] : antonyms_) {
    if ((x == a && y == b) || (x == b && y == a)) return true;
  }
  return false;
}

const TaskWords* Lexicon::Find(const std::string& task) const {
  for (const TaskWords& tw : tasks_) {
    if (tw.task.name == task) return &tw;
  }
  return nullptr;
}

}  // namespace demogen::expander_fewshot
