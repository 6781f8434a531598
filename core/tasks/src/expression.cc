// The task-file expression language: a recursive-descent parser and a tree evaluator.
#include "demogen/core/tasks/expression.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <set>

#include "demogen/core/text.h"

namespace demogen::core::tasks {

const Value* Environment::Find(std::string_view name) const {
  auto it = values_.find(name);
  return it == values_.end() ? nullptr : &it->second;
}

std::vector<std::string> Environment::Names() const {
  std::vector<std::string> names;
  for (const auto& [name, value] : values_) names.push_back(name);
  return names;
}

struct Expression::Node {
  enum class Kind { kNumber, kName, kUnary, kBinary, kCall, kComponent };
  Kind kind = Kind::kNumber;
  double number = 0;
  std::string name;  // variable, function, operator or component ("x", "y", "z")
  std::vector<std::shared_ptr<const Node>> args;
  size_t column = 0;  // 1-based, for messages
};

namespace {

using NodePtr = std::shared_ptr<const Expression::Node>;
using Node = Expression::Node;

const std::set<std::string, std::less<>>& Functions() {
  static const std::set<std::string, std::less<>> names = {
      "vec", "dist", "xy_dist", "norm", "abs", "min", "max", "clip", "sqrt"};
  return names;
}

// a hand-written recursive-descent parser over the text, one precedence level per method
class Parser {
 public:
  explicit Parser(std::string_view text) : text_(text) {}

  Expected<NodePtr> ParseAll() {
    auto node = ParseOr();
    if (!node.ok()) return node;
    SkipSpace();
    if (pos_ < text_.size()) return Error("unexpected '" + std::string(1, text_[pos_]) + "'");
    return node;
  }

 private:
  Status Error(const std::string& what) const {
    return InvalidArgumentError("expression \"" + std::string(text_) + "\", column " +
                                std::to_string(pos_ + 1) + ": " + what);
  }
  void SkipSpace() {
    while (pos_ < text_.size() && std::isspace(static_cast<unsigned char>(text_[pos_]))) ++pos_;
  }
  bool Accept(std::string_view token) {
    SkipSpace();
    if (text_.substr(pos_, token.size()) == token) {
      pos_ += token.size();
      return true;
    }
    return false;
  }
  NodePtr Make(Node::Kind kind, std::string name, std::vector<NodePtr> args, size_t column) {
    auto n = std::make_shared<Node>();
    n->kind = kind;
    n->name = std::move(name);
    n->args = std::move(args);
    n->column = column;
    return n;
  }

