#include "formtune/simulation/scenario_yaml.hpp"

#include <filesystem>
#include <numbers>

#include "formtune/models/presets.hpp"

namespace formtune {

namespace {

std::string cascade_list() {
  std::string list;
  for (auto n : kCascadeNames) list += (list.empty() ? "" : ", ") + std::string(n);
  return list;
}

Phi read_phi(const YamlReader& r, const YAML::Node& node, const std::string& path) {
  const Phi phi = r.numbers(node, path, 6);
  if (!(phi(0) > 0.0)) r.fail(path, "expected phi1 > 0, got " + describe_node(node[0]));
  if (!(phi(1) > 0.0)) r.fail(path, "expected phi2 > 0, got " + describe_node(node[1]));
  return phi;
}

void parse_robot(const YamlReader& r, const YAML::Node& node, RobotConfig& robot) {
  const std::string path = "robot";
  r.expect_map(node, path, {"a", "phi", "phi_model", "saturation", "delay"});
  robot.a_m = r.positive(r.required(node, path, "a"), "robot.a");
  robot.phi = read_phi(r, r.required(node, path, "phi"), "robot.phi");
  robot.phi_model = node["phi_model"] ? read_phi(r, node["phi_model"], "robot.phi_model") : robot.phi;
  if (const YAML::Node sat = node["saturation"]) {
    r.expect_map(sat, "robot.saturation", {"u_max", "w_max"});
    Saturation s;
    s.u_max = r.positive(r.required(sat, "robot.saturation", "u_max"), "robot.saturation.u_max");
    s.w_max = r.positive(r.required(sat, "robot.saturation", "w_max"), "robot.saturation.w_max");
    robot.saturation = s;
  }
  if (node["delay"]) robot.delay_s = r.non_negative(node["delay"], "robot.delay");
}

void parse_reference(const YamlReader& r, const YAML::Node& node, ReferenceSpec& ref) {
  const std::string path = "reference";
  r.expect_map(node, path, {"type", "center", "radius", "rate", "d1", "d2", "beta", "theta"});
  ref.type = PathType::kCircle;
  if (const YAML::Node type = node["type"]) {
    const std::string t = r.string(type, "reference.type");
    if (t == "circle")
      ref.type = PathType::kCircle;
    else if (t == "lemniscate")
      ref.type = PathType::kLemniscate;
    else
      r.fail("reference.type", "expected circle or lemniscate, got " + describe_node(type));
  }
  const Eigen::VectorXd c = r.numbers(r.required(node, path, "center"), "reference.center", 2);
  ref.center_x_m = c(0);
  ref.center_y_m = c(1);
  ref.radius_m = r.positive(r.required(node, path, "radius"), "reference.radius");
  ref.rate_rad_per_s = r.number(r.required(node, path, "rate"), "reference.rate");
  ref.d1_m = r.positive(r.required(node, path, "d1"), "reference.d1");
  ref.d2_m = r.positive(r.required(node, path, "d2"), "reference.d2");
  const YAML::Node beta = r.required(node, path, "beta");
  ref.beta_rad = r.number(beta, "reference.beta");
  if (!(ref.beta_rad > 0.0 && ref.beta_rad < std::numbers::pi))
    r.fail("reference.beta", "expected a number in (0, pi), got " + describe_node(beta));
  ref.theta_tangent = true;
  if (const YAML::Node theta = node["theta"]) {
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
  if (ref.theta_tangent && ref.rate_rad_per_s == 0.0)
    r.fail("reference.rate", "expected a nonzero number with theta: tangent, got 0");
}

void parse_initial(const YamlReader& r, const YAML::Node& node, std::array<RobotState, 3>& init) {
  if (!node.IsSequence() || node.size() != 3)
    r.fail("initial", "expected a list of exactly 3 robots, got " + describe_node(node));
  for (std::size_t i = 0; i < 3; ++i) {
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

void parse_simulation(const YamlReader& r, const YAML::Node& node, SimulationOptions& sim) {
  const std::string path = "simulation";
  r.expect_map(node, path, {"duration", "sample_time", "rtol", "atol"});
  sim.duration_s = r.positive(r.required(node, path, "duration"), "simulation.duration");
  sim.sample_time_s.reset();
  if (node["sample_time"])
    sim.sample_time_s = r.positive(node["sample_time"], "simulation.sample_time");
  if (node["rtol"]) sim.rtol = r.positive(node["rtol"], "simulation.rtol");
  if (node["atol"]) sim.atol = r.positive(node["atol"], "simulation.atol");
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
  for (const auto& info : kGainInfo) {
    const YAML::Node value = node[std::string(info.name)];
    if (!value) continue;
    const std::string p = key_path(path, std::string(info.name));
    const Eigen::VectorXd v = r.number_or_numbers(value, p, info.size);
    for (int i = 0; i < info.size; ++i)
      if (!(v(i) > 0.0))
        r.fail(info.size > 1 && value.IsSequence() ? index_path(p, i) : p,
               "expected a number > 0, got " +
                   describe_node(value.IsSequence() ? value[i] : value));
    const GainRef ref = gain_by_name(gains, info.name);
    for (int i = 0; i < info.size; ++i) ref.data[i] = v(i);
  }
  if (const YAML::Node sw = node["switch"]) {
    const std::string name = r.string(sw, key_path(path, "switch"));
    const auto f = parse_switch_function(name);
    if (!f)
      r.fail(key_path(path, "switch"), "expected sigmoid, tanh, sat or sign, got '" + name + "'");
    gains.switch_function = *f;
  }
}

Scenario parse_scenario(const YAML::Node& root, const YamlReader& r,
                        const std::optional<std::string>& controller_override) {
  r.expect_map(root, "", {"robot", "reference", "initial", "simulation", "disturbance", "controller"});
  Scenario s;
  parse_robot(r, r.required(root, "", "robot"), s.robot);
  parse_reference(r, r.required(root, "", "reference"), s.reference);
  parse_initial(r, r.required(root, "", "initial"), s.initial);
  parse_simulation(r, r.required(root, "", "simulation"), s.simulation);
  if (const YAML::Node d = root["disturbance"]) {
    Disturbance dist;
    parse_disturbance(r, d, dist);
    s.disturbance = dist;
  }
  const YAML::Node controller = r.required(root, "", "controller");
  r.expect_map(controller, "controller", {"name", "gains"});
  const std::string name = r.string(r.required(controller, "controller", "name"), "controller.name");
  s.controller.kind = parse_cascade(name, "controller.name", r);
  if (const YAML::Node gains = controller["gains"])
    parse_gains(gains, "controller.gains", r, s.controller.gains);
  if (controller_override)
    s.controller.kind = parse_cascade(*controller_override, "--controller", r);
  if (const std::string problem = s.validate(); !problem.empty()) throw InputError(r.label() + ": " + r.qualify(problem));
  return s;
}

std::string scenario_label(const std::string& path_or_preset) {
  if (!std::filesystem::exists(path_or_preset) && find_scenario_preset(path_or_preset))
    return path_or_preset + " (preset)";
  return path_or_preset;
}

Scenario load_scenario(const std::string& path_or_preset,
                       const std::optional<std::string>& controller_override) {
  if (!std::filesystem::exists(path_or_preset)) {
    if (const PresetText* preset = find_scenario_preset(path_or_preset)) {
      const std::string label = scenario_label(path_or_preset);
      return parse_scenario(parse_yaml(std::string(preset->yaml), label), YamlReader(label),
                            controller_override);
    }
    std::string names;
    for (const auto& p : scenario_presets()) names += (names.empty() ? "" : ", ") + std::string(p.name);
    throw InputError(path_or_preset + ": no such file, and not a preset (presets: " + names + ")");
  }
  return parse_scenario(load_yaml_file(path_or_preset), YamlReader(path_or_preset),
                        controller_override);
}

}  // namespace formtune
