// demogen/core/tasks/expression.h: the small expression language of task files.
//
// Task files describe targets, named points, phase conditions and gripper commands as text:
//
//   "obj + vec(0, -0.055, 0.03)"            a point (Vec3 arithmetic)
//   "xy_dist(hand, P) > 0.04 && hand.z < 0.25"  a condition (a scalar, non-zero is true)
//
// Values are scalars or 3-vectors. Operators: + - * / (vector-scalar products allowed),
// comparisons < <= > >= == !=, logic && || !, unary minus, components .x .y .z, parentheses.
// Functions: vec(a,b,c), dist(a,b), xy_dist(a,b), norm(v), abs(x), min(a,b), max(a,b),
// clip(x,lo,hi), sqrt(x). Names are looked up in an Environment at evaluation time.
#pragma once

#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "demogen/status.h"
#include "demogen/types.h"

namespace demogen::core::tasks {

/// A scalar or a 3-vector. Copyable.
struct Value {
  bool is_vec = false;
  double scalar = 0;
  Vec3 vec{0, 0, 0};

  static Value Scalar(double s) { return Value{false, s, {0, 0, 0}}; }
  static Value Vector(const Vec3& v) { return Value{true, 0, v}; }
};

/// Named values an expression reads. Copyable.
class Environment {
 public:
  void Set(const std::string& name, Value value) { values_[name] = value; }
  void SetVec(const std::string& name, const Vec3& v) { values_[name] = Value::Vector(v); }
  void SetScalar(const std::string& name, double s) { values_[name] = Value::Scalar(s); }
  /// The value named `name`, or nullptr.
  const Value* Find(std::string_view name) const;
  /// Every name, sorted (for "did you mean" messages).
  std::vector<std::string> Names() const;

 private:
  std::map<std::string, Value, std::less<>> values_;
};

/// A parsed expression. Cheap to copy (the syntax tree is shared and immutable).
class Expression {
 public:
  Expression() = default;

  /// Parses `text`. InvalidArgument naming the column and what was expected.
  static Expected<Expression> Parse(std::string_view text);

  /// Evaluates against `env`. InvalidArgument for unknown names (with close names), type
  /// mismatches (a vector where a scalar is needed) and non-finite results.
  Expected<Value> Evaluate(const Environment& env) const;
  /// Evaluates and requires a vector / a scalar.
  Expected<Vec3> EvaluateVec(const Environment& env) const;
  Expected<double> EvaluateScalar(const Environment& env) const;

  /// Every variable name the expression reads.
  std::vector<std::string> Variables() const;

  const std::string& text() const { return text_; }
  bool empty() const { return root_ == nullptr; }

  struct Node;

 private:
  std::string text_;
  std::shared_ptr<const Node> root_;
};

}  // namespace demogen::core::tasks