  // or := and ('||' and)*
  Expected<NodePtr> ParseOr() {
    DEMOGEN_ASSIGN_OR_RETURN(NodePtr left, ParseAnd());
    while (true) {
      size_t col = pos_ + 1;
      if (!Accept("||")) return left;
      DEMOGEN_ASSIGN_OR_RETURN(NodePtr right, ParseAnd());
      left = Make(Node::Kind::kBinary, "||", {left, right}, col);
    }
  }
  // and := cmp ('&&' cmp)*
  Expected<NodePtr> ParseAnd() {
    DEMOGEN_ASSIGN_OR_RETURN(NodePtr left, ParseCompare());
    while (true) {
      size_t col = pos_ + 1;
      if (!Accept("&&")) return left;
      DEMOGEN_ASSIGN_OR_RETURN(NodePtr right, ParseCompare());
      left = Make(Node::Kind::kBinary, "&&", {left, right}, col);
    }
  }
  // cmp := add (op add)?
  Expected<NodePtr> ParseCompare() {
    DEMOGEN_ASSIGN_OR_RETURN(NodePtr left, ParseAdd());
    for (std::string_view op : {"<=", ">=", "==", "!=", "<", ">"}) {
      size_t col = pos_ + 1;
      if (Accept(op)) {
        DEMOGEN_ASSIGN_OR_RETURN(NodePtr right, ParseAdd());
        return Make(Node::Kind::kBinary, std::string(op), {left, right}, col);
      }
    }
    return left;
  }
  // add := mul (('+'|'-') mul)*
  Expected<NodePtr> ParseAdd() {
    DEMOGEN_ASSIGN_OR_RETURN(NodePtr left, ParseMul());
    while (true) {
      size_t col = pos_ + 1;
      std::string op;
      if (Accept("+")) op = "+";
      else if (Accept("-")) op = "-";
      else return left;
      DEMOGEN_ASSIGN_OR_RETURN(NodePtr right, ParseMul());
      left = Make(Node::Kind::kBinary, op, {left, right}, col);
    }
  }
  // mul := unary (('*'|'/') unary)*
  Expected<NodePtr> ParseMul() {
    DEMOGEN_ASSIGN_OR_RETURN(NodePtr left, ParseUnary());
    while (true) {
      size_t col = pos_ + 1;
      std::string op;
      if (Accept("*")) op = "*";
      else if (Accept("/")) op = "/";
      else return left;
      DEMOGEN_ASSIGN_OR_RETURN(NodePtr right, ParseUnary());
      left = Make(Node::Kind::kBinary, op, {left, right}, col);
    }
  }
  // unary := ('-' | '!') unary | postfix
  Expected<NodePtr> ParseUnary() {
    size_t col = pos_ + 1;
    if (Accept("-")) {
      DEMOGEN_ASSIGN_OR_RETURN(NodePtr arg, ParseUnary());
      return Make(Node::Kind::kUnary, "-", {arg}, col);
    }
    SkipSpace();
    if (pos_ < text_.size() && text_[pos_] == '!' && text_.substr(pos_, 2) != "!=") {
      ++pos_;
      DEMOGEN_ASSIGN_OR_RETURN(NodePtr arg, ParseUnary());
      return Make(Node::Kind::kUnary, "!", {arg}, col);
    }
    return ParsePostfix();
  }
  // postfix := primary ('.' ('x'|'y'|'z'))*
  Expected<NodePtr> ParsePostfix() {
    DEMOGEN_ASSIGN_OR_RETURN(NodePtr node, ParsePrimary());
    while (true) {
      SkipSpace();
      if (pos_ >= text_.size() || text_[pos_] != '.') return node;
      size_t col = pos_ + 1;
      ++pos_;
      if (pos_ >= text_.size() || std::string_view("xyz").find(text_[pos_]) == std::string_view::npos ||
          (pos_ + 1 < text_.size() && IsNameChar(text_[pos_ + 1]))) {
        return Error("expected a component .x, .y or .z");
      }
      std::string comp(1, text_[pos_++]);
      node = Make(Node::Kind::kComponent, comp, {node}, col);
    }
  }
  static bool IsNameChar(char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; }

  // primary := number | name | name '(' args ')' | '(' or ')'
  Expected<NodePtr> ParsePrimary() {
    SkipSpace();
    size_t col = pos_ + 1;
    if (pos_ >= text_.size()) return Error("expected a number, a name or '(' but the text ended");
    char c = text_[pos_];
    if (c == '(') {
      ++pos_;
      DEMOGEN_ASSIGN_OR_RETURN(NodePtr inner, ParseOr());
      if (!Accept(")")) return Error("expected ')'");
      return inner;
    }
    if (std::isdigit(static_cast<unsigned char>(c)) || c == '.') {
      std::string s(text_.substr(pos_));
      char* end = nullptr;
      double v = std::strtod(s.c_str(), &end);
      if (end == s.c_str()) return Error("malformed number");
      pos_ += static_cast<size_t>(end - s.c_str());
      auto n = std::make_shared<Node>();
      n->kind = Node::Kind::kNumber;
      n->number = v;
      n->column = col;
      return NodePtr(n);
    }
    if (std::isalpha(static_cast<unsigned char>(c)) || c == '_') {
      size_t start = pos_;
      while (pos_ < text_.size() && IsNameChar(text_[pos_])) ++pos_;
      std::string name(text_.substr(start, pos_ - start));
      SkipSpace();
      if (pos_ < text_.size() && text_[pos_] == '(') {
        if (!Functions().count(name)) {
          std::vector<std::string> known(Functions().begin(), Functions().end());
          pos_ = start;
          return Error("unknown function '" + name + "'" + DidYouMean(name, known) +
                       " (functions: " + Join(known) + ")");
        }
        ++pos_;
        std::vector<NodePtr> args;
        if (!Accept(")")) {
          while (true) {
            DEMOGEN_ASSIGN_OR_RETURN(NodePtr arg, ParseOr());
            args.push_back(arg);
            if (Accept(")")) break;
            if (!Accept(",")) return Error("expected ',' or ')' in the arguments of " + name + "()");
          }
        }
        return Make(Node::Kind::kCall, name, std::move(args), col);
      }
      return Make(Node::Kind::kName, name, {}, col);
    }
    return Error("unexpected '" + std::string(1, c) + "'");
  }

