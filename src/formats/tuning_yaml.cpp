#include "formtune/formats/tuning_yaml.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "formtune/formats/atomic_file.hpp"
#include "formtune/formats/identified_robot_file.hpp"
#include "formtune/formats/scenario_yaml.hpp"
#include "formtune/models/number_text.hpp"
#include "formtune/tuning/gains/tuner.hpp"

namespace formtune {

namespace {

using tuning::TunedGain;
constexpr long kMaxInt = std::numeric_limits<int>::max();
using tuning::TuningProblem;

std::string list_of(const std::vector<std::string>& names) {
  std::string list;
  for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
  return list;
}

void parse_scenarios(const YamlReader& r, const YAML::Node& node,
                     const std::filesystem::path& base_dir, TuningProblem& p) {
  if (!node.IsSequence() || node.size() == 0)
    r.fail("scenarios", "expected a list of one or more scenarios, got " + describe_node(node));
  for (std::size_t i = 0; i < node.size(); ++i) {
    const std::string path = index_path("scenarios", i);
    const YAML::Node item = node[i];
    tuning::WeightedScenario ws;
    std::string name;
    // (yaml-cpp's Node::operator= writes through to the node, so no reassignment.)
    if (item.IsMap() && !item["scenario"] &&
        (item["robot"] || item["reference"] || item["initial"] || item["simulation"] ||
         item["controller"] || item["disturbance"])) {
      // A bare scenario mapping in the list: inline, weight 1, named by its place.
      ws.label = path;
      ws.scenario = parse_scenario(item, r.within(path), {}, base_dir);
      p.scenarios.push_back(std::move(ws));
      continue;
    }
    if (item.IsMap()) {
      r.expect_map(item, path, {"scenario", "weight", "name"});
      if (item["weight"]) ws.weight = r.positive(item["weight"], key_path(path, "weight"));
      const YAML::Node scenario = r.required(item, path, "scenario");
      if (scenario.IsMap()) {
        // A scenario written inline (docs/formats.md §1 under this key), named
        // in reports by `name`, else by its place in the list.
        const std::string inline_path = key_path(path, "scenario");
        ws.label = item["name"] ? r.string(item["name"], key_path(path, "name")) : path;
        ws.scenario = parse_scenario(scenario, r.within(inline_path), {}, base_dir);
        p.scenarios.push_back(std::move(ws));
        continue;
      }
      name = r.string(scenario, key_path(path, "scenario"));
    } else if (item.IsScalar()) {
      name = r.string(item, path);
    } else {
      r.fail(path, "expected {scenario: NAME_OR_PATH, weight: NUMBER} or a name, got " +
                       describe_node(item));
    }
    ws.label = item.IsMap() && item["name"] ? r.string(item["name"], key_path(path, "name")) : name;
    const std::string source = resolve_scenario_reference(
        r, name, base_dir, item.IsMap() ? key_path(path, "scenario") : path);
    ws.scenario = load_scenario(source);
    p.scenarios.push_back(std::move(ws));
  }
  // Labels name the scenarios in reports: make repeats distinct.
  for (std::size_t i = 0; i < p.scenarios.size(); ++i) {
    int seen = 0;
    for (std::size_t j = 0; j < i; ++j) seen += p.scenarios[j].label == p.scenarios[i].label;
    if (seen > 0) p.scenarios[i].label += "#" + std::to_string(seen + 1);
  }
}

void parse_controllers(const YamlReader& r, const YAML::Node& node, TuningProblem& p) {
  std::vector<std::string> names;
  if (node.IsScalar()) {
    const std::string name = r.string(node, "controller");
    if (name == "all") {
      for (auto n : kCascadeNames) p.cascades.push_back(*parse_cascade_name(n));
      return;
    }
    p.cascades.push_back(parse_cascade(name, "controller", r));
    return;
  }
  if (!node.IsSequence() || node.size() == 0)
    r.fail("controller",
           "expected a cascade name, a list of them, or all, got " + describe_node(node));
  for (std::size_t i = 0; i < node.size(); ++i) {
    const std::string path = index_path("controller", i);
    const CascadeKind kind = parse_cascade(r.string(node[i], path), path, r);
    if (std::find(p.cascades.begin(), p.cascades.end(), kind) != p.cascades.end())
      r.fail(path, "'" + cascade_name(kind) + "' is listed twice");
    p.cascades.push_back(kind);
  }
}

/// A bound: a number, or with per_component a list of the gain's size.
Eigen::VectorXd read_bound(const YamlReader& r, const YAML::Node& node, const std::string& path,
                           bool per_component, int size) {
  if (per_component && node.IsSequence()) return r.numbers(node, path, size);
  if (!node.IsScalar())
    r.fail(path, per_component ? "expected a number or a list of " + std::to_string(size) +
                                     " numbers, got " + describe_node(node)
                               : "expected a number, got " + describe_node(node));
  return Eigen::VectorXd::Constant(1, r.number(node, path));
}

void parse_tune(const YamlReader& r, const YAML::Node& node, TuningProblem& p) {
  if (!node.IsMap() || node.size() == 0)
    r.fail("tune", "expected a mapping of one or more gains to tune, got " + describe_node(node));
  std::vector<std::string> gain_names;
  for (const auto& info : kGainInfo) gain_names.emplace_back(info.name);
  const Gains& start = p.scenarios.front().scenario.controller.gains;

  for (const auto& entry : node) {
    const std::string name = entry.first.as<std::string>();
    const std::string path = key_path("tune", name);
    if (name == "switch")
      r.fail(path, "the switching function is a choice, not a number to tune (tunable: " +
                       list_of(gain_names) + ")");
    const int size = tuning::gain_size(name);
    if (size == 0) r.fail(path, "unknown gain (expected one of: " + list_of(gain_names) + ")");
    // With one cascade every gain must be one it uses; with several, one that
    // at least one of them uses (the others ignore it).
    const bool used = std::any_of(p.cascades.begin(), p.cascades.end(),
                                  [&](CascadeKind k) { return cascade_uses_gain(k, name); });
    if (!used) {
      std::string cascades, uses;
      for (CascadeKind k : p.cascades) cascades += (cascades.empty() ? "" : ", ") + cascade_name(k);
      if (p.cascades.size() == 1)
        for (const auto& info : kGainInfo)
          if (cascade_uses_gain(p.cascades[0], info.name))
            uses += (uses.empty() ? "" : ", ") + std::string(info.name);
      r.fail(path, p.cascades.size() == 1
                       ? cascades + " has no gain " + name + " (it uses " + uses + ")"
                       : "none of the listed cascades (" + cascades + ") uses " + name);
    }

    TunedGain g;
    g.name = name;
    const YAML::Node spec = entry.second;
    if (!spec.IsNull()) r.expect_map(spec, path, {"lower", "upper", "scale", "per_component"});
    if (!spec.IsNull() && spec["per_component"])
      g.per_component = r.boolean(spec["per_component"], key_path(path, "per_component"));
    if (!spec.IsNull() && spec["scale"]) {
      const std::string scale = r.string(spec["scale"], key_path(path, "scale"));
      if (scale == "log")
        g.scale = tuning::Scale::kLog;
      else if (scale == "linear")
        g.scale = tuning::Scale::kLinear;
      else
        r.fail(key_path(path, "scale"), "expected log or linear, got '" + scale + "'");
    }
    const bool has_lower = !spec.IsNull() && spec["lower"];
    const bool has_upper = !spec.IsNull() && spec["upper"];
    const int n = g.per_component ? size : 1;
    if (has_lower)
      g.lower = read_bound(r, spec["lower"], key_path(path, "lower"), g.per_component, size);
    if (has_upper)
      g.upper = read_bound(r, spec["upper"], key_path(path, "upper"), g.per_component, size);
    if (has_lower && g.lower.size() == 1) g.lower = Eigen::VectorXd::Constant(n, g.lower(0));
    if (has_upper && g.upper.size() == 1) g.upper = Eigen::VectorXd::Constant(n, g.upper(0));

    // Default bounds: a decade either side of the starting value (the first
    // scenario's gain, its geometric mean for a shared gain).
    tuning::TunedGain probe = g;
    probe.lower = Eigen::VectorXd::Constant(n, 1e-300);
    probe.upper = Eigen::VectorXd::Constant(n, 1e300);
    const Eigen::VectorXd start_values = tuning::GainSpace({probe}).values_of(start);
    for (int k = 0; k < n; ++k) {
      const std::string lp = key_path(path, "lower"), up = key_path(path, "upper");
      if (has_lower && !(g.lower(k) > 0.0))
        r.fail(
            g.per_component && spec["lower"].IsSequence() ? index_path(lp, k) : lp,
            g.scale == tuning::Scale::kLog
                ? "expected a number > 0 on a log scale, got " + number_text(g.lower(k))
                : "expected a number > 0 (every gain must be > 0), got " + number_text(g.lower(k)));
      if (has_lower && has_upper && !(g.upper(k) > g.lower(k)))
        r.fail(g.per_component && spec["upper"].IsSequence() ? index_path(up, k) : up,
               "expected a number > lower (" + number_text(g.lower(k)) + "), got " +
                   number_text(g.upper(k)));
    }
    if (!has_lower) {
      g.lower.resize(n);
      for (int k = 0; k < n; ++k)
        g.lower(k) = (has_upper ? std::min(start_values(k), g.upper(k)) : start_values(k)) / 10.0;
    }
    if (!has_upper) {
      g.upper.resize(n);
      for (int k = 0; k < n; ++k) g.upper(k) = std::max(start_values(k), g.lower(k)) * 10.0;
    }
    if (has_upper && !has_lower)
      for (int k = 0; k < n; ++k)
        if (!(g.upper(k) > 0.0))
          r.fail(key_path(path, "upper"), "expected a number > 0, got " + number_text(g.upper(k)));
    p.tune.push_back(std::move(g));
  }
}

void parse_objective(const YamlReader& r, const YAML::Node& node, TuningProblem& p) {
  r.expect_map(node, "objective", {"weights", "aggregate", "effort"});
  if (const YAML::Node w = node["weights"]) {
    std::vector<std::string> names(std::begin(kFormationNames), std::end(kFormationNames));
    r.expect_map(w, "objective.weights", names);
    for (int j = 0; j < 6; ++j)
      if (const YAML::Node v = w[kFormationNames[j]])
        p.objective.weights(j) =
            r.non_negative(v, key_path("objective.weights", kFormationNames[j]));
  }
  if (const YAML::Node a = node["aggregate"]) {
    const std::string s = r.string(a, "objective.aggregate");
    if (s == "sum")
      p.objective.aggregate = tuning::ScenarioAggregate::kSum;
    else if (s == "max")
      p.objective.aggregate = tuning::ScenarioAggregate::kMax;
    else
      r.fail("objective.aggregate", "expected sum or max, got '" + s + "'");
  }
  if (node["effort"]) p.objective.effort = r.non_negative(node["effort"], "objective.effort");
  if (p.objective.weights.sum() == 0.0 && p.objective.effort == 0.0)
    r.fail("objective",
           "expected some weight or the effort > 0 (all are 0, so every gain costs 0)");
}

void parse_robust(const YamlReader& r, const YAML::Node& node,
                  const std::filesystem::path& base_dir, TuningProblem& p) {
  tuning::RobustOptions robust;
  if (!node.IsNull()) {
    r.expect_map(node, "robust", {"samples", "phi_spread", "from", "inflate", "aggregate", "seed"});
    if (node["samples"]) {
      const long n = r.whole_number(node["samples"], "robust.samples", 1);
      // Refused before any plant is drawn: each sample is held and simulated per evaluation.
      if (n > tuning::kMaxPlantSamples)
        r.fail("robust.samples",
               "expected at most " + std::to_string(tuning::kMaxPlantSamples) +
                   " samples (every evaluation simulates each one; README \"Limits\"), got " +
                   describe_node(node["samples"]));
      robust.samples = static_cast<int>(n);
    }
    if (node["phi_spread"] && node["from"])
      r.fail("robust.from", "expected either phi_spread or from, not both");
    if (const YAML::Node s = node["phi_spread"]) {
      robust.phi_spread = r.number(s, "robust.phi_spread");
      if (!(robust.phi_spread >= 0.0 && robust.phi_spread < 1.0))
        r.fail("robust.phi_spread", "expected a number in [0, 1), got " + describe_node(s));
    }
    if (const YAML::Node f = node["from"]) {
      const std::string name = r.string(f, "robust.from");
      std::filesystem::path file = name;
      if (file.is_relative()) file = base_dir / file;
      if (!io::is_regular_file_at(file))
        r.fail("robust.from", "expected an identified-robot file (relative to this file), got '" +
                                  name + "': " + io::not_a_file_reason(file));
      robust.from = load_phi_distribution(file.string());
    }
    if (const YAML::Node k = node["inflate"]) {
      if (!node["from"])
        r.fail("robust.inflate",
               "expected only with from (it scales the identified covariance; "
               "with phi_spread, widen phi_spread)");
      robust.inflate = r.positive(k, "robust.inflate");
      // 1e6 x the covariance is 1000 x the standard errors: beyond it the
      // draws say nothing about the identified robot (and overflow).
      if (robust.inflate > 1e6)
        r.fail("robust.inflate", "expected a number in (0, 1e6], got " + describe_node(k));
    }
    if (const YAML::Node a = node["aggregate"]) {
      const std::string s = r.string(a, "robust.aggregate");
      if (s == "mean")
        robust.aggregate = tuning::SampleAggregate::kMean;
      else if (s == "max")
        robust.aggregate = tuning::SampleAggregate::kMax;
      else
        r.fail("robust.aggregate", "expected mean or max, got '" + s + "'");
    }
    if (node["seed"]) robust.seed = r.unsigned_integer(node["seed"], "robust.seed");
  }
  p.robust = robust;
}

void parse_optimizer(const YamlReader& r, const YAML::Node& node, TuningProblem& p) {
  r.expect_map(node, "optimizer", {"algorithm", "max_evaluations", "threads", "multistart"});
  if (const YAML::Node a = node["algorithm"]) {
    p.optimizer.algorithms.clear();
    auto add = [&](const YAML::Node& n, const std::string& path) {
      const std::string name = r.string(n, path);
      if (const std::string why = tuning::check_algorithm(name); !why.empty())
        r.fail(path,
               "expected a derivative-free NLopt algorithm (e.g. GN_DIRECT_L, GN_CRS2_LM, "
               "LN_BOBYQA, LN_SBPLX, LN_NELDERMEAD, LN_COBYLA) or a local gradient-based one "
               "(e.g. LD_SLSQP, LD_MMA, LD_LBFGS), got '" +
                   name + "': " + why);
      p.optimizer.algorithms.push_back(name.rfind("NLOPT_", 0) == 0 ? name.substr(6) : name);
    };
    if (a.IsSequence()) {
      if (a.size() == 0)
        r.fail("optimizer.algorithm", "expected one or more algorithm names, got a list of 0");
      for (std::size_t i = 0; i < a.size(); ++i) add(a[i], index_path("optimizer.algorithm", i));
    } else {
      add(a, "optimizer.algorithm");
    }
  }
  if (node["max_evaluations"])
    p.optimizer.max_evaluations = static_cast<int>(
        r.whole_number(node["max_evaluations"], "optimizer.max_evaluations", 1, kMaxInt));
  if (node["threads"])
    p.optimizer.threads =
        static_cast<int>(r.whole_number(node["threads"], "optimizer.threads", 1, kMaxInt));
  if (node["multistart"])
    p.optimizer.multistart = static_cast<int>(r.whole_number(
        node["multistart"], "optimizer.multistart", 1, tuning::OptimizerSettings::kMaxMultistart));
}

}  // namespace

tuning::PhiDistribution load_phi_distribution(const std::string& path) {
  const IdentifiedRobot robot = read_identified_robot(path);  // the one reader of the format
  if (!robot.has_covariance)
    throw InputError(path +
                     ": covariance: required key is missing (robust tuning draws plants from "
                     "it; a file of phi alone has no spread to draw: use phi_spread)");
  tuning::PhiDistribution d;
  d.source = path;
  d.mean = robot.phi;
  d.covariance = robot.covariance;
  return d;
}

tuning::TuningProblem parse_tuning(const YAML::Node& root, const YamlReader& r,
                                   const std::filesystem::path& base_dir) {
  r.expect_map(root, "", {"scenarios", "controller", "tune", "objective", "robust", "optimizer"});
  TuningProblem p;
  parse_scenarios(r, r.required(root, "", "scenarios"), base_dir, p);
  parse_controllers(r, r.required(root, "", "controller"), p);
  parse_tune(r, r.required(root, "", "tune"), p);
  if (const YAML::Node o = root["objective"]) parse_objective(r, o, p);
  if (root["robust"]) parse_robust(r, root["robust"], base_dir, p);
  if (const YAML::Node o = root["optimizer"]) parse_optimizer(r, o, p);
  if (const std::string problem = p.validate(); !problem.empty())
    throw InputError(r.label() + ": " + problem);
  return p;
}

tuning::TuningProblem load_tuning_file(const std::string& path) {
  const std::filesystem::path base = std::filesystem::path(path).parent_path();
  const io::InputRecorder read;
  tuning::TuningProblem p = parse_tuning(load_yaml_file(path), YamlReader(path), base);
  p.input_files = read.paths();
  return p;
}

}  // namespace formtune
