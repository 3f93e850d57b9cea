#include "formtune/formats/sweep_yaml.hpp"

#include <limits>

#include "formtune/formats/atomic_file.hpp"
#include "formtune/formats/scenario_yaml.hpp"
#include "formtune/tuning/gains/tuning_problem.hpp"

namespace formtune {

namespace {

using tuning::SweepProblem;

Scenario read_scenario(const YamlReader& r, const YAML::Node& node,
                       const std::filesystem::path& base_dir, std::string& label) {
  const std::string name = r.string(node, "scenario");
  label = name;
  const std::string source = resolve_scenario_reference(r, name, base_dir, "scenario");
  return load_scenario(source);
}

void parse_controllers(const YamlReader& r, const YAML::Node& node, SweepProblem& p) {
  if (!node.IsSequence() || node.size() == 0)
    r.fail("controllers",
           "expected a list of one or more cascades (a name or {controller: NAME, "
           "gains: {...}}), got " +
               describe_node(node));
  for (std::size_t i = 0; i < node.size(); ++i) {
    const std::string path = index_path("controllers", i);
    const YAML::Node item = node[i];
    tuning::SweepController c;
    c.gains = p.scenario.controller.gains;
    std::string name;
    if (item.IsMap()) {
      r.expect_map(item, path, {"controller", "gains"});
      const std::string cpath = key_path(path, "controller");
      c.kind = parse_cascade(r.string(r.required(item, path, "controller"), cpath), cpath, r);
      if (item["gains"]) parse_gains(item["gains"], key_path(path, "gains"), r, c.gains);
    } else if (item.IsScalar()) {
      c.kind = parse_cascade(r.string(item, path), path, r);
    } else {
      r.fail(path, "expected a cascade name or {controller: NAME, gains: {...}}, got " +
                       describe_node(item));
    }
    c.label = cascade_name(c.kind);
    int seen = 0;
    for (const auto& other : p.controllers) seen += other.kind == c.kind;
    if (seen > 0) c.label.append("#").append(std::to_string(seen + 1));
    Scenario check = p.scenario;
    check.controller.kind = c.kind;
    check.controller.gains = c.gains;
    if (const std::string why = check.validate(); !why.empty()) r.fail(path, why);
    p.controllers.push_back(c);
  }
}

void parse_perturbation(const YamlReader& r, const YAML::Node& node, SweepProblem& p) {
  r.expect_map(node, "perturbation", {"disturbance_factor", "phi_spread"});
  const bool k = static_cast<bool>(node["disturbance_factor"]);
  const bool s = static_cast<bool>(node["phi_spread"]);
  if (k == s) r.fail("perturbation", "expected exactly one of disturbance_factor or phi_spread");
  if (k) {
    const std::string path = "perturbation.disturbance_factor";
    const YAML::Node d = node["disturbance_factor"];
    r.expect_map(d, path, {"from", "to", "points", "time"});
    const double from = r.positive(r.required(d, path, "from"), key_path(path, "from"));
    const double to = r.positive(r.required(d, path, "to"), key_path(path, "to"));
    const long n = r.whole_number(r.required(d, path, "points"), key_path(path, "points"), 1);
    if (n > tuning::kMaxPlantSamples)
      r.fail(key_path(path, "points"), "expected at most " +
                                           std::to_string(tuning::kMaxPlantSamples) +
                                           " points, got " + std::to_string(n));
    double time = p.scenario.disturbance ? p.scenario.disturbance->time_s : 0.0;
    if (d["time"]) time = r.non_negative(d["time"], key_path(path, "time"));
    if (time >= p.scenario.simulation.duration_s)
      r.fail(d["time"] ? key_path(path, "time") : path,
             "expected a disturbance time before the end of the simulation (" +
                 std::to_string(p.scenario.simulation.duration_s) + " s)");
    p.parameter = tuning::SweepParameter::kDisturbanceFactor;
    for (double v : tuning::linear_grid(from, to, static_cast<int>(n))) {
      tuning::SweepPoint pt;
      pt.value = v;
      pt.phi = p.scenario.robot.phi;
      pt.disturbance = Disturbance{time, Phi::Constant(v)};
      p.points.push_back(pt);
    }
  } else {
    const std::string path = "perturbation.phi_spread";
    const YAML::Node d = node["phi_spread"];
    r.expect_map(d, path, {"spread", "samples", "seed"});
    const double spread = r.non_negative(r.required(d, path, "spread"), key_path(path, "spread"));
    if (spread >= 1.0) r.fail(key_path(path, "spread"), "expected a number in [0, 1)");
    const long n = r.whole_number(r.required(d, path, "samples"), key_path(path, "samples"), 1);
    if (n > tuning::kMaxPlantSamples)
      r.fail(key_path(path, "samples"), "expected at most " +
                                            std::to_string(tuning::kMaxPlantSamples) +
                                            " samples, got " + std::to_string(n));
    const std::uint64_t seed =
        d["seed"] ? r.unsigned_integer(d["seed"], key_path(path, "seed")) : 1;
    p.parameter = tuning::SweepParameter::kPhiSample;
    const auto plants =
        tuning::spread_plants(p.scenario.robot.phi, spread, static_cast<int>(n), seed);
    for (std::size_t i = 0; i < plants.size(); ++i) {
      tuning::SweepPoint pt;
      pt.value = static_cast<double>(i);
      pt.phi = plants[i];
      pt.disturbance = p.scenario.disturbance;
      p.points.push_back(pt);
    }
  }
}

}  // namespace

SweepProblem parse_sweep(const YAML::Node& root, const YamlReader& r,
                         const std::filesystem::path& base_dir) {
  r.expect_map(root, "", {"scenario", "controllers", "perturbation", "threads"});
  SweepProblem p;
  p.scenario = read_scenario(r, r.required(root, "", "scenario"), base_dir, p.scenario_label);
  if (p.scenario.reference.shape) r.fail("scenario", kShapeNotTunable);
  parse_controllers(r, r.required(root, "", "controllers"), p);
  parse_perturbation(r, r.required(root, "", "perturbation"), p);
  if (root["threads"])
    p.threads = static_cast<int>(
        r.whole_number(root["threads"], "threads", 1, std::numeric_limits<int>::max()));
  return p;
}

SweepProblem load_sweep_file(const std::string& path) {
  const io::InputRecorder read;
  const YAML::Node root = load_yaml_file(path);
  SweepProblem p = parse_sweep(root, YamlReader(path), std::filesystem::path(path).parent_path());
  p.input_files = read.paths();
  return p;
}

}  // namespace formtune