  std::string_view text_;
  size_t pos_ = 0;
};

// evaluation: a walk over the tree with type checks at each operator
class Evaluator {
 public:
  Evaluator(const std::string& text, const Environment& env) : text_(text), env_(env) {}

  Expected<Value> Eval(const Node& n) const {
    switch (n.kind) {
      case Node::Kind::kNumber:
        return Value::Scalar(n.number);
      case Node::Kind::kName: {
        const Value* v = env_.Find(n.name);
        if (v == nullptr) {
          auto names = env_.Names();
          return Error(n, "unknown name '" + n.name + "'" + DidYouMean(n.name, names) +
                              " (known here: " + Join(names) + ")");
        }
        return *v;
      }
      case Node::Kind::kComponent: {
        DEMOGEN_ASSIGN_OR_RETURN(Value v, Eval(*n.args[0]));
        if (!v.is_vec) return Error(n, "." + n.name + " of a scalar");
        return Value::Scalar(v.vec[static_cast<size_t>(n.name[0] - 'x')]);
      }
      case Node::Kind::kUnary: {
        DEMOGEN_ASSIGN_OR_RETURN(Value v, Eval(*n.args[0]));
        if (n.name == "!") {
          DEMOGEN_ASSIGN_OR_RETURN(double s, Scalar(n, v, "operand of '!'"));
          return Value::Scalar(s == 0 ? 1 : 0);
        }
        if (v.is_vec) return Value::Vector({-v.vec[0], -v.vec[1], -v.vec[2]});
        return Value::Scalar(-v.scalar);
      }
      case Node::Kind::kBinary:
        return Binary(n);
      case Node::Kind::kCall:
        return Call(n);
    }
    return Error(n, "internal: unknown node");
  }

 private:
  Status Error(const Node& n, const std::string& what) const {
    return InvalidArgumentError("expression \"" + text_ + "\", column " + std::to_string(n.column) +
                                ": " + what);
  }
  Expected<double> Scalar(const Node& n, const Value& v, const std::string& role) const {
    if (v.is_vec) return Error(n, role + " must be a scalar, got a vector");
    return v.scalar;
  }
  Expected<Vec3> Vector(const Node& n, const Value& v, const std::string& role) const {
    if (!v.is_vec) return Error(n, role + " must be a vector, got a scalar (use vec(x, y, z))");
    return v.vec;
  }

