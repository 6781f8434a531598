// Task files: include resolution, merging by name, typed reading with file:line errors, and
// the per-episode sampling and success predicate of a TaskDefinition.
#include "demogen/core/tasks/task_definition.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <random>
#include <set>
#include <sstream>

#include <toml++/toml.h>

#include "demogen/core/text.h"
#include "demogen/kinematics.h"
#include "demogen/plan.h"
#include "demogen/toml_parse.h"

namespace demogen::core::tasks {
namespace fs = std::filesystem;

namespace {

// ---------------------------------------------------------------------------------------------
// merging: includes first (in order), then the file; arrays of named tables merge by name

// where each dotted key of the merged document was last set ("file:line:column")
using Locations = std::map<std::string, std::string>;

const std::set<std::string>& NamedLists() {
  static const std::set<std::string> keys = {"bodies", "sites", "geoms", "joints", "random"};
  return keys;
}

std::string Where(const std::string& file, const toml::node& node) {
  const auto& b = node.source().begin;
  return file + ":" + std::to_string(b.line) + ":" + std::to_string(b.column);
}

std::string ElementName(const toml::node& element, size_t index) {
  if (const toml::table* t = element.as_table()) {
    if (auto name = (*t)["name"].value<std::string>()) return *name;
  }
  return std::to_string(index);
}

std::string Child(const std::string& path, std::string_view key) {
  return path.empty() ? std::string(key) : path + "." + std::string(key);
}

void RecordAll(const toml::node& node, const std::string& path, const std::string& file, Locations* where) {
  (*where)[path] = Where(file, node);
  if (const toml::table* t = node.as_table()) {
    for (const auto& [k, v] : *t) RecordAll(v, Child(path, k.str()), file, where);
  } else if (const toml::array* a = node.as_array()) {
    for (size_t i = 0; i < a->size(); ++i) {
      if ((*a)[i].is_table()) RecordAll((*a)[i], path + "[" + ElementName((*a)[i], i) + "]", file, where);
    }
  }
}

void MergeTable(toml::table* dst, const toml::table& src, const std::string& path, const std::string& file,
                Locations* where);

void MergeNamedArray(toml::array* dst, const toml::array& src, const std::string& path, const std::string& file,
                     Locations* where) {
  for (size_t i = 0; i < src.size(); ++i) {
    const toml::table* elem = src[i].as_table();
    if (elem == nullptr) {
      dst->push_back(src[i]);
      continue;
    }
    std::string name = ElementName(src[i], dst->size());
    toml::table* same = nullptr;
    if ((*elem)["name"].is_string()) {
      for (auto& d : *dst) {
        toml::table* dt = d.as_table();
        if (dt != nullptr && (*dt)["name"].value<std::string>() == name) same = dt;
      }
    }
    std::string elem_path = path + "[" + name + "]";
    if (same != nullptr) {
      MergeTable(same, *elem, elem_path, file, where);
    } else {
      dst->push_back(*elem);
      RecordAll(src[i], elem_path, file, where);
    }
  }
}

void MergeTable(toml::table* dst, const toml::table& src, const std::string& path, const std::string& file,
                Locations* where) {
  for (const auto& [k, node] : src) {
    std::string key(k.str());
    if (path.empty() && key == "include") continue;
    std::string p = Child(path, key);
    toml::node* mine = dst->get(key);
    if (mine != nullptr && mine->is_table() && node.is_table()) {
      (*where)[p] = Where(file, node);
      MergeTable(mine->as_table(), *node.as_table(), p, file, where);
    } else if (mine != nullptr && mine->is_array() && node.is_array() && NamedLists().count(key)) {
      (*where)[p] = Where(file, node);
      MergeNamedArray(mine->as_array(), *node.as_array(), p, file, where);
    } else {
      dst->insert_or_assign(key, node);
      RecordAll(node, p, file, where);
    }
  }
}

Expected<std::string> ReadText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return NotFoundError("cannot read task file '" + path + "'");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

struct MergedDocument {
  toml::table table;
  Locations where;
  std::string file;  // the task file itself
};

// parses `text` (named `file`), merges its includes and then itself into `doc`
Status MergeFile(const std::string& file, std::string_view text, MergedDocument* doc, std::vector<std::string>* stack) {
  if (std::find(stack->begin(), stack->end(), file) != stack->end()) {
    return InvalidArgumentError("task file include cycle: " + Join(*stack, " -> ") + " -> " + file +
                                "; remove one of the includes");
  }
  toml::parse_result parsed = demogen::ParseToml(text, file);
  if (!parsed) {
    const auto& e = parsed.error();
    return InvalidArgumentError(file + ":" + std::to_string(e.source().begin.line) + ":" +
                                std::to_string(e.source().begin.column) + ": " + std::string(e.description()));
  }
  toml::table table = std::move(parsed).table();
  stack->push_back(file);
  if (const toml::node* inc = table.get("include")) {
    std::vector<std::string> names;
    if (auto s = inc->value<std::string>()) {
      names.push_back(*s);
    } else if (const toml::array* a = inc->as_array()) {
      for (const auto& e : *a) {
        auto s2 = e.value<std::string>();
        if (!s2) return InvalidArgumentError(Where(file, e) + ": include: expected file names (strings)");
        names.push_back(*s2);
      }
    } else {
      return InvalidArgumentError(Where(file, *inc) +
                                  ": include: expected a file name or a list of them, e.g. include = [\"common/arena.toml\"]");
    }
    for (const auto& name : names) {
      fs::path p = fs::path(name).is_absolute() ? fs::path(name) : fs::path(file).parent_path() / name;
      std::string ps = p.lexically_normal().string();
      auto sub = ReadText(ps);
      if (!sub.ok()) {
        return NotFoundError(Where(file, *inc) + ": include: cannot read '" + ps +
                             "'; include paths are relative to the including file");
      }
      DEMOGEN_RETURN_IF_ERROR(MergeFile(ps, *sub, doc, stack));
    }
  }
  MergeTable(&doc->table, table, "", file, &doc->where);
  stack->pop_back();
  return OkStatus();
}

// ---------------------------------------------------------------------------------------------
// typed reading; every problem is collected as "file:line:column: key: problem; fix"

class Reader {
 public:
  Reader(const Locations& where, std::string file) : where_(where), file_(std::move(file)) {}

