#include "formtune/formats/controller_file.hpp"

#include <sstream>

#include "formtune/formats/atomic_file.hpp"
#include "formtune/formats/identified_robot_file.hpp"
#include "formtune/formats/scenario_yaml.hpp"
#include "formtune/models/number_text.hpp"

namespace formtune {

namespace {

std::string list_text(const double* v, int n) {
  std::string s = "[";
  for (int i = 0; i < n; ++i) s += (i ? ", " : "") + general_number_text(v[i]);
  return s + "]";
}

Phi checked_phi(const YamlReader& r, const YAML::Node& node, const std::string& key) {
  const Phi phi = r.numbers(node, key, 6);
  if (!(phi(0) > 0.0)) r.fail(key, "expected phi1 > 0, got " + describe_node(node[0]));
  if (!(phi(1) > 0.0)) r.fail(key, "expected phi2 > 0, got " + describe_node(node[1]));
  return phi;
}

}  // namespace

std::string path_beside(const std::string& path, const std::filesystem::path& base_dir) {
  const std::filesystem::path p(path);
  if (p.is_absolute() || base_dir.empty()) return path;
  return (base_dir / p).lexically_normal().string();
}

Phi read_robot_file_phi(const std::string& path, std::optional<double>* delay_s) {
  const IdentifiedRobot robot = read_identified_robot(path);  // the one reader of the format
  if (delay_s) *delay_s = robot.delay_s;
  return robot.phi;
}

Phi read_phi_or_robot_file(const YamlReader& r, const YAML::Node& node, const std::string& key,
                           const std::filesystem::path& base_dir, std::optional<double>* delay_s) {
  if (delay_s) delay_s->reset();
  if (node.IsMap()) {
    r.expect_map(node, key, {"from"});
    const std::string from = r.string(r.required(node, key, "from"), key_path(key, "from"));
    const std::string path = path_beside(from, base_dir);
    if (!io::is_regular_file_at(path))
      r.fail(key_path(key, "from"), "expected an identified-robot file, got '" + from +
                                        "': " + io::not_a_file_reason(path));
    return read_robot_file_phi(path, delay_s);
  }
  if (!node.IsSequence())
    r.fail(key, "expected a list of 6 numbers or {from: ROBOT_FILE}, got " + describe_node(node));
  return checked_phi(r, node, key);
}

ControllerFile load_controller_file(const std::string& path) {
  const YamlReader r(path);
  const YAML::Node root = load_yaml_file(path);
  r.expect_map(root, "",
               {"cascade", "sample_time", "a", "phi_model", "saturation", "anti_windup", "gains"});
  ControllerFile file;
  CascadeConfig& c = file.config;
  const std::string name = r.string(r.required(root, "", "cascade"), "cascade");
  c.kind = parse_cascade(name, "cascade", r);
  if (const YAML::Node ts = root["sample_time"]) file.sample_time_s = r.positive(ts, "sample_time");
  c.a_m = r.positive(r.required(root, "", "a"), "a");
  c.phi_model = read_phi_or_robot_file(r, r.required(root, "", "phi_model"), "phi_model",
                                       std::filesystem::path(path).parent_path());
  if (const YAML::Node sat = root["saturation"]) {
    r.expect_map(sat, "saturation", {"u_max", "w_max"});
    c.saturate = true;
    c.saturation.u_max = r.positive(r.required(sat, "saturation", "u_max"), "saturation.u_max");
    c.saturation.w_max = r.positive(r.required(sat, "saturation", "w_max"), "saturation.w_max");
  }
  if (const YAML::Node aw = root["anti_windup"]) {
    const std::string mode = r.string(aw, "anti_windup");
    if (mode != "none" && mode != "conditional")
      r.fail("anti_windup", "expected none or conditional, got '" + mode + "'");
    c.anti_windup = mode == "conditional";
    if (c.anti_windup && !c.saturate)
      r.fail("anti_windup",
             "expected saturation too (without it no command saturates), got conditional");
  }
  const YAML::Node gains = r.required(root, "", "gains");
  parse_gains(gains, "gains", r, c.gains);
  // The file is the whole controller: no gain it reads may fall back to a default.
  for (const auto& info : kGainInfo)
    if (cascade_uses_gain(c.kind, info.name) && !gains[std::string(info.name)])
      r.fail(key_path("gains", std::string(info.name)),
             "required key is missing (" + name + " reads it)");
  if (c.kind.inner == InnerLaw::kSmcv && !gains["switch"])
    r.fail("gains.switch", "required key is missing (" + name + " reads it)");
  return file;
}

std::string controller_file_yaml(const ControllerFile& file, const std::string& comment) {
  const CascadeConfig& c = file.config;
  std::ostringstream out;
  std::istringstream lines(comment);
  for (std::string line; std::getline(lines, line);) out << "# " << line << "\n";
  out << "cascade: " << cascade_name(c.kind) << "\n";
  if (file.sample_time_s)
    out << "sample_time: " << general_number_text(*file.sample_time_s) << "\n";
  out << "a: " << general_number_text(c.a_m) << "\n";
  out << "phi_model: " << list_text(c.phi_model.data(), 6) << "\n";
  if (c.saturate)
    out << "saturation: {u_max: " << general_number_text(c.saturation.u_max)
        << ", w_max: " << general_number_text(c.saturation.w_max) << "}\n";
  out << "anti_windup: " << (c.anti_windup ? "conditional" : "none") << "\n";
  out << "gains:\n";
  for_each_gain(c.gains, [&](const GainInfo& info, const auto& member) {
    out << "  " << info.name << ": " << list_text(member.data(), static_cast<int>(member.size()))
        << "\n";
  });
  out << "  switch: " << switch_function_name(c.gains.switch_function) << "\n";
  return out.str();
}

void write_controller_file(const std::string& path, const ControllerFile& file,
                           const std::string& comment) {
  const std::string text = controller_file_yaml(file, comment);
  io::write_file_atomically(path, "controller file", [&](std::ostream& out) { out << text; });
}

}  // namespace formtune
