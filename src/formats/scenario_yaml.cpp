#include "formtune/formats/scenario_yaml.hpp"

#include <cmath>
#include <filesystem>
#include <numbers>
#include <sstream>

#include "formtune/formats/atomic_file.hpp"
#include "formtune/models/number_text.hpp"
#include "formtune/models/presets.hpp"
#include "formtune/formats/controller_file.hpp"
#include "formtune/formats/waypoint_file.hpp"

namespace formtune {

namespace {

std::string cascade_list() {
  std::string list;
  for (auto n : kCascadeNames) list += (list.empty() ? "" : ", ") + std::string(n);
  return list;
}

void parse_robot(const YamlReader& r, const YAML::Node& node, const std::filesystem::path& base_dir,
                 RobotConfig& robot, std::optional<double>& file_delay_s) {
  const std::string path = "robot";
  r.expect_map(node, path, {"a", "phi", "phi_model", "saturation", "delay"});
  robot.a_m = r.positive(r.required(node, path, "a"), "robot.a");
  robot.phi = read_phi_or_robot_file(r, r.required(node, path, "phi"), "robot.phi", base_dir,
                                     &file_delay_s);
  robot.phi_model = node["phi_model"]
                        ? read_phi_or_robot_file(r, node["phi_model"], "robot.phi_model", base_dir)
                        : robot.phi;
  if (const YAML::Node sat = node["saturation"]) {
    r.expect_map(sat, "robot.saturation", {"u_max", "w_max"});
    Saturation s;
    s.u_max = r.positive(r.required(sat, "robot.saturation", "u_max"), "robot.saturation.u_max");
    s.w_max = r.positive(r.required(sat, "robot.saturation", "w_max"), "robot.saturation.w_max");
    robot.saturation = s;
  }
  if (node["delay"]) robot.delay_s = r.non_negative(node["delay"], "robot.delay");
}

/// An inline waypoint column `reference.<key>`: a list of finite numbers
/// (at most kMaxWaypointRows), or empty when the key is absent.
std::vector<double> waypoint_list(const YamlReader& r, const YAML::Node& node, const char* key) {
  const std::string path = key_path("reference", key);
  const YAML::Node list = node[key];
  if (!list) return {};
  if (!list.IsSequence()) r.fail(path, "expected a list of numbers, got " + describe_node(list));
  if (list.size() > kMaxWaypointRows)
    r.fail(path, "expected at most " + std::to_string(kMaxWaypointRows) + " rows, got " +
                     std::to_string(list.size()));
  std::vector<double> values;
  values.reserve(list.size());
  for (std::size_t i = 0; i < list.size(); ++i) {
    const std::string item = index_path(path, i);
    const double v = r.number(list[i], item);
    if (!std::isfinite(v)) r.fail(item, "expected a finite number, got " + describe_node(list[i]));
    values.push_back(v);
  }
  return values;
}

/// type waypoints (docs/formats.md §1): the rows from `file` (relative to
/// the scenario's directory) or from the lists t, x, y, theta; timed by `speed`
/// when there is no t.
void parse_waypoints(const YamlReader& r, const YAML::Node& node,
                     const std::filesystem::path& base_dir, ReferenceSpec& ref) {
  const std::string path = "reference";
  r.expect_map(node, path,
               {"type", "file", "t", "x", "y", "theta", "speed", "d1", "d2", "beta", "shape",
                "shape_changes"});
  std::optional<double> speed;
  if (node["speed"]) speed = r.positive(node["speed"], "reference.speed");
  WaypointRows rows;
  if (const YAML::Node file = node["file"]) {
    for (const char* key : {"t", "x", "y"})
      if (node[key])
        r.fail(key_path(path, key), "expected the rows in reference.file or in lists, not both");
    if (node["theta"] && node["theta"].IsSequence())
      r.fail("reference.theta",
             "expected 'tangent' or a number with reference.file (theta rows go in the file's "
             "theta column)");
    ref.waypoints_file = path_beside(r.string(file, "reference.file"), base_dir);
    try {
      rows = read_waypoint_file(ref.waypoints_file);
    } catch (const InputError& e) {
      r.fail("reference.file", e.what());
    }
    if (!rows.theta.empty() && node["theta"])
      r.fail("reference.theta", "expected no theta key: the file's theta column sets the heading");
  } else {
    rows.source = r.qualify(path);
    rows.x = waypoint_list(r, node, "x");
    rows.y = waypoint_list(r, node, "y");
    rows.t = waypoint_list(r, node, "t");
    if (node["theta"] && node["theta"].IsSequence()) rows.theta = waypoint_list(r, node, "theta");
    if (!node["x"] || !node["y"])
      r.fail(path, "expected reference.file, or the lists x and y (with t, or with speed)");
    ref.waypoints_file.clear();
  }
  try {
    ref.waypoints = make_waypoint_path(rows, speed);
  } catch (const InputError& e) {
    // The message starts with the rows' source: the file, or for inline rows
    // the key path (which fail() would repeat).
    if (node["file"]) r.fail("reference.file", e.what());
    throw InputError(r.label() + ": " + e.what());
  }
  ref.waypoints_speed_m_per_s = speed.value_or(0.0);
}

/// At most this many shape changes in one reference (a bound on the loop
/// that reads them; a run holds a few).
constexpr std::size_t kMaxShapeChanges = 10000;

/// A formation shape: a list of [x, y] points, 2 to kMaxRobots of them.
FormationShape parse_shape(const YamlReader& r, const YAML::Node& node, const std::string& path) {
  if (!node.IsSequence() || node.size() < 2)
    r.fail(path, "expected a list of at least 2 points [x, y] (one per robot), got " +
                     describe_node(node));
  if (node.size() > static_cast<std::size_t>(kMaxRobots))
    r.fail(path, "expected at most " + std::to_string(kMaxRobots) + " points, got " +
                     std::to_string(node.size()));
  FormationShape shape;
  for (std::size_t i = 0; i < node.size(); ++i) {
    const Eigen::VectorXd p = r.numbers(node[i], index_path(path, i), 2);
    shape.points.push_back({p(0), p(1)});
  }
  return shape;
}

void parse_reference(const YamlReader& r, const YAML::Node& node,
                     const std::filesystem::path& base_dir, ReferenceSpec& ref) {
  const std::string path = "reference";
  // A map with known keys first (a scalar or a list has no "type" to look up);
  // the keys of its type are checked below.
  r.expect_map(node, path,
               {"type", "center", "radius", "rate", "start", "direction", "speed", "file", "t", "x",
                "y", "d1", "d2", "beta", "shape", "shape_changes", "theta"});
  ref.type = PathType::kCircle;
  ref.waypoints.reset();
  if (const YAML::Node type = node["type"]) {
    const std::string t = r.string(type, "reference.type");
    if (t == "circle")
      ref.type = PathType::kCircle;
    else if (t == "lemniscate")
      ref.type = PathType::kLemniscate;
    else if (t == "line")
      ref.type = PathType::kLine;
    else if (t == "waypoints")
      ref.type = PathType::kWaypoints;
    else
      r.fail("reference.type",
             "expected circle, lemniscate, line or waypoints, got " + describe_node(type));
  }
  if (ref.type == PathType::kWaypoints) {
    parse_waypoints(r, node, base_dir, ref);
  } else if (ref.type == PathType::kLine) {
    // docs/formats.md §1: a straight run from `start` along `direction` at `speed`.
    r.expect_map(node, path,
                 {"type", "start", "direction", "speed", "d1", "d2", "beta", "shape",
                  "shape_changes", "theta"});
    const Eigen::VectorXd x0 = r.numbers(r.required(node, path, "start"), "reference.start", 2);
    ref.line_x0_m = x0(0);
    ref.line_y0_m = x0(1);
    const YAML::Node direction = r.required(node, path, "direction");
    const Eigen::VectorXd d = r.numbers(direction, "reference.direction", 2);
    const double norm = std::hypot(d(0), d(1));
    if (!(norm > 0.0) || !std::isfinite(norm))
      r.fail("reference.direction",
             "expected a non-zero vector [dx, dy], got " + describe_node(direction));
    ref.line_ux = d(0) / norm;
    ref.line_uy = d(1) / norm;
    ref.line_speed_m_per_s = r.positive(r.required(node, path, "speed"), "reference.speed");
  } else {
    r.expect_map(node, path,
                 {"type", "center", "radius", "rate", "d1", "d2", "beta", "shape", "shape_changes",
                  "theta"});
    const Eigen::VectorXd c = r.numbers(r.required(node, path, "center"), "reference.center", 2);
    ref.center_x_m = c(0);
    ref.center_y_m = c(1);
    ref.radius_m = r.positive(r.required(node, path, "radius"), "reference.radius");
    ref.rate_rad_per_s = r.number(r.required(node, path, "rate"), "reference.rate");
  }
  ref.shape.reset();
  if (const YAML::Node shape = node["shape"]) {
    // The virtual structure of N robots (docs/model.md §2.7, §3.6, §3.8).
    for (const char* key : {"d1", "d2", "beta"})
      if (node[key])
        r.fail(key_path(path, key), std::string("expected no ") + key +
                                        " with reference.shape (the shape's points set the "
                                        "formation; d1, d2, beta are the triangle's)");
    auto shapes = std::make_shared<FormationShapes>();
    shapes->initial = parse_shape(r, shape, "reference.shape");
    if (const YAML::Node changes = node["shape_changes"]) {
      if (!changes.IsSequence())
        r.fail("reference.shape_changes",
               "expected a list of {time, duration, shape}, got " + describe_node(changes));
      if (changes.size() > kMaxShapeChanges)
        r.fail("reference.shape_changes", "expected at most " + std::to_string(kMaxShapeChanges) +
                                              " changes, got " + std::to_string(changes.size()));
      for (std::size_t k = 0; k < changes.size(); ++k) {
        const std::string p = index_path("reference.shape_changes", k);
        const YAML::Node c = changes[k];
        r.expect_map(c, p, {"time", "duration", "shape"});
        ShapeChange change;
        change.time_s = r.number(r.required(c, p, "time"), key_path(p, "time"));
        change.duration_s = r.number(r.required(c, p, "duration"), key_path(p, "duration"));
        change.shape = parse_shape(r, r.required(c, p, "shape"), key_path(p, "shape"));
        shapes->changes.push_back(std::move(change));
      }
    }
    if (const std::string problem = shapes->problem(); !problem.empty()) {
      const std::size_t colon = problem.find(": ");
      r.fail(problem.substr(0, colon), problem.substr(colon + 2));
    }
    ref.shape = std::move(shapes);
  } else {
    if (node["shape_changes"])
      r.fail("reference.shape_changes",
             "expected reference.shape with it (the shape to start from)");
    ref.d1_m = r.positive(r.required(node, path, "d1"), "reference.d1");
    ref.d2_m = r.positive(r.required(node, path, "d2"), "reference.d2");
    const YAML::Node beta = r.required(node, path, "beta");
    ref.beta_rad = r.number(beta, "reference.beta");
    if (!(ref.beta_rad > 0.0 && ref.beta_rad < std::numbers::pi))
      r.fail("reference.beta", "expected a number in (0, pi), got " + describe_node(beta));
  }
  ref.theta_tangent = true;
  if (ref.type == PathType::kWaypoints && ref.waypoints->has_theta()) {
    ref.theta_tangent = false;  // the theta rows set the heading
  } else if (const YAML::Node theta = node["theta"]) {
    if (theta.IsScalar() && theta.Scalar() == "tangent") {
      ref.theta_tangent = true;
    } else {
      double v = 0.0;
      try {
        v = r.number(theta, "reference.theta");
      } catch (const InputError&) {
        r.fail("reference.theta", "expected 'tangent' or a number, got " + describe_node(theta));
      }
      ref.theta_tangent = false;
      ref.theta_const_rad = v;
    }
  }
  if ((ref.type == PathType::kCircle || ref.type == PathType::kLemniscate) && ref.theta_tangent &&
      ref.rate_rad_per_s == 0.0)
    r.fail("reference.rate", "expected a nonzero number with theta: tangent, got 0");
}

/// The robots' initial states: exactly 3 for the triangle, one per point of
/// the shape for the virtual structure (`robots`).
void parse_initial(const YamlReader& r, const YAML::Node& node, int robots, bool shape,
                   std::vector<RobotState>& init) {
  if (!node.IsSequence() || static_cast<int>(node.size()) != robots)
    r.fail("initial", shape ? "expected a list of " + std::to_string(robots) +
                                  " robots (one per point of reference.shape), got " +
                                  describe_node(node)
                            : "expected a list of exactly 3 robots, got " + describe_node(node) +
                                  " (reference.shape gives a formation of any N robots)");
  init.assign(static_cast<std::size_t>(robots), RobotState::Zero());
  for (std::size_t i = 0; i < init.size(); ++i) {
    const std::string path = index_path("initial", i);
    const YAML::Node robot = node[i];
    r.expect_map(robot, path, {"x", "y", "psi", "u", "w"});
    init[i](0) = r.number(r.required(robot, path, "x"), key_path(path, "x"));
    init[i](1) = r.number(r.required(robot, path, "y"), key_path(path, "y"));
    init[i](2) = r.number(r.required(robot, path, "psi"), key_path(path, "psi"));
    init[i](3) = robot["u"] ? r.number(robot["u"], key_path(path, "u")) : 0.0;
    init[i](4) = robot["w"] ? r.number(robot["w"], key_path(path, "w")) : 0.0;
  }
}

void parse_simulation(const YamlReader& r, const YAML::Node& node, SimulationSettings& sim) {
  const std::string path = "simulation";
  r.expect_map(node, path, {"duration", "sample_time", "rtol", "atol", "divergence"});
  sim.duration_s = r.positive(r.required(node, path, "duration"), "simulation.duration");
  sim.sample_time_s.reset();
  if (node["sample_time"])
    sim.sample_time_s = r.positive(node["sample_time"], "simulation.sample_time");
  if (node["rtol"]) sim.rtol = r.positive(node["rtol"], "simulation.rtol");
  if (node["atol"]) sim.atol = r.positive(node["atol"], "simulation.atol");
  if (const YAML::Node d = node["divergence"]) {
    r.expect_map(d, "simulation.divergence", {"max_speed", "max_command"});
    if (d["max_speed"])
      sim.max_speed = r.positive(d["max_speed"], "simulation.divergence.max_speed");
    if (d["max_command"])
      sim.max_command = r.positive(d["max_command"], "simulation.divergence.max_command");
  }
}

void parse_disturbance(const YamlReader& r, const YAML::Node& node, Disturbance& d) {
  const std::string path = "disturbance";
  r.expect_map(node, path, {"time", "factor"});
  d.time_s = r.non_negative(r.required(node, path, "time"), "disturbance.time");
  const YAML::Node factor = r.required(node, path, "factor");
  if (factor.IsSequence()) {
    d.factor = r.numbers(factor, "disturbance.factor", 6);
    if (!(d.factor(0) > 0.0) || !(d.factor(1) > 0.0))
      r.fail("disturbance.factor", "expected the factors of phi1 and phi2 > 0");
  } else {
    if (!factor.IsScalar())
      r.fail("disturbance.factor",
             "expected a number > 0 or a list of 6 numbers, got " + describe_node(factor));
    d.factor = Phi::Constant(r.positive(factor, "disturbance.factor"));
  }
}

}  // namespace

CascadeKind parse_cascade(const std::string& name, const std::string& path,
                          const YamlReader& reader) {
  const auto kind = parse_cascade_name(name);
  if (!kind) reader.fail(path, "expected one of " + cascade_list() + ", got '" + name + "'");
  return *kind;
}

void parse_gains(const YAML::Node& node, const std::string& path, const YamlReader& r,
                 Gains& gains) {
  std::vector<std::string> allowed;
  for (const auto& info : kGainInfo) allowed.emplace_back(info.name);
  allowed.emplace_back("switch");
  r.expect_map(node, path, allowed);
  for_each_gain(gains, [&](const GainInfo& info, auto& member) {
    const YAML::Node value = node[std::string(info.name)];
    if (!value) return;
    const std::string p = key_path(path, std::string(info.name));
    const int size = info.size_for(gains.formation_size());
    if (info.per_formation_variable() && size != kTriangle && value.IsSequence() &&
        static_cast<int>(value.size()) != size)
      r.fail(p, "expected a number or a list of " + std::to_string(size) + " numbers (2N for " +
                    std::to_string(size / 2) + " robots), got " + describe_node(value));
    const Eigen::VectorXd v = r.number_or_numbers(value, p, size);
    for (int i = 0; i < size; ++i)
      if (!(v(i) > 0.0))
        r.fail(
            size > 1 && value.IsSequence() ? index_path(p, i) : p,
            "expected a number > 0, got " + describe_node(value.IsSequence() ? value[i] : value));
    for (int i = 0; i < size; ++i) member(i) = v(i);
  });
  if (const YAML::Node sw = node["switch"]) {
    const std::string name = r.string(sw, key_path(path, "switch"));
    const auto f = parse_switch_function(name);
    if (!f)
      r.fail(key_path(path, "switch"), "expected sigmoid, tanh, sat or sign, got '" + name + "'");
    gains.switch_function = *f;
  }
}

namespace {

/// controller: {from: FILE} (docs/formats.md §1, §6): the file's cascade and
/// gains; its a, phi_model, saturation and sample_time must agree with what
/// the scenario says itself, and fill in what it does not say.
void apply_controller_file(const YamlReader& r, const YAML::Node& root, const std::string& from,
                           Scenario& s) {
  const ControllerFile c = load_controller_file(from);
  const YAML::Node robot = root["robot"];
  s.controller.kind = c.config.kind;
  s.controller.gains = c.config.gains;
  s.controller.anti_windup = c.config.anti_windup;
  if (s.robot.a_m != c.config.a_m)
    r.fail("robot.a", "expected " + number_text(c.config.a_m) + ", the a of the controller file " +
                          from + ", got " + number_text(s.robot.a_m));
  if (!robot["phi_model"])
    s.robot.phi_model = c.config.phi_model;
  else if (s.robot.phi_model != c.config.phi_model)
    r.fail("robot.phi_model", "expected no phi_model or the one of the controller file " + from +
                                  ", got a different one");
  if (!robot["saturation"]) {
    if (c.config.saturate) s.robot.saturation = c.config.saturation;
  } else if (!c.config.saturate || s.robot.saturation->u_max != c.config.saturation.u_max ||
             s.robot.saturation->w_max != c.config.saturation.w_max) {
    r.fail("robot.saturation",
           "expected no saturation or the one of the controller file " + from + " (" +
               (c.config.saturate ? "u_max " + number_text(c.config.saturation.u_max) + ", w_max " +
                                        number_text(c.config.saturation.w_max)
                                  : std::string("none")) +
               "), got u_max " + number_text(s.robot.saturation->u_max) + ", w_max " +
               number_text(s.robot.saturation->w_max));
  }
  if (!s.simulation.sample_time_s) {
    s.simulation.sample_time_s = c.sample_time_s;
  } else if (!c.sample_time_s) {
    r.fail("simulation.sample_time", "expected none: the controller file " + from +
                                         " is a continuous-mode controller, got " +
                                         number_text(*s.simulation.sample_time_s));
  } else if (*s.simulation.sample_time_s != *c.sample_time_s) {
    r.fail("simulation.sample_time", "expected none or " + number_text(*c.sample_time_s) +
                                         ", the sample_time of the controller file " + from +
                                         ", got " + number_text(*s.simulation.sample_time_s));
  }
}

}  // namespace

Scenario parse_scenario(const YAML::Node& root, const YamlReader& r,
                        const std::optional<std::string>& controller_override) {
  ScenarioOverrides overrides;
  overrides.controller_name = controller_override;
  return parse_scenario(root, r, overrides, {});
}

Scenario parse_scenario(const YAML::Node& root, const YamlReader& r,
                        const ScenarioOverrides& overrides, const std::filesystem::path& base_dir) {
  const std::optional<std::string>& controller_override = overrides.controller_name;
  r.expect_map(root, "",
               {"robot", "reference", "initial", "simulation", "disturbance", "controller"});
  Scenario s;
  std::optional<double> file_delay_s;  // robot.phi's identified-robot file's delay_s
  const YAML::Node robot = r.required(root, "", "robot");
  parse_robot(r, robot, base_dir, s.robot, file_delay_s);
  parse_reference(r, r.required(root, "", "reference"), base_dir, s.reference);
  const int robots = s.reference.shape ? s.reference.shape->robots() : 3;
  parse_initial(r, r.required(root, "", "initial"), robots, s.reference.shape != nullptr,
                s.initial);
  // The virtual structure's default gains hold 2N values (docs/model.md §4.6).
  if (s.reference.shape) s.controller.gains = virtual_structure_gains(robots);
  parse_simulation(r, r.required(root, "", "simulation"), s.simulation);
  if (const YAML::Node d = root["disturbance"]) {
    Disturbance dist;
    parse_disturbance(r, d, dist);
    s.disturbance = dist;
  }
  // With a controller file given on the command line the scenario's own
  // controller key is optional (the file replaces it).
  const YAML::Node controller =
      overrides.controller_file ? root["controller"] : r.required(root, "", "controller");
  if (overrides.controller_file) {
    apply_controller_file(r, root, *overrides.controller_file, s);
  } else {
    if (controller.IsMap() && controller["from"]) {
      r.expect_map(controller, "controller", {"from", "anti_windup"});
      const std::string from = r.string(controller["from"], "controller.from");
      const std::string path = path_beside(from, base_dir);
      if (!io::is_regular_file_at(path))
        r.fail("controller.from",
               "expected a controller file, got '" + from + "': " + io::not_a_file_reason(path));
      apply_controller_file(r, root, path, s);
      if (const YAML::Node aw = controller["anti_windup"];
          aw && aw.IsScalar() && (aw.Scalar() == "conditional") != s.controller.anti_windup)
        r.fail("controller.anti_windup",
               "expected no anti_windup or the one of the controller file " + path + " (" +
                   (s.controller.anti_windup ? "conditional" : "none") + "), got '" + aw.Scalar() +
                   "'");
    } else {
      r.expect_map(controller, "controller", {"name", "gains", "from", "anti_windup"});
      const std::string name =
          r.string(r.required(controller, "controller", "name"), "controller.name");
      s.controller.kind = parse_cascade(name, "controller.name", r);
      if (const YAML::Node gains = controller["gains"])
        parse_gains(gains, "controller.gains", r, s.controller.gains);
    }
  }
  if (controller.IsMap() && !overrides.controller_file) {
    if (const YAML::Node aw = controller["anti_windup"]) {
      const std::string mode = r.string(aw, "controller.anti_windup");
      if (mode != "none" && mode != "conditional")
        r.fail("controller.anti_windup", "expected none or conditional, got '" + mode + "'");
      s.controller.anti_windup = mode == "conditional";
    }
  }
  if (controller_override)
    s.controller.kind = parse_cascade(*controller_override, "--controller", r);
  // The identified robot's dead time is part of the plant robot.phi names: a
  // sampled run holds the command for it unless robot.delay says otherwise
  // (the sample time may come from a controller file, hence here, last).
  if (file_delay_s && *file_delay_s > 0.0 && !robot["delay"]) {
    if (s.simulation.sample_time_s)
      s.robot.delay_s = *file_delay_s;
    else
      s.robot.unapplied_file_delay_s = *file_delay_s;
  }
  if (const std::string problem = s.validate(); !problem.empty())
    throw InputError(r.label() + ": " + r.qualify(problem));
  return s;
}

std::string resolve_scenario_reference(const YamlReader& reader, const std::string& name,
                                       const std::filesystem::path& base_dir,
                                       const std::string& key) {
  const std::filesystem::path relative = base_dir / name;
  if (std::filesystem::path(name).is_relative() && io::path_exists(relative))
    return relative.string();
  if (io::path_exists(name) || find_scenario_preset(name)) return name;
  std::string presets;
  for (const auto& p : scenario_presets())
    presets += (presets.empty() ? "" : ", ") + std::string(p.name);
  reader.fail(key, "expected a scenario file (relative to this file) or a preset (" + presets +
                       "), got '" + name + "': no such file");
}

std::string scenario_label(const std::string& path_or_preset) {
  if (!io::path_exists(path_or_preset) && find_scenario_preset(path_or_preset))
    return path_or_preset + " (preset)";
  return path_or_preset;
}

Scenario load_scenario(const std::string& path_or_preset,
                       const std::optional<std::string>& controller_override) {
  ScenarioOverrides overrides;
  overrides.controller_name = controller_override;
  return load_scenario(path_or_preset, overrides);
}

Scenario load_scenario(const std::string& path_or_preset, const ScenarioOverrides& overrides) {
  if (!io::path_exists(path_or_preset)) {
    if (const PresetText* preset = find_scenario_preset(path_or_preset)) {
      const std::string label = scenario_label(path_or_preset);
      return parse_scenario(parse_yaml(std::string(preset->yaml), label), YamlReader(label),
                            overrides, {});
    }
    std::string names;
    for (const auto& p : scenario_presets())
      names += (names.empty() ? "" : ", ") + std::string(p.name);
    throw InputError(path_or_preset + ": no such file, and not a preset (presets: " + names + ")");
  }
  return parse_scenario(load_yaml_file(path_or_preset), YamlReader(path_or_preset), overrides,
                        std::filesystem::path(path_or_preset).parent_path());
}

}  // namespace formtune