  std::string Loc(const std::string& path) const {
    std::string p = path;
    while (true) {
      auto it = where_.find(p);
      if (it != where_.end()) return it->second;
      size_t cut = std::max(p.rfind('.') == std::string::npos ? 0 : p.rfind('.'),
                            p.rfind('[') == std::string::npos ? 0 : p.rfind('['));
      if (cut == 0) return file_;
      p.resize(cut);
    }
  }
  void Fail(const std::string& path, const std::string& what) { errors_.push_back(Loc(path) + ": " + path + ": " + what); }
  const std::vector<std::string>& errors() const { return errors_; }

  void CheckKeys(const toml::table& t, const std::string& path, const std::vector<std::string>& allowed) {
    for (const auto& [k, v] : t) {
      std::string key(k.str());
      if (path.empty() && key == "include") continue;
      if (std::find(allowed.begin(), allowed.end(), key) == allowed.end()) {
        Fail(Child(path, key), "unknown key" + DidYouMean(key, allowed) + " (allowed: " + Join(allowed) + ")");
      }
    }
  }

  std::optional<double> Number(const toml::table& t, const std::string& key, const std::string& path,
                               std::optional<double> fallback) {
    const toml::node* n = t.get(key);
    if (n == nullptr) {
      if (!fallback) Fail(Child(path, key), "missing; add a number");
      return fallback;
    }
    if (auto v = n->value<double>(); v && (n->is_floating_point() || n->is_integer())) return *v;
    Fail(Child(path, key), std::string("expected a number, got a ") + TypeName(*n));
    return fallback;
  }

  std::string String(const toml::table& t, const std::string& key, const std::string& path,
                     std::optional<std::string> fallback) {
    const toml::node* n = t.get(key);
    if (n == nullptr) {
      if (!fallback) Fail(Child(path, key), "missing; add a string");
      return fallback.value_or("");
    }
    if (auto v = n->value<std::string>()) return *v;
    Fail(Child(path, key), std::string("expected a string, got a ") + TypeName(*n));
    return fallback.value_or("");
  }

  bool Bool(const toml::table& t, const std::string& key, const std::string& path, bool fallback) {
    const toml::node* n = t.get(key);
    if (n == nullptr) return fallback;
    if (auto v = n->value<bool>(); v && n->is_boolean()) return *v;
    Fail(Child(path, key), std::string("expected true or false, got a ") + TypeName(*n));
    return fallback;
  }

  // an array of exactly `count` numbers (or, with allow_fewer, 1..count)
  std::vector<double> Numbers(const toml::table& t, const std::string& key, const std::string& path, size_t count,
                              std::vector<double> fallback, bool allow_fewer = false) {
    const toml::node* n = t.get(key);
    std::string p = Child(path, key);
    if (n == nullptr) {
      if (fallback.empty()) Fail(p, "missing; add [" + Placeholder(count) + "]");
      return fallback;
    }
    const toml::array* a = n->as_array();
    std::vector<double> out;
    if (a != nullptr) {
      for (const auto& e : *a) {
        if (!(e.is_floating_point() || e.is_integer())) {
          out.clear();
          break;
        }
        out.push_back(*e.value<double>());
      }
    }
    bool size_ok = allow_fewer ? (!out.empty() && out.size() <= count) : out.size() == count;
    if (a == nullptr || !size_ok) {
      Fail(p, "expected " + std::string(allow_fewer ? "up to " : "") + std::to_string(count) + " numbers, e.g. [" +
                  Placeholder(count) + "]");
      return fallback.empty() ? std::vector<double>(count, 0.0) : fallback;
    }
    return out;
  }

  Vec3 Vector(const toml::table& t, const std::string& key, const std::string& path, std::optional<Vec3> fallback) {
    std::vector<double> fb;
    if (fallback) fb.assign(fallback->begin(), fallback->end());
    auto v = Numbers(t, key, path, 3, fb);
    if (v.size() != 3) return {0, 0, 0};
    return {v[0], v[1], v[2]};
  }

  Expression Expr(const toml::table& t, const std::string& key, const std::string& path,
                  std::optional<std::string> fallback) {
    const toml::node* n = t.get(key);
    std::string text;
    if (n == nullptr) {
      if (!fallback) {
        Fail(Child(path, key), "missing; add an expression such as \"obj + vec(0, 0, 0.1)\"");
        return {};
      }
      text = *fallback;
    } else if (auto s = n->value<std::string>()) {
      text = *s;
    } else if (n->is_floating_point() || n->is_integer()) {
      std::ostringstream o;
      o.precision(17);
      o << *n->value<double>();
      text = o.str();
    } else {
      Fail(Child(path, key), std::string("expected an expression (a string) or a number, got a ") + TypeName(*n));
      return {};
    }
    if (text.empty()) return {};
    auto e = Expression::Parse(text);
    if (!e.ok()) {
      Fail(Child(path, key), e.status().message());
      return {};
    }
    return *e;
  }