  Expected<Value> Binary(const Node& n) const {
    const std::string& op = n.name;
    DEMOGEN_ASSIGN_OR_RETURN(Value a, Eval(*n.args[0]));
    // logic short-circuits
    if (op == "&&" || op == "||") {
      DEMOGEN_ASSIGN_OR_RETURN(double sa, Scalar(n, a, "left side of '" + op + "'"));
      if (op == "&&" && sa == 0) return Value::Scalar(0);
      if (op == "||" && sa != 0) return Value::Scalar(1);
      DEMOGEN_ASSIGN_OR_RETURN(Value b, Eval(*n.args[1]));
      DEMOGEN_ASSIGN_OR_RETURN(double sb, Scalar(n, b, "right side of '" + op + "'"));
      return Value::Scalar(sb != 0 ? 1 : 0);
    }
    DEMOGEN_ASSIGN_OR_RETURN(Value b, Eval(*n.args[1]));
    if (op == "+" || op == "-") {
      if (a.is_vec != b.is_vec) return Error(n, "'" + op + "' of a vector and a scalar");
      double sign = op == "+" ? 1 : -1;
      if (a.is_vec) {
        return Value::Vector({a.vec[0] + sign * b.vec[0], a.vec[1] + sign * b.vec[1], a.vec[2] + sign * b.vec[2]});
      }
      return Value::Scalar(a.scalar + sign * b.scalar);
    }
    if (op == "*") {
      if (a.is_vec && b.is_vec) return Error(n, "'*' of two vectors (use dist() or components)");
      if (a.is_vec) return Value::Vector({a.vec[0] * b.scalar, a.vec[1] * b.scalar, a.vec[2] * b.scalar});
      if (b.is_vec) return Value::Vector({b.vec[0] * a.scalar, b.vec[1] * a.scalar, b.vec[2] * a.scalar});
      return Value::Scalar(a.scalar * b.scalar);
    }
    if (op == "/") {
      DEMOGEN_ASSIGN_OR_RETURN(double d, Scalar(n, b, "divisor"));
      if (d == 0) return Error(n, "division by zero");
      if (a.is_vec) return Value::Vector({a.vec[0] / d, a.vec[1] / d, a.vec[2] / d});
      return Value::Scalar(a.scalar / d);
    }
    // comparisons
    DEMOGEN_ASSIGN_OR_RETURN(double x, Scalar(n, a, "left side of '" + op + "'"));
    DEMOGEN_ASSIGN_OR_RETURN(double y, Scalar(n, b, "right side of '" + op + "'"));
    bool r = op == "<" ? x < y : op == "<=" ? x <= y : op == ">" ? x > y : op == ">=" ? x >= y
           : op == "==" ? x == y : x != y;
    return Value::Scalar(r ? 1 : 0);
  }

