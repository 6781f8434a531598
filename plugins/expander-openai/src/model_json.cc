// expander-openai: the JSON a model reads and writes (see model_json.h).
#include "model_json.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <utility>
#include <vector>

#include "demogen/kinematics.h"
#include "demogen/plan.h"

namespace demogen::expander_openai {
namespace {

using nlohmann::json;

// a world pose: position and unit quaternion (w, x, y, z)
struct WorldPose {
  Vec3 pos{0, 0, 0};
  Quat quat{1, 0, 0, 0};
};

Quat Normalized(const Quat& q) {
  double n = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  if (!(n > 0) || !std::isfinite(n)) return {1, 0, 0, 0};
  return {q[0] / n, q[1] / n, q[2] / n, q[3] / n};
}



WorldPose Compose(const WorldPose& parent, const Pose& local) {
  WorldPose out;
  Vec3 r = Rotate(parent.quat, local.pos);
  out.pos = {parent.pos[0] + r[0], parent.pos[1] + r[1], parent.pos[2] + r[2]};
  out.quat = Normalized(Multiply(parent.quat, Normalized(local.quat)));
  return out;
}

double Round(double v) {
  double r = std::round(v * 1000.0) / 1000.0;
  return r == 0 ? 0.0 : r;  // no "-0"
}

json Rounded(const Vec3& v) { return json::array({Round(v[0]), Round(v[1]), Round(v[2])}); }

const char* JointTypeName(JointType type) {
  switch (type) {
    case JointType::kFree: return "free";
    case JointType::kHinge: return "hinge";
    case JointType::kSlide: return "slide";
  }
  return "unknown";
}

std::string TypeName(const json& v) { return v.type_name(); }

// a required or optional array of strings; `non_empty`: the array must hold one or more
Status ReadStringList(const json& object, const char* field, bool required, bool non_empty,
                      std::vector<std::string>* out) {
  auto it = object.find(field);
  if (it == object.end() || it->is_null()) {
    if (required) return InvalidArgumentError(std::string("field '") + field + "' is missing");
    return OkStatus();
  }
  if (!it->is_array()) {
    return InvalidArgumentError(std::string("field '") + field + "' must be an array of strings, not " +
                                TypeName(*it));
  }
  for (size_t i = 0; i < it->size(); ++i) {
    const json& item = (*it)[i];
    if (!item.is_string() || item.get<std::string>().empty()) {
      return InvalidArgumentError(std::string("field '") + field + "'[" + std::to_string(i) +
                                  "] must be a non-empty string, not " +
                                  (item.is_string() ? std::string("\"\"") : TypeName(item)));
    }
    out->push_back(item.get<std::string>());
  }
  if (non_empty && out->empty()) {
    return InvalidArgumentError(std::string("field '") + field + "' is empty; name at least one");
  }
  return OkStatus();
}

// an optional finite number; `where` names it in errors
Status ReadNumber(const json& step, const char* field, const std::string& where, double* out) {
  auto it = step.find(field);
  if (it == step.end()) return OkStatus();
  if (!it->is_number()) {
    return InvalidArgumentError(where + "." + field + " must be a number, not " + TypeName(*it));
  }
  double v = it->get<double>();
  if (!std::isfinite(v)) return InvalidArgumentError(where + "." + field + " is not finite");
  *out = v;
  return OkStatus();
}

std::string NameList(const std::set<std::string>& names, size_t limit = 24) {
  std::string out;
  size_t n = 0;
  for (const std::string& name : names) {
    if (n++ == limit) {
      out += ", ... (" + std::to_string(names.size()) + " in all)";
      break;
    }
    out += (out.empty() ? "" : ", ") + name;
  }
  return out.empty() ? "(none)" : out;
}

Expected<PlanStep> ParseStep(const json& step, size_t index, const std::set<std::string>* entities,
                             const std::string& scene_name) {
  std::string where = "steps[" + std::to_string(index) + "]";
  if (!step.is_object()) return InvalidArgumentError(where + " must be an object, not " + TypeName(step));
  PlanStep out;

  // the primitive, from the one list
  auto primitive = step.find("primitive");
  if (primitive == step.end()) return InvalidArgumentError(where + ".primitive is missing");
  if (!primitive->is_string()) {
    return InvalidArgumentError(where + ".primitive must be a string, not " + TypeName(*primitive));
  }
  out.primitive = primitive->get<std::string>();
  if (FindPlanPrimitive(out.primitive) == nullptr) {
    return InvalidArgumentError(where + ".primitive \"" + out.primitive +
                                "\" is not a known primitive; allowed: " + PlanPrimitiveNames());
  }

  // the entity: "" or a body or site of the scene
  auto entity = step.find("entity");
  if (entity != step.end() && !entity->is_null()) {
    if (!entity->is_string()) {
      return InvalidArgumentError(where + ".entity must be a string, not " + TypeName(*entity));
    }
    out.entity = entity->get<std::string>();
  }
  if (entities != nullptr && !out.entity.empty() && entities->count(out.entity) == 0) {
    return InvalidArgumentError(where + ".entity \"" + out.entity + "\" is not a body or site of scene '" +
                                scene_name + "'; it has: " + NameList(*entities));
  }

  // the offset: three finite numbers
  auto offset = step.find("offset");
  if (offset != step.end() && !offset->is_null()) {
    if (!offset->is_array() || offset->size() != 3) {
      return InvalidArgumentError(where + ".offset must be an array of 3 numbers [dx, dy, dz]");
    }
    for (size_t i = 0; i < 3; ++i) {
      const json& v = (*offset)[i];
      if (!v.is_number()) {
        return InvalidArgumentError(where + ".offset[" + std::to_string(i) + "] must be a number, not " +
                                    TypeName(v));
      }
      out.offset[i] = v.get<double>();
      if (!std::isfinite(out.offset[i])) {
        return InvalidArgumentError(where + ".offset[" + std::to_string(i) + "] is not finite");
      }
    }
  }

  // the numbers of the step
  DEMOGEN_RETURN_IF_ERROR(ReadNumber(step, "gripper", where, &out.gripper));
  if (out.gripper < -1 || out.gripper > 1) {
    char shown[32];
    std::snprintf(shown, sizeof shown, "%g", out.gripper);
    return InvalidArgumentError(where + ".gripper = " + shown +
                                " is outside [-1, 1] (-1 open, 1 closed)");
  }
  DEMOGEN_RETURN_IF_ERROR(ReadNumber(step, "gain", where, &out.gain));
  if (!(out.gain > 0)) return InvalidArgumentError(where + ".gain must be > 0");
  DEMOGEN_RETURN_IF_ERROR(ReadNumber(step, "tolerance", where, &out.tolerance));
  if (!(out.tolerance > 0)) return InvalidArgumentError(where + ".tolerance must be > 0");
  auto max_steps = step.find("max_steps");
  if (max_steps != step.end()) {
    double v = 0;
    DEMOGEN_RETURN_IF_ERROR(ReadNumber(step, "max_steps", where, &v));
    if (v != std::floor(v) || v < 1 || v > std::numeric_limits<int>::max()) {
      return InvalidArgumentError(where + ".max_steps must be a whole number >= 1");
    }
    out.max_steps = static_cast<int>(v);
  }
  auto purpose = step.find("purpose");
  if (purpose != step.end() && !purpose->is_null()) {
    if (!purpose->is_string()) return InvalidArgumentError(where + ".purpose must be a string, not " + TypeName(*purpose));
    out.purpose = purpose->get<std::string>();
  }
  return out;
}

}  // namespace

std::string Dump(const json& value) { return value.dump(-1, ' ', false, json::error_handler_t::replace); }

std::string JsonErrorText(const json::exception& error) {
  std::string text = error.what();
  if (text.rfind("[json.exception.", 0) == 0 && text.find("] ") != std::string::npos) {
    text = text.substr(text.find("] ") + 2);
  }
  return text.size() > 160 ? text.substr(0, 160) + "..." : text;
}

std::string Quote(const std::string& text, size_t limit) {
  std::string cut = text.size() > limit ? text.substr(0, limit) : text;
  std::string quoted = Dump(json(cut));
  if (text.size() > limit) quoted += "... (" + std::to_string(text.size()) + " characters)";
  return quoted;
}

Expected<json> ParseReplyObject(const std::string& content) {
  // the inside of a ``` fence when there is one (its first line may name the language)
  std::string text = content;
  size_t fence = text.find("```");
  if (fence != std::string::npos) {
    size_t start = text.find('\n', fence);
    size_t end = start == std::string::npos ? std::string::npos : text.find("```", start);
    if (end == std::string::npos) return InvalidArgumentError("the reply opens a ``` fence it never closes");
    text = text.substr(start + 1, end - start - 1);
  }
  if (text.find_first_not_of(" \t\r\n") == std::string::npos) {
    return InvalidArgumentError("the reply is empty");
  }
  json parsed;
  try {
    parsed = json::parse(text);
  } catch (const json::exception& e) {
    return InvalidArgumentError("the reply is not valid JSON (" + JsonErrorText(e) + ")");
  }
  if (!parsed.is_object()) {
    return InvalidArgumentError("the reply is JSON but not an object (it is " + TypeName(parsed) + ")");
  }
  return parsed;
}

Expected<ExpandedPrompt> ParseExpansion(const json& object, const std::string& instruction) {
  ExpandedPrompt out;
  out.instruction = instruction;
  auto expanded = object.find("expanded");
  if (expanded == object.end() || expanded->is_null()) return InvalidArgumentError("field 'expanded' is missing");
  if (!expanded->is_string() || expanded->get<std::string>().find_first_not_of(" \t\r\n") == std::string::npos) {
    return InvalidArgumentError("field 'expanded' must be a non-empty string, not " +
                                (expanded->is_string() ? std::string("a blank one") : TypeName(*expanded)));
  }
  out.text = expanded->get<std::string>();
  DEMOGEN_RETURN_IF_ERROR(ReadStringList(object, "objects", true, true, &out.objects));
  DEMOGEN_RETURN_IF_ERROR(ReadStringList(object, "actions", true, true, &out.actions));
  DEMOGEN_RETURN_IF_ERROR(ReadStringList(object, "context", false, false, &out.context));
  auto task = object.find("task");
  if (task != object.end() && !task->is_null()) {
    if (!task->is_string()) return InvalidArgumentError("field 'task' must be a string, not " + TypeName(*task));
    out.task = task->get<std::string>();
  }
  return out;
}

Expected<MotionPlan> ParsePlan(const json& object, const std::set<std::string>* entities,
                               const std::string& scene_name) {
  MotionPlan out;
  auto steps = object.find("steps");
  if (steps == object.end() || steps->is_null()) return InvalidArgumentError("field 'steps' is missing");
  if (!steps->is_array()) {
    return InvalidArgumentError("field 'steps' must be an array of step objects, not " + TypeName(*steps));
  }
  if (steps->empty()) return InvalidArgumentError("field 'steps' is empty; a plan needs at least one step");
  for (size_t i = 0; i < steps->size(); ++i) {
    DEMOGEN_ASSIGN_OR_RETURN(PlanStep step, ParseStep((*steps)[i], i, entities, scene_name));
    out.steps.push_back(std::move(step));
  }
  for (const char* field : {"rationale", "task"}) {
    auto it = object.find(field);
    if (it == object.end() || it->is_null()) continue;
    if (!it->is_string()) {
      return InvalidArgumentError(std::string("field '") + field + "' must be a string, not " + TypeName(*it));
    }
    (std::string(field) == "task" ? out.task : out.rationale) = it->get<std::string>();
  }
  return out;
}

json ExpansionToJson(const ExpandedPrompt& prompt) {
  return {{"expanded", prompt.text},
          {"objects", prompt.objects},
          {"actions", prompt.actions},
          {"context", prompt.context}};
}

json PlanToJson(const MotionPlan& plan) {
  json steps = json::array();
  for (const PlanStep& s : plan.steps) {
    steps.push_back({{"primitive", s.primitive},
                     {"entity", s.entity},
                     {"offset", {s.offset[0], s.offset[1], s.offset[2]}},
                     {"gripper", s.gripper},
                     {"gain", s.gain},
                     {"tolerance", s.tolerance},
                     {"max_steps", s.max_steps}});
    if (!s.purpose.empty()) steps.back()["purpose"] = s.purpose;
  }
  return {{"steps", steps}, {"rationale", plan.rationale}};
}

json DescribeScene(const Scene& scene) {
  json bodies = json::array();
  std::map<std::string, WorldPose> world;
  for (const Body& body : scene.bodies) {
    // the body's world pose, through its parent (parents come first)
    WorldPose parent;
    if (auto it = world.find(body.parent); it != world.end()) parent = it->second;
    WorldPose pose = Compose(parent, body.pose);
    world[body.name] = pose;

    json b = {{"name", body.name}};
    if (!body.parent.empty()) b["parent"] = body.parent;
    b["pos"] = Rounded(pose.pos);

    // the world box around the visible geoms
    bool any = false;
    Vec3 lo{}, hi{};
    for (const Geom& g : body.geoms) {
      if (!g.visible) continue;
      WorldPose gp = Compose(pose, g.pose);
      Vec3 half = HalfExtents(g);
      Vec3 axes[3] = {Rotate(gp.quat, {1, 0, 0}), Rotate(gp.quat, {0, 1, 0}), Rotate(gp.quat, {0, 0, 1})};
      for (int i = 0; i < 3; ++i) {
        double extent = 0;
        for (int j = 0; j < 3; ++j) extent += std::abs(axes[j][i]) * half[j];
        double a = gp.pos[i] - extent, c = gp.pos[i] + extent;
        lo[i] = any ? std::min(lo[i], a) : a;
        hi[i] = any ? std::max(hi[i], c) : c;
      }
      any = true;
    }
    if (any) b["bounds"] = {{"min", Rounded(lo)}, {"max", Rounded(hi)}};

    // joints with world axes
    json joints = json::array();
    for (const Joint& j : body.joints) {
      json jj = {{"name", j.name}, {"type", JointTypeName(j.type)}};
      if (j.type != JointType::kFree) jj["axis"] = Rounded(Rotate(pose.quat, j.axis));
      if (j.limited) jj["range"] = {Round(j.lower), Round(j.upper)};
      joints.push_back(std::move(jj));
    }
    if (!joints.empty()) b["joints"] = std::move(joints);
    bodies.push_back(std::move(b));
  }

  // sites in world coordinates
  json sites = json::array();
  for (const Site& site : scene.sites) {
    WorldPose body;
    if (auto it = world.find(site.body); it != world.end()) body = it->second;
    Pose local;
    local.pos = site.pos;
    sites.push_back({{"name", site.name}, {"pos", Rounded(Compose(body, local).pos)}});
  }
  return {{"name", scene.name},
          {"hand", Rounded(scene.gripper.init_pos)},
          {"workspace", {{"low", Rounded(scene.gripper.mocap_low)}, {"high", Rounded(scene.gripper.mocap_high)}}},
          {"bodies", std::move(bodies)},
          {"sites", std::move(sites)}};
}

std::set<std::string> EntityNames(const json& scene_description) {
  std::set<std::string> names;
  for (const char* list : {"bodies", "sites"}) {
    auto it = scene_description.find(list);
    if (it == scene_description.end() || !it->is_array()) continue;
    for (const json& item : *it) {
      if (item.is_object() && item.contains("name") && item["name"].is_string()) {
        names.insert(item["name"].get<std::string>());
      }
    }
  }
  return names;
}

}  // namespace demogen::expander_openai