  static const char* TypeName(const toml::node& n) {
    switch (n.type()) {
      case toml::node_type::table: return "table";
      case toml::node_type::array: return "array";
      case toml::node_type::string: return "string";
      case toml::node_type::integer: return "integer";
      case toml::node_type::floating_point: return "float";
      case toml::node_type::boolean: return "boolean";
      default: return "date/time";
    }
  }

 private:
  static std::string Placeholder(size_t count) {
    std::string s;
    for (size_t i = 0; i < count; ++i) s += i ? ", 0" : "0";
    return s;
  }

  const Locations& where_;
  std::string file_;
  std::vector<std::string> errors_;
};


Quat Normalised(Quat q) {
  double n = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  if (n <= 0) return {1, 0, 0, 0};
  for (double& c : q) c /= n;
  return q;
}

// MuJoCo's default euler convention: intrinsic x, then y, then z
Quat FromEuler(const std::vector<double>& e) {
  Quat qx{std::cos(e[0] / 2), std::sin(e[0] / 2), 0, 0};
  Quat qy{std::cos(e[1] / 2), 0, std::sin(e[1] / 2), 0};
  Quat qz{std::cos(e[2] / 2), 0, 0, std::sin(e[2] / 2)};
  return Multiply(Multiply(qx, qy), qz);
}

// an orientation from `quat`, `euler` or (geoms only) `axis`; at most one may be given
Quat ReadOrientation(Reader& r, const toml::table& t, const std::string& path, bool allow_axis) {
  int given = (t.contains("quat") ? 1 : 0) + (t.contains("euler") ? 1 : 0) + (t.contains("axis") && allow_axis ? 1 : 0);
  if (given > 1) r.Fail(path, "give only one of quat, euler" + std::string(allow_axis ? ", axis" : ""));
  if (t.contains("quat")) {
    auto q = r.Numbers(t, "quat", path, 4, {1, 0, 0, 0});
    return Normalised({q[0], q[1], q[2], q[3]});
  }
  if (t.contains("euler")) return FromEuler(r.Numbers(t, "euler", path, 3, {0, 0, 0}));
  if (allow_axis && t.contains("axis")) {
    const double h = std::sqrt(0.5);
    std::string axis = r.String(t, "axis", path, "z");
    if (axis == "x") return {h, 0, h, 0};
    if (axis == "y") return {h, -h, 0, 0};
    if (axis == "z") return {1, 0, 0, 0};
    r.Fail(Child(path, "axis"), "expected \"x\", \"y\" or \"z\" (the direction of the geom's length)");
  }
  return {1, 0, 0, 0};
}

Rgba ReadRgba(Reader& r, const toml::table& t, const std::string& path, Rgba fallback) {
  if (!t.contains("rgba")) return fallback;
  auto v = r.Numbers(t, "rgba", path, 4, {fallback[0], fallback[1], fallback[2], fallback[3]});
  return {static_cast<float>(v[0]), static_cast<float>(v[1]), static_cast<float>(v[2]), static_cast<float>(v[3])};
}

Geom ReadGeom(Reader& r, const toml::table& t, const std::string& path) {
  r.CheckKeys(t, path, {"name", "type", "size", "pos", "quat", "euler", "axis", "rgba", "collide", "visible",
                        "friction", "density"});
  Geom g;
  g.name = r.String(t, "name", path, "");
  std::string type = r.String(t, "type", path, std::nullopt);
  static const std::vector<std::string> types = {"box", "sphere", "cylinder", "capsule"};
  size_t want = 3;
  if (type == "box") {
    g.type = GeomType::kBox;
  } else if (type == "sphere") {
    g.type = GeomType::kSphere, want = 1;
  } else if (type == "cylinder") {
    g.type = GeomType::kCylinder, want = 2;
  } else if (type == "capsule") {
    g.type = GeomType::kCapsule, want = 2;
  } else if (!type.empty()) {
    r.Fail(Child(path, "type"), "unknown geom type '" + type + "'" + DidYouMean(type, types) + " (one of " + Join(types) + ")");
  }
  auto size = r.Numbers(t, "size", path, want, {});
  for (size_t i = 0; i < size.size() && i < 3; ++i) g.size[i] = size[i];
  for (size_t i = 0; i < size.size(); ++i) {
    if (!(size[i] > 0)) r.Fail(Child(path, "size"), "sizes must be positive");
  }
  g.pose.pos = r.Vector(t, "pos", path, Vec3{0, 0, 0});
  g.pose.quat = ReadOrientation(r, t, path, /*allow_axis=*/true);
  g.rgba = ReadRgba(r, t, path, g.rgba);
  g.collide = r.Bool(t, "collide", path, true);
  g.visible = r.Bool(t, "visible", path, true);
  g.friction = *r.Number(t, "friction", path, 1.0);
  g.density = *r.Number(t, "density", path, 1000.0);
  return g;
}

Joint ReadJoint(Reader& r, const toml::table& t, const std::string& path) {
  r.CheckKeys(t, path, {"name", "type", "axis", "anchor", "range", "damping", "armature", "stiffness", "spring_ref",
                        "initial"});
  Joint j;
  j.name = r.String(t, "name", path, std::nullopt);
  std::string type = r.String(t, "type", path, std::nullopt);
  static const std::vector<std::string> types = {"hinge", "slide", "free"};
  if (type == "hinge") {
    j.type = JointType::kHinge;
  } else if (type == "slide") {
    j.type = JointType::kSlide;
  } else if (type == "free") {
    j.type = JointType::kFree;
  } else if (!type.empty()) {
    r.Fail(Child(path, "type"), "unknown joint type '" + type + "'" + DidYouMean(type, types) + " (one of " + Join(types) + ")");
  }
  j.axis = r.Vector(t, "axis", path, Vec3{0, 0, 1});
  j.anchor = r.Vector(t, "anchor", path, Vec3{0, 0, 0});
  if (t.contains("range")) {
    auto range = r.Numbers(t, "range", path, 2, {0, 0});
    j.limited = true;
    j.lower = range[0];
    j.upper = range[1];
    if (!(j.lower < j.upper)) r.Fail(Child(path, "range"), "expected [lower, upper] with lower < upper");
  }
  j.damping = *r.Number(t, "damping", path, 0.0);
  j.armature = *r.Number(t, "armature", path, 0.0);
  j.stiffness = *r.Number(t, "stiffness", path, 0.0);
  j.spring_ref = *r.Number(t, "spring_ref", path, 0.0);
  j.initial = *r.Number(t, "initial", path, 0.0);
  if (j.limited && (j.initial < j.lower || j.initial > j.upper)) {
    r.Fail(Child(path, "initial"), "initial value " + std::to_string(j.initial) + " is outside range [" +
                                       std::to_string(j.lower) + ", " + std::to_string(j.upper) + "]");
  }
  return j;
}

Body ReadBody(Reader& r, const toml::table& t, const std::string& path) {
  r.CheckKeys(t, path, {"name", "parent", "pos", "quat", "euler", "mass", "inertia", "joints", "geoms"});
  Body b;
  b.name = r.String(t, "name", path, std::nullopt);
  b.parent = r.String(t, "parent", path, "");
  b.pose.pos = r.Vector(t, "pos", path, Vec3{0, 0, 0});
  b.pose.quat = ReadOrientation(r, t, path, /*allow_axis=*/false);
  b.mass = *r.Number(t, "mass", path, 0.0);
  b.inertia = r.Vector(t, "inertia", path, Vec3{0, 0, 0});
  auto each = [&](const char* key, auto&& fn) {
    const toml::node* n = t.get(key);
    if (n == nullptr) return;
    const toml::array* a = n->as_array();
    if (a == nullptr) {
      r.Fail(Child(path, key), std::string("expected an array of tables ([[bodies.") + key + "]])");
      return;
    }
    for (size_t i = 0; i < a->size(); ++i) {
      std::string p = Child(path, key) + "[" + ElementName((*a)[i], i) + "]";
      if (const toml::table* e = (*a)[i].as_table()) {
        fn(*e, p);
      } else {
        r.Fail(p, "expected a table");
      }
    }
  };
  each("joints", [&](const toml::table& e, const std::string& p) { b.joints.push_back(ReadJoint(r, e, p)); });
  each("geoms", [&](const toml::table& e, const std::string& p) { b.geoms.push_back(ReadGeom(r, e, p)); });
  return b;
}

Site ReadSite(Reader& r, const toml::table& t, const std::string& path) {
  r.CheckKeys(t, path, {"name", "body", "pos", "radius", "rgba", "visible"});
  Site s;
  s.name = r.String(t, "name", path, std::nullopt);
  s.body = r.String(t, "body", path, "");
  s.pos = r.Vector(t, "pos", path, Vec3{0, 0, 0});
  s.radius = *r.Number(t, "radius", path, 0.01);
  s.rgba = ReadRgba(r, t, path, s.rgba);
  s.visible = r.Bool(t, "visible", path, true);
  return s;
}

// the array of tables at `key`, or an error when it is something else
template <typename Fn>
void EachTable(Reader& r, const toml::table& t, const std::string& key, Fn&& fn) {
  const toml::node* n = t.get(key);
  if (n == nullptr) return;
  const toml::array* a = n->as_array();
  if (a == nullptr) {
    r.Fail(key, "expected an array of tables ([[" + key + "]])");
    return;
  }
  for (size_t i = 0; i < a->size(); ++i) {
    std::string p = key + "[" + ElementName((*a)[i], i) + "]";
    if (const toml::table* e = (*a)[i].as_table()) {
      fn(*e, p);
    } else {
      r.Fail(p, "expected a table");
    }
  }
}

const toml::table* SubTable(Reader& r, const toml::table& t, const std::string& key, const std::string& path) {
  const toml::node* n = t.get(key);
  if (n == nullptr) return nullptr;
  if (!n->is_table()) {
    r.Fail(Child(path, key), std::string("expected a table, got a ") + Reader::TypeName(*n));
    return nullptr;
  }
  return n->as_table();
}

void ReadObservation(Reader& r, const toml::table& t, TaskDefinition* task) {
  const std::string path = "observation";
  r.CheckKeys(t, path, {"site", "quat"});
  ObservationSpec& o = task->observation;
  o.site = r.String(t, "site", path, std::nullopt);
  const toml::node* q = t.get("quat");
  if (q == nullptr || q->value<std::string>() == "zeros") {
    o.quat_source = ObservationSpec::QuatSource::kZeros;
    return;
  }
  const std::string qp = Child(path, "quat");
  const toml::table* qt = q->as_table();
  if (qt == nullptr) {
    r.Fail(qp, "expected \"zeros\", { body = \"name\", order = \"wxyz\" } or { value = [w, x, y, z] }");
    return;
  }
  r.CheckKeys(*qt, qp, {"body", "post", "value", "order"});
  std::string order = r.String(*qt, "order", qp, "wxyz");
  if (order != "wxyz" && order != "xyzw") r.Fail(Child(qp, "order"), "expected \"wxyz\" or \"xyzw\"");
  o.xyzw = order == "xyzw";
  if (qt->contains("value")) {
    auto v = r.Numbers(*qt, "value", qp, 4, {1, 0, 0, 0});
    o.quat_source = ObservationSpec::QuatSource::kConstant;
    o.quat_constant = {v[0], v[1], v[2], v[3]};
  } else {
    o.quat_source = ObservationSpec::QuatSource::kBody;
    o.quat_body = r.String(*qt, "body", qp, std::nullopt);
    auto post = r.Numbers(*qt, "post", qp, 4, {1, 0, 0, 0});
    o.quat_post = Normalised({post[0], post[1], post[2], post[3]});
  }
}

void ReadSuccess(Reader& r, const toml::table& t, TaskDefinition* task) {
  const std::string path = "success";
  r.CheckKeys(t, path, {"point", "target", "axes", "threshold"});
  SuccessSpec& s = task->success;
  s.point = r.Expr(t, "point", path, "obj");
  s.target = r.Expr(t, "target", path, "goal");
  std::string axes = r.String(t, "axes", path, "xyz");
  s.axes = {false, false, false};
  for (char c : axes) {
    if (c >= 'x' && c <= 'z') {
      s.axes[static_cast<size_t>(c - 'x')] = true;
    } else {
      r.Fail(Child(path, "axes"), "expected letters from \"xyz\" (e.g. \"xyz\", \"x\", \"xy\"), got \"" + axes + "\"");
      break;
    }
  }
  if (axes.empty()) r.Fail(Child(path, "axes"), "select at least one axis");
  s.threshold = *r.Number(t, "threshold", path, std::nullopt);
  if (!(s.threshold > 0)) r.Fail(Child(path, "threshold"), "must be positive");
}

void ReadExpert(Reader& r, const toml::table& t, TaskDefinition* task) {
  const std::string path = "expert";
  r.CheckKeys(t, path, {"points", "phases"});
  if (const toml::node* pts = t.get("points")) {
    const toml::array* a = pts->as_array();
    if (a == nullptr) {
      r.Fail(Child(path, "points"), "expected a list of \"NAME = expression\" strings");
    } else {
      for (size_t i = 0; i < a->size(); ++i) {
        std::string p = Child(path, "points") + "[" + std::to_string(i) + "]";
        auto s = (*a)[i].value<std::string>();
        size_t eq = s ? s->find('=') : std::string::npos;
        if (!s || eq == std::string::npos) {
          r.Fail(p, "expected \"NAME = expression\", e.g. \"P = obj + vec(0, -0.055, 0.03)\"");
          continue;
        }
        std::string name = s->substr(0, eq);
        name.erase(0, name.find_first_not_of(' '));
        name.erase(name.find_last_not_of(' ') + 1);
        bool valid = !name.empty() && (std::isalpha(static_cast<unsigned char>(name[0])) || name[0] == '_') &&
                     std::all_of(name.begin(), name.end(), [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; });
        if (!valid) {
          r.Fail(p, "'" + name + "' is not a valid point name (letters, digits, _)");
          continue;
        }
        auto e = Expression::Parse(s->substr(eq + 1));
        if (!e.ok()) {
          r.Fail(p, e.status().message());
          continue;
        }
        task->expert.points.push_back({name, *e});
      }
    }
  }
  const toml::node* phases = t.get("phases");
  const toml::array* a = phases ? phases->as_array() : nullptr;
  if (a == nullptr || a->empty()) {
    r.Fail(Child(path, "phases"), "missing; add [[expert.phases]] tables with when/target/grip/gain");
    return;
  }
  for (size_t i = 0; i < a->size(); ++i) {
    std::string p = Child(path, "phases") + "[" + std::to_string(i) + "]";
    const toml::table* pt = (*a)[i].as_table();
    if (pt == nullptr) {
      r.Fail(p, "expected a table");
      continue;
    }
    r.CheckKeys(*pt, p, {"when", "target", "grip", "gain"});
    ExpertPhase phase;
    phase.when = r.Expr(*pt, "when", p, "");
    phase.target = r.Expr(*pt, "target", p, std::nullopt);
    phase.grip = r.Expr(*pt, "grip", p, std::nullopt);
    phase.gain = *r.Number(*pt, "gain", p, std::nullopt);
    if (!(phase.gain > 0)) r.Fail(Child(p, "gain"), "must be positive");
    task->expert.phases.push_back(std::move(phase));
  }
  if (!task->expert.phases.back().when.empty()) {
    r.Fail(Child(path, "phases"), "the last phase must have no 'when' (it is the fallback when no other phase applies)");
  }
}

// [plan]: the demonstration written in the plan vocabulary of demogen/plan.h
void ReadPlan(Reader& r, const toml::table& t, TaskDefinition* task) {
  const std::string path = "plan";
  r.CheckKeys(t, path, {"rationale", "steps"});
  task->plan.task = task->info.name;
  task->plan.rationale = r.String(t, "rationale", path, "");
  const toml::node* steps = t.get("steps");
  const toml::array* a = steps ? steps->as_array() : nullptr;
  if (a == nullptr || a->empty()) {
    r.Fail(Child(path, "steps"), "missing; add [[plan.steps]] tables with primitive, entity, offset, gripper");
    return;
  }
  for (size_t i = 0; i < a->size(); ++i) {
    std::string p = Child(path, "steps") + "[" + std::to_string(i) + "]";
    const toml::table* st = (*a)[i].as_table();
    if (st == nullptr) {
      r.Fail(p, "expected a table");
      continue;
    }
    r.CheckKeys(*st, p, {"primitive", "entity", "offset", "gripper", "gain", "tolerance", "max_steps", "purpose"});
    PlanStep step;
    step.primitive = r.String(*st, "primitive", p, std::nullopt);
    if (FindPlanPrimitive(step.primitive) == nullptr) {
      r.Fail(Child(p, "primitive"), "unknown primitive '" + step.primitive + "' (allowed: " + PlanPrimitiveNames() + ")");
    }
    step.entity = r.String(*st, "entity", p, "");
    step.offset = r.Vector(*st, "offset", p, Vec3{0, 0, 0});
    step.gripper = *r.Number(*st, "gripper", p, step.gripper);
    step.gain = *r.Number(*st, "gain", p, step.gain);
    step.tolerance = *r.Number(*st, "tolerance", p, step.tolerance);
    step.max_steps = static_cast<int>(*r.Number(*st, "max_steps", p, step.max_steps));
    step.purpose = r.String(*st, "purpose", p, "");
    if (step.gripper < -1 || step.gripper > 1) r.Fail(Child(p, "gripper"), "must lie in [-1, 1]");
    if (!(step.gain > 0)) r.Fail(Child(p, "gain"), "must be positive");
    if (step.tolerance < 0) r.Fail(Child(p, "tolerance"), "must not be negative");
    if (step.max_steps < 1) r.Fail(Child(p, "max_steps"), "must be at least 1");
    task->plan.steps.push_back(std::move(step));
  }
}

// cross-references: parents, sites, bodies named by placements and observations
void CheckReferences(Reader& r, TaskDefinition* task) {
  std::vector<std::string> bodies;
  for (const Body& b : task->scene.bodies) {
    std::string p = "bodies[" + b.name + "]";
    if (std::find(bodies.begin(), bodies.end(), b.name) != bodies.end()) r.Fail(p, "duplicate body name");
    if (!b.parent.empty() && std::find(bodies.begin(), bodies.end(), b.parent) == bodies.end()) {
      r.Fail(Child(p, "parent"), "parent '" + b.parent + "' is not a body listed before this one" +
                                     DidYouMean(b.parent, bodies));
    }
    bodies.push_back(b.name);
  }
  // geom and joint names are global in most backends (MuJoCo requires them unique)
  std::map<std::string, std::string> geom_owner, joint_owner;
  for (const Body& b : task->scene.bodies) {
    for (const Geom& g : b.geoms) {
      if (g.name.empty()) continue;
      auto [it, fresh] = geom_owner.emplace(g.name, b.name);
      if (!fresh) {
        r.Fail("bodies[" + b.name + "].geoms[" + g.name + "]",
               "geom name already used in body '" + it->second + "'; geom names must be unique in a scene");
      }
    }
    for (const Joint& j : b.joints) {
      auto [it, fresh] = joint_owner.emplace(j.name, b.name);
      if (!fresh) {
        r.Fail("bodies[" + b.name + "].joints[" + j.name + "]",
               "joint name already used in body '" + it->second + "'; joint names must be unique in a scene");
      }
    }
  }
  std::vector<std::string> sites;
  for (const Site& s : task->scene.sites) {
    std::string p = "sites[" + s.name + "]";
    if (std::find(sites.begin(), sites.end(), s.name) != sites.end()) r.Fail(p, "duplicate site name");
    if (!s.body.empty() && std::find(bodies.begin(), bodies.end(), s.body) == bodies.end()) {
      r.Fail(Child(p, "body"), "unknown body '" + s.body + "'" + DidYouMean(s.body, bodies));
    }
    sites.push_back(s.name);
  }
  for (const Placement& pl : task->placements) {
    if (std::find(bodies.begin(), bodies.end(), pl.body) == bodies.end()) {
      r.Fail("placement." + pl.body, "unknown body '" + pl.body + "'" + DidYouMean(pl.body, bodies));
    }
  }
  if (!task->observation.site.empty() && std::find(sites.begin(), sites.end(), task->observation.site) == sites.end()) {
    r.Fail("observation.site", "unknown site '" + task->observation.site + "'" + DidYouMean(task->observation.site, sites));
  }
  if (task->observation.quat_source == ObservationSpec::QuatSource::kBody &&
      std::find(bodies.begin(), bodies.end(), task->observation.quat_body) == bodies.end()) {
    r.Fail("observation.quat.body", "unknown body '" + task->observation.quat_body + "'" +
                                        DidYouMean(task->observation.quat_body, bodies));
  }
  if (!task->goal_site.empty()) {
    auto it = std::find_if(task->scene.sites.begin(), task->scene.sites.end(),
                           [&](const Site& s) { return s.name == task->goal_site; });
    if (it == task->scene.sites.end()) {
      r.Fail("goal.marker", "unknown site '" + task->goal_site + "'" + DidYouMean(task->goal_site, sites));
    } else if (!it->body.empty()) {
      r.Fail("goal.marker", "the goal marker must be a world site (body = \"\"), it is on '" + it->body + "'");
    }
  }
  // the names expressions may read
  std::vector<std::string> layout_names;
  for (const auto& v : task->random) layout_names.push_back(v.name);
  auto check_names = [&](const Expression& e, const std::string& p, const std::vector<std::string>& known) {
    for (const auto& name : e.Variables()) {
      if (std::find(known.begin(), known.end(), name) == known.end()) {
        r.Fail(p, "unknown name '" + name + "' in \"" + e.text() + "\"" + DidYouMean(name, known) +
                      " (known here: " + Join(known) + ")");
      }
    }
  };
  check_names(task->goal, "goal.position", layout_names);
  check_names(task->reject_if, "reject_if", layout_names);
  for (const Placement& pl : task->placements) check_names(pl.position, "placement." + pl.body, layout_names);
  std::vector<std::string> state_names = {"hand", "tcp", "obj", "goal"};
  check_names(task->success.point, "success.point", state_names);
  check_names(task->success.target, "success.target", state_names);
  std::vector<std::string> expert_names = {"hand", "tcp", "obj", "goal", "grip"};
  for (size_t i = 0; i < task->expert.points.size(); ++i) {
    check_names(task->expert.points[i].value, "expert.points[" + std::to_string(i) + "]", expert_names);
    expert_names.push_back(task->expert.points[i].name);
  }
  for (size_t i = 0; i < task->expert.phases.size(); ++i) {
    std::string p = "expert.phases[" + std::to_string(i) + "]";
    const ExpertPhase& ph = task->expert.phases[i];
    check_names(ph.when, p + ".when", expert_names);
    check_names(ph.target, p + ".target", expert_names);
    check_names(ph.grip, p + ".grip", expert_names);
  }
}

Expected<TaskDefinition> ReadTask(const MergedDocument& doc) {
  Reader r(doc.where, doc.file);
  const toml::table& t = doc.table;
  TaskDefinition task;
  task.source_file = doc.file;
  r.CheckKeys(t, "", {"name", "group", "instruction", "horizon", "physics", "gripper", "bodies", "sites", "random",
                      "reject_if", "placement", "goal", "observation", "success", "expert", "plan"});
  task.info.name = r.String(t, "name", "", std::nullopt);
  task.info.group = r.String(t, "group", "", std::nullopt);
  task.info.instruction = r.String(t, "instruction", "", std::nullopt);
  task.horizon = static_cast<int>(*r.Number(t, "horizon", "", 500.0));
  if (task.horizon < 1) r.Fail("horizon", "must be at least 1");
  task.scene.name = task.info.name;

  // physics and gripper
  if (const toml::table* ph = SubTable(r, t, "physics", "")) {
    r.CheckKeys(*ph, "physics", {"timestep", "substeps", "gravity"});
    task.scene.physics.timestep = *r.Number(*ph, "timestep", "physics", task.scene.physics.timestep);
    task.scene.physics.substeps = static_cast<int>(*r.Number(*ph, "substeps", "physics", task.scene.physics.substeps));
    task.scene.physics.gravity = r.Vector(*ph, "gravity", "physics", task.scene.physics.gravity);
  }
  if (const toml::table* g = SubTable(r, t, "gripper", "")) {
    r.CheckKeys(*g, "gripper", {"init", "low", "high", "weld_time_constant"});
    Gripper& gr = task.scene.gripper;
    gr.init_pos = r.Vector(*g, "init", "gripper", gr.init_pos);
    gr.weld_time_constant = *r.Number(*g, "weld_time_constant", "gripper", gr.weld_time_constant);
    if (!(gr.weld_time_constant > 0)) r.Fail("gripper.weld_time_constant", "must be > 0 (seconds)");
    gr.mocap_low = r.Vector(*g, "low", "gripper", gr.mocap_low);
    gr.mocap_high = r.Vector(*g, "high", "gripper", gr.mocap_high);
    for (size_t i = 0; i < 3; ++i) {
      if (!(gr.mocap_low[i] < gr.mocap_high[i])) r.Fail("gripper.low", "low must be below high on every axis");
      if (gr.init_pos[i] < gr.mocap_low[i] || gr.init_pos[i] > gr.mocap_high[i]) {
        r.Fail("gripper.init", "the start position must lie inside [low, high]");
      }
    }
  }

  // scene
  EachTable(r, t, "bodies", [&](const toml::table& e, const std::string& p) { task.scene.bodies.push_back(ReadBody(r, e, p)); });
  EachTable(r, t, "sites", [&](const toml::table& e, const std::string& p) { task.scene.sites.push_back(ReadSite(r, e, p)); });

  // randomisation, placement and goal
  EachTable(r, t, "random", [&](const toml::table& e, const std::string& p) {
    r.CheckKeys(e, p, {"name", "low", "high"});
    RandomVariable v;
    v.name = r.String(e, "name", p, std::nullopt);
    v.low = r.Vector(e, "low", p, std::nullopt);
    v.high = r.Vector(e, "high", p, std::nullopt);
    for (size_t i = 0; i < 3; ++i) {
      if (v.low[i] > v.high[i]) r.Fail(Child(p, "low"), "low must not exceed high");
    }
    task.random.push_back(v);
  });
  task.reject_if = r.Expr(t, "reject_if", "", "");
  if (const toml::table* pl = SubTable(r, t, "placement", "")) {
    for (const auto& [k, v] : *pl) {
      Placement p;
      p.body = std::string(k.str());
      p.position = r.Expr(*pl, p.body, "placement", std::nullopt);
      task.placements.push_back(std::move(p));
    }
  }
  if (const toml::table* g = SubTable(r, t, "goal", "")) {
    r.CheckKeys(*g, "goal", {"position", "marker"});
    task.goal = r.Expr(*g, "position", "goal", std::nullopt);
    task.goal_site = r.String(*g, "marker", "goal", "");
  } else {
    r.Fail("goal", "missing; add [goal] with position = \"<expression over the random variables>\"");
  }

  // observation, success, expert
  if (const toml::table* o = SubTable(r, t, "observation", "")) {
    ReadObservation(r, *o, &task);
  } else {
    r.Fail("observation", "missing; add [observation] with site = \"...\"");
  }
  if (const toml::table* s = SubTable(r, t, "success", "")) {
    ReadSuccess(r, *s, &task);
  } else {
    r.Fail("success", "missing; add [success] with threshold (and point, target, axes)");
  }
  // [expert] is optional: a task without one can be planned zero-shot, generated and
  // evaluated, but not collected nor shown as a few-shot example
  if (const toml::table* x = SubTable(r, t, "expert", "")) ReadExpert(r, *x, &task);
  if (const toml::table* pl = SubTable(r, t, "plan", "")) ReadPlan(r, *pl, &task);
  if (r.errors().empty()) CheckReferences(r, &task);

  if (!r.errors().empty()) {
    return InvalidArgumentError("task file " + doc.file + " has " + std::to_string(r.errors().size()) +
                                " problem" + (r.errors().size() == 1 ? "" : "s") + ":\n  " + Join(r.errors(), "\n  "));
  }
  return task;
}

}  // namespace

double UniformUnit(uint64_t bits) { return static_cast<double>(bits >> 11) * 0x1.0p-53; }

Scene TaskDefinition::BuildScene() const {
  Scene s = scene;
  s.name = info.name;
  return s;
}

Expected<EpisodeSetup> TaskDefinition::SampleEpisode(uint64_t seed) const {
  EpisodeSetup setup;
  std::mt19937_64 rng(seed);
  Environment env;
  // draw every variable, in file order, until the rejection rule (if any) accepts
  constexpr int kMaxDraws = 1000;
  bool accepted = false;
  while (!accepted && setup.draws < kMaxDraws) {
    ++setup.draws;
    setup.variables.clear();
    for (const RandomVariable& v : random) {
      Vec3 x{};
      for (size_t i = 0; i < 3; ++i) x[i] = v.low[i] + (v.high[i] - v.low[i]) * UniformUnit(rng());
      env.SetVec(v.name, x);
      setup.variables.emplace_back(v.name, x);
    }
    accepted = true;
    if (!reject_if.empty()) {
      auto reject = reject_if.EvaluateScalar(env);
      if (!reject.ok()) return reject.status().WithPrefix(source_file + ": reject_if");
      accepted = *reject == 0;
    }
  }
  if (!accepted) {
    return FailedPreconditionError(source_file + ": reject_if \"" + reject_if.text() + "\" rejected " +
                                   std::to_string(kMaxDraws) + " draws in a row; widen the random ranges or relax the rule");
  }
  // bodies, joints, goal and hand start
  for (const Placement& p : placements) {
    auto pos = p.position.EvaluateVec(env);
    if (!pos.ok()) return pos.status().WithPrefix(source_file + ": placement." + p.body);
    setup.layout.body_positions.emplace_back(p.body, *pos);
  }
  for (const Body& b : scene.bodies) {
    for (const Joint& j : b.joints) {
      if (j.type != JointType::kFree) setup.layout.joint_positions.emplace_back(j.name, j.initial);
    }
  }
  auto goal_pos = goal.EvaluateVec(env);
  if (!goal_pos.ok()) return goal_pos.status().WithPrefix(source_file + ": goal.position");
  setup.goal = *goal_pos;
  if (!goal_site.empty()) setup.layout.site_positions.emplace_back(goal_site, setup.goal);
  setup.layout.mocap = scene.gripper.init_pos;
  return setup;
}

Expected<Layout> TaskDefinition::SampleLayout(uint64_t seed) const {
  DEMOGEN_ASSIGN_OR_RETURN(EpisodeSetup setup, SampleEpisode(seed));
  return setup.layout;
}

Expected<double> TaskDefinition::SuccessDistance(const TaskState& state) const {
  Environment env;
  env.SetVec("hand", state.hand);
  env.SetVec("tcp", state.tcp);
  env.SetVec("obj", state.obj);
  env.SetVec("goal", state.goal);
  auto point = success.point.EvaluateVec(env);
  if (!point.ok()) return point.status().WithPrefix(info.name + ": success.point");
  auto target = success.target.EvaluateVec(env);
  if (!target.ok()) return target.status().WithPrefix(info.name + ": success.target");
  double sum = 0;
  for (size_t i = 0; i < 3; ++i) {
    if (success.axes[i]) sum += ((*point)[i] - (*target)[i]) * ((*point)[i] - (*target)[i]);
  }
  return std::sqrt(sum);
}

Expected<bool> TaskDefinition::IsSuccess(const TaskState& state) const {
  DEMOGEN_ASSIGN_OR_RETURN(double d, SuccessDistance(state));
  return d <= success.threshold;
}

Expected<TaskDefinition> LoadTaskText(std::string_view text, const std::string& name) {
  MergedDocument doc;
  doc.file = name;
  std::vector<std::string> stack;
  DEMOGEN_RETURN_IF_ERROR(MergeFile(name, text, &doc, &stack));
  return ReadTask(doc);
}

Expected<TaskDefinition> LoadTaskFile(const std::string& path) {
  std::string p = fs::absolute(path).lexically_normal().string();
  DEMOGEN_ASSIGN_OR_RETURN(std::string text, ReadText(p));
  return LoadTaskText(text, p);
}

}  // namespace demogen::core::tasks