  Expected<Value> Call(const Node& n) const {
    const std::string& f = n.name;
    std::vector<Value> args;
    for (const auto& a : n.args) {
      DEMOGEN_ASSIGN_OR_RETURN(Value v, Eval(*a));
      args.push_back(v);
    }
    auto arity = [&](size_t k) -> Status {
      if (args.size() != k) {
        return Error(n, f + "() takes " + std::to_string(k) + " argument" + (k == 1 ? "" : "s") +
                            ", got " + std::to_string(args.size()));
      }
      return OkStatus();
    };
    if (f == "vec") {
      DEMOGEN_RETURN_IF_ERROR(arity(3));
      Vec3 v{};
      for (size_t i = 0; i < 3; ++i) {
        DEMOGEN_ASSIGN_OR_RETURN(v[i], Scalar(n, args[i], "argument " + std::to_string(i + 1) + " of vec()"));
      }
      return Value::Vector(v);
    }
    if (f == "dist" || f == "xy_dist") {
      DEMOGEN_RETURN_IF_ERROR(arity(2));
      DEMOGEN_ASSIGN_OR_RETURN(Vec3 p, Vector(n, args[0], "argument 1 of " + f + "()"));
      DEMOGEN_ASSIGN_OR_RETURN(Vec3 q, Vector(n, args[1], "argument 2 of " + f + "()"));
      double dz = f == "dist" ? p[2] - q[2] : 0;
      return Value::Scalar(std::sqrt((p[0] - q[0]) * (p[0] - q[0]) + (p[1] - q[1]) * (p[1] - q[1]) + dz * dz));
    }
    if (f == "norm") {
      DEMOGEN_RETURN_IF_ERROR(arity(1));
      DEMOGEN_ASSIGN_OR_RETURN(Vec3 p, Vector(n, args[0], "argument of norm()"));
      return Value::Scalar(std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]));
    }
    if (f == "abs") {
      DEMOGEN_RETURN_IF_ERROR(arity(1));
      if (args[0].is_vec) {
        return Value::Vector({std::fabs(args[0].vec[0]), std::fabs(args[0].vec[1]), std::fabs(args[0].vec[2])});
      }
      return Value::Scalar(std::fabs(args[0].scalar));
    }
    if (f == "sqrt") {
      DEMOGEN_RETURN_IF_ERROR(arity(1));
      DEMOGEN_ASSIGN_OR_RETURN(double s, Scalar(n, args[0], "argument of sqrt()"));
      if (s < 0) return Error(n, "sqrt() of a negative number");
      return Value::Scalar(std::sqrt(s));
    }
    if (f == "min" || f == "max") {
      DEMOGEN_RETURN_IF_ERROR(arity(2));
      DEMOGEN_ASSIGN_OR_RETURN(double a, Scalar(n, args[0], "argument 1 of " + f + "()"));
      DEMOGEN_ASSIGN_OR_RETURN(double b, Scalar(n, args[1], "argument 2 of " + f + "()"));
      return Value::Scalar(f == "min" ? std::min(a, b) : std::max(a, b));
    }
    // clip(x, lo, hi)
    DEMOGEN_RETURN_IF_ERROR(arity(3));
    DEMOGEN_ASSIGN_OR_RETURN(double x, Scalar(n, args[0], "argument 1 of clip()"));
    DEMOGEN_ASSIGN_OR_RETURN(double lo, Scalar(n, args[1], "argument 2 of clip()"));
    DEMOGEN_ASSIGN_OR_RETURN(double hi, Scalar(n, args[2], "argument 3 of clip()"));
    return Value::Scalar(std::clamp(x, lo, hi));
  }

  const std::string& text_;
  const Environment& env_;
};

void CollectNames(const Node& n, std::set<std::string>* out) {
  if (n.kind == Node::Kind::kName) out->insert(n.name);
  for (const auto& a : n.args) CollectNames(*a, out);
}

}  // namespace

Expected<Expression> Expression::Parse(std::string_view text) {
  Parser parser(text);
  DEMOGEN_ASSIGN_OR_RETURN(NodePtr root, parser.ParseAll());
  Expression e;
  e.text_ = std::string(text);
  e.root_ = std::move(root);
  return e;
}

Expected<Value> Expression::Evaluate(const Environment& env) const {
  if (root_ == nullptr) return InvalidArgumentError("empty expression evaluated");
  Evaluator evaluator(text_, env);
  DEMOGEN_ASSIGN_OR_RETURN(Value v, evaluator.Eval(*root_));
  bool finite = v.is_vec ? std::isfinite(v.vec[0]) && std::isfinite(v.vec[1]) && std::isfinite(v.vec[2])
                         : std::isfinite(v.scalar);
  if (!finite) return InvalidArgumentError("expression \"" + text_ + "\" gave a non-finite value");
  return v;
}

Expected<Vec3> Expression::EvaluateVec(const Environment& env) const {
  DEMOGEN_ASSIGN_OR_RETURN(Value v, Evaluate(env));
  if (!v.is_vec) return InvalidArgumentError("expression \"" + text_ + "\" must give a point (a vector), got a scalar");
  return v.vec;
}

Expected<double> Expression::EvaluateScalar(const Environment& env) const {
  DEMOGEN_ASSIGN_OR_RETURN(Value v, Evaluate(env));
  if (v.is_vec) return InvalidArgumentError("expression \"" + text_ + "\" must give a number, got a vector");
  return v.scalar;
}

std::vector<std::string> Expression::Variables() const {
  std::set<std::string> names;
  if (root_ != nullptr) CollectNames(*root_, &names);
  return {names.begin(), names.end()};
}

}  // namespace demogen::core::tasks
