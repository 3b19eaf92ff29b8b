#include <cmath>

#include "posture/json_input.hpp"
#include "posture/motion_sequence.hpp"

namespace posture {

namespace {

MotionSpec::Kind parse_kind(const JsonField& f) {
  const std::string t = f.string();
  if (t == "joint") return MotionSpec::Kind::Joint;
  if (t == "pelvis") return MotionSpec::Kind::Pelvis;
  if (t == "contact") return MotionSpec::Kind::Contact;
  if (t == "release") return MotionSpec::Kind::Release;
  if (t == "reach") return MotionSpec::Kind::Reach;
  if (t == "torso") return MotionSpec::Kind::Torso;
  if (t == "head") return MotionSpec::Kind::Head;
  if (t == "balance") return MotionSpec::Kind::Balance;
  f.fail("unknown motion type '" + t + "'; use joint, pelvis, contact, release, reach, torso, head or balance");
}

int parse_contact(const BodyMap& body, const JsonField& f) {
  const std::string name = f.string();
  int g = body.contact_index(name);
  if (g < 0) f.fail("unknown contact '" + name + "'; use one of " + body.contact_list());
  return g;
}

void parse_shift(const JsonField& goal, MotionSpec& m) {
  if (goal.has("shift")) {
    m.shift = goal["shift"].vec2();
    m.has_shift = true;
  }
}

MotionSpec parse_motion(const Figure& figure, const BodyMap& body, const JsonField& e, double total) {
  MotionSpec m;
  m.name = e["name"].string();
  m.kind = parse_kind(e["type"]);
  m.start = e["start"].non_negative();
  m.duration = m.kind == MotionSpec::Kind::Balance ? e.number_or("duration", 0.0) : e["duration"].positive();
  if (m.start + m.duration > total + 1e-9)
    e["duration"].fail("the motion ends at " + std::to_string(m.start + m.duration) + " s, after the sequence (" +
                       std::to_string(total) + " s); shorten it or lengthen \"duration\" of the sequence");
  const bool has_goal = e.has("goal");
  static const nlohmann::json empty = nlohmann::json::object();
  JsonField goal = has_goal ? e["goal"] : JsonField(empty, e.file(), e.path() + ".goal");
  switch (m.kind) {
    case MotionSpec::Kind::Joint: {
      if (!has_goal || goal.size() == 0) e["goal"].fail("a joint motion needs {\"dof name\": value, ...}");
      for (const std::string& dof : goal.keys()) {
        int d = figure.dof_index(dof);
        if (d < 0) goal[dof].fail("no DOF '" + dof + "' in the figure");
        double v = goal[dof].number();
        if (v < figure.q_min()[d] - 1e-9 || v > figure.q_max()[d] + 1e-9)
          goal[dof].fail("outside the joint limits [" + std::to_string(figure.q_min()[d]) + ", " +
                         std::to_string(figure.q_max()[d]) + "] rad; use a value inside them");
        m.dofs[d] = v;
      }
      break;
    }
    case MotionSpec::Kind::Pelvis:
      if (goal.has("height")) m.height = goal["height"].number();
      m.on_seat = goal.string_or("on", "floor") == "seat";
      if (goal.has("pitch")) m.pitch = goal["pitch"].number();
      if (goal.has("roll")) m.roll = goal["roll"].number();
      parse_shift(goal, m);
      m.release_position = e.boolean_or("release_position", true);
      break;
    case MotionSpec::Kind::Contact:
      m.group = parse_contact(body, e["contact"]);
      m.surface = goal.string_or("on", "floor");
      if (m.surface != "floor" && m.surface != "seat") goal["on"].fail("expected \"floor\" or \"seat\"");
      m.to_seat_centre = goal.boolean_or("over_seat", false);
      m.near_pelvis = goal.boolean_or("near_pelvis", false);
      if (m.near_pelvis && !goal.has("shift")) goal.fail("\"near_pelvis\" needs \"shift\": [forward, left] from the pelvis");
      parse_shift(goal, m);
      m.lift = e.number_or("lift", 0.0);
      m.unload = e.number_or("unload", 0.3);
      if (m.unload < 0 || m.unload >= 1) e["unload"].fail("must be in [0, 1): the share of the motion spent unloading");
      m.follow_com = e.boolean_or("follow_com", false);
      break;
    case MotionSpec::Kind::Release:
      m.group = parse_contact(body, e["contact"]);
      m.follow_com = e.boolean_or("follow_com", false);
      m.fade_hold = e.boolean_or("fade_hold", false);
      break;
    case MotionSpec::Kind::Reach: {
      const std::string arm = e["arm"].string();
      if (arm != "left" && arm != "right") e["arm"].fail("expected \"left\" or \"right\"");
      m.arm = arm == "left" ? 0 : 1;
      m.control = e.string_or("control", "hold relative location");
      if (m.control != "hold global location" && m.control != "hold relative location" && m.control != "release")
        e["control"].fail("expected \"hold global location\", \"hold relative location\" or \"release\"");
      m.effector = e.string_or("effector", "palm");
      if (m.effector != "palm" && m.effector != "lower arm" && m.effector != "attached object")
        e["effector"].fail("expected \"palm\", \"lower arm\" or \"attached object\"");
      if (m.effector == "attached object") m.object_offset = e["object_offset"].vec3();
      m.joints = e.string_or("joints", "to shoulder");
      if (m.joints != "to shoulder" && m.joints != "to waist") e["joints"].fail("expected \"to shoulder\" or \"to waist\"");
      m.point = goal["point"].vec3();
      break;
    }
    case MotionSpec::Kind::Torso:
    case MotionSpec::Kind::Head:
      if (goal.has("pitch")) m.pitch = goal["pitch"].number();
      if (goal.has("roll")) m.roll = goal["roll"].number();
      if (goal.has("yaw")) m.yaw = goal["yaw"].number();
      m.release_after = e.boolean_or("release_after", false);
      break;
    case MotionSpec::Kind::Balance:
      m.balance = e.boolean_or("enabled", true);
      if (e.has("margin")) m.margin = e["margin"].non_negative();
      break;
  }
  return m;
}

}  // namespace

MotionSequence load_motion_sequence(const Figure& figure, const BodyMap& body, const std::string& path) {
  nlohmann::json doc = read_json_file(path);
  JsonField root(doc, path);
  if (root.has("format") && root["format"].string() != "posture-motion-sequence")
    root["format"].fail("expected \"posture-motion-sequence\"");
  MotionSequence s;
  s.file = path;
  s.arc = root["arc"].string();
  s.from = root["from"].string();
  s.to = root["to"].string();
  s.duration = root["duration"].positive();
  JsonField motions = root["motions"];
  if (!motions.is_array() || motions.size() == 0) motions.fail("expected a non-empty array of motions");
  for (std::size_t i = 0; i < motions.size(); ++i) s.motions.push_back(parse_motion(figure, body, motions[i], s.duration));
  return s;
}

}  // namespace posture
