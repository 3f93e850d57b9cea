// formtune excite [--phi V1,..,V6 | --phi NAME | --robot ROBOT.yaml | --scenario S]
//   [--signal steps|prbs|chirp | --replay COMMANDS.csv] [--duration S] [--rate HZ]
//   [--u-max V] [--w-max W] [--hold S] [--f0 HZ] [--f1 HZ]
//   [--noise-u S] [--noise-w S] [--seed N] [--initial U,W] [--out LOG.csv]
// Writes a synthetic identification log (docs/formats.md §4) from the model of docs/model.md §1.
#include <fstream>
#include <iostream>
#include <limits>
#include <memory>
#include <sstream>

#include "cli/command.hpp"
#include "cli/option_checks.hpp"
#include "formtune/formats/atomic_file.hpp"
#include "formtune/formats/identification_log.hpp"
#include "formtune/formats/identified_robot.hpp"
#include "formtune/formats/scenario_yaml.hpp"
#include "formtune/models/errors.hpp"
#include "formtune/tuning/identification/excitation.hpp"
#include "formtune/formats/pose_log_file.hpp"

namespace formtune::cli {
namespace {

// --phi takes six numbers or the name of a published set (docs/model.md §1).
Phi parse_phi(const std::vector<std::string>& values) {
  if (values.size() == 1) {
    for (const auto& set : phi_sets::kNamed)
      if (values[0] == set.name) return set.value();
    throw InputError("--phi: expected 6 numbers or the name of a parameter set (" +
                     phi_sets::names_text() + "), got '" + values[0] + "'");
  }
  if (values.size() != 6)
    throw InputError("--phi: expected 6 numbers or the name of a parameter set (" +
                     phi_sets::names_text() + "), got " + std::to_string(values.size()) +
                     " values");
  Phi phi;
  for (int i = 0; i < 6; ++i) {
    std::size_t used = 0;
    double v = 0.0;
    try {
      v = std::stod(values[i], &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != values[i].size() || !std::isfinite(v))
      throw InputError(std::string("--phi: ") + kPhiNames[i] + ": expected a finite number, got '" +
                       values[i] + "'");
    phi[i] = v;
  }
  if (!(phi[0] > 0.0) || !(phi[1] > 0.0)) throw InputError("--phi: phi1 and phi2 must be > 0");
  return phi;
}

std::string phi_text(const Phi& phi) {
  std::ostringstream s;
  s.precision(17);
  for (int i = 0; i < 6; ++i) s << (i ? ", " : "[") << phi[i];
  s << "]";
  return s.str();
}

}  // namespace

void add_excite_command(CLI::App& app, CommandList& commands) {
  struct Options {
    std::vector<std::string> phi;
    std::string robot, scenario, signal = "prbs", replay, out;
    std::optional<double> duration;
    double rate = 50.0, u_max = 0.5, w_max = 1.0, hold = 1.0, f0 = 0.02, f1 = 1.0;
    double noise_u = 0.0, noise_w = 0.0, noise_ar = 0.0, pose_noise_xy = 0.0, pose_noise_psi = 0.0;
    std::optional<double> delay;
    std::string poses_out;
    std::uint64_t seed = 1;
    std::vector<double> initial;
  };
  auto opt = std::make_shared<Options>();
  CLI::App* sub = app.add_subcommand(
      "excite",
      "Make an identification log (docs/formats.md §4) from the model: excitation, robot, noise");
  auto* phi = sub->add_option("--phi", opt->phi,
                              "robot parameters: 6 numbers (comma separated) or a named set: " +
                                  phi_sets::names_text() + " (default paper)");
  auto* robot =
      sub->add_option("--robot", opt->robot, "take phi from an identified-robot YAML file");
  auto* scenario = sub->add_option("--scenario", opt->scenario,
                                   "take phi (robot.phi) from a scenario file or preset");
  phi->excludes(robot)->excludes(scenario);
  robot->excludes(scenario);
  auto* signal = sub->add_option("--signal", opt->signal, "steps, prbs (default) or chirp")
                     ->check(CLI::IsMember({"steps", "prbs", "chirp"}));
  sub->add_option("--replay", opt->replay,
                  "replay a command file (columns t, u_ref, w_ref) at its own times")
      ->excludes(signal);
  sub->add_option("--duration", opt->duration, "length [s] (default 120; replay: the whole file)")
      ->check(number_above(0.0));
  sub->add_option("--rate", opt->rate, "log rate [Hz] (default 50; not for replay)")
      ->check(number_above(0.0));
  sub->add_option("--u-max", opt->u_max, "u_ref spans [-0.2 u_max, u_max] [m/s] (default 0.5)")
      ->check(number_above(0.0));
  sub->add_option("--w-max", opt->w_max, "w_ref spans [-w_max, w_max] [rad/s] (default 1)")
      ->check(number_above(0.0));
  sub->add_option("--hold", opt->hold,
                  "steps: time per level; prbs: twice the clock [s] (default 1)")
      ->check(number_above(0.0));
  sub->add_option("--f0", opt->f0, "chirp start frequency [Hz] (default 0.02)")
      ->check(number_above(0.0));
  sub->add_option("--f1", opt->f1, "chirp end frequency [Hz] (default 1)")
      ->check(number_above(0.0));
  sub->add_option("--noise-u", opt->noise_u, "std of the u measurement noise [m/s] (default 0)")
      ->check(number_at_least(0.0));
  sub->add_option("--noise-w", opt->noise_w, "std of the w measurement noise [rad/s] (default 0)")
      ->check(number_at_least(0.0));
  sub->add_option("--noise-ar", opt->noise_ar,
                  "AR(1) coefficient of the measurement noise in [0, 1) (default 0: white)")
      ->check(number_in_half_open(0.0, 1.0));
  sub->add_option("--delay", opt->delay,
                  "command dead time [s] (default: the --robot file's delay_s, else 0)")
      ->check(number_at_least(0.0));
  sub->add_option(
      "--poses-out", opt->poses_out,
      "also write the pose log t,x,y,psi of the wheel-axle midpoint (for log from-poses)");
  sub->add_option("--pose-noise-xy", opt->pose_noise_xy,
                  "std of the x, y noise of the pose log [m] (default 0)")
      ->check(number_at_least(0.0));
  sub->add_option("--pose-noise-psi", opt->pose_noise_psi,
                  "std of the heading noise of the pose log [rad] (default 0)")
      ->check(number_at_least(0.0));
  sub->add_option("--seed", opt->seed, "random seed (default 1): same seed, same file")
      ->check(whole_number_in(0, std::numeric_limits<std::uint64_t>::max()));
  sub->add_option("--initial", opt->initial, "initial u,w (default 0,0)")
      ->delimiter(',')
      ->expected(2);
  sub->add_option("--out", opt->out, "output file (default: standard output)");

  commands.push_back(
      {sub, [opt]() -> int {
         // No output may be a file read (the robot file, the scenario and what it
         // reads, the replayed commands) or the other output.
         const io::InputRecorder read;
         Phi phi = phi_sets::paper();
         std::string phi_source = "paper";
         if (!opt->phi.empty()) {
           const std::vector<std::string> values = split_list("--phi", opt->phi);
           phi = parse_phi(values);
           phi_source = values.size() == 1 ? values[0] : "--phi";
         } else if (!opt->robot.empty()) {
           const IdentifiedRobot robot = read_identified_robot(opt->robot);
           phi = robot.phi;
           phi_source = opt->robot;
           if (!opt->delay && robot.delay_s) opt->delay = *robot.delay_s;
         } else if (!opt->scenario.empty()) {
           phi = load_scenario(opt->scenario).robot.phi;
           phi_source = scenario_label(opt->scenario);
         }
         identification::ExcitationSettings o;
         const bool replay = !opt->replay.empty();
         o.signal = replay                   ? identification::Signal::kReplay
                    : opt->signal == "steps" ? identification::Signal::kSteps
                    : opt->signal == "chirp" ? identification::Signal::kChirp
                                             : identification::Signal::kPrbs;
         o.duration_s = opt->duration ? *opt->duration : (replay ? 0.0 : 120.0);
         o.rate_hz = opt->rate;
         o.u_max = opt->u_max;
         o.w_max = opt->w_max;
         o.hold_s = opt->hold;
         o.chirp_f0_hz = opt->f0;
         o.chirp_f1_hz = opt->f1;
         o.noise_u = opt->noise_u;
         o.noise_w = opt->noise_w;
         o.seed = opt->seed;
         o.noise_ar1 = opt->noise_ar;
         o.delay_s = opt->delay.value_or(0.0);
         o.pose_noise_xy = opt->pose_noise_xy;
         o.pose_noise_psi = opt->pose_noise_psi;
         if (!opt->initial.empty()) o.initial = Velocity(opt->initial[0], opt->initial[1]);
         const CommandLog commands =
             replay ? read_command_log(opt->replay) : identification::make_commands(o);
         io::FileRoles files;
         files.input(opt->replay, "command file");
         files.input(opt->robot, "robot file");
         files.inputs(read.paths(), "input file");
         files.output(opt->out, "identification log");
         files.output(opt->poses_out, "pose log");
         files.check();
         PoseLog poses;
         const IdentificationLog log =
             identification::excite(phi, commands, o, opt->poses_out.empty() ? nullptr : &poses);

         std::ostringstream settings;
         settings << "signal " << identification::signal_name(o.signal);
         if (replay)
           settings << " " << opt->replay;
         else
           settings << ", duration " << o.duration_s << " s, rate " << o.rate_hz << " Hz, u_max "
                    << o.u_max << " m/s, w_max " << o.w_max << " rad/s, hold " << o.hold_s << " s";
         std::ostringstream noise;
         noise << "noise: u " << o.noise_u << " m/s, w " << o.noise_w << " rad/s (Gaussian";
         if (o.noise_ar1 > 0.0) noise << ", AR(1) coefficient " << o.noise_ar1;
         noise << "), seed " << o.seed << "; initial u, w = " << o.initial(0) << ", "
               << o.initial(1);
         std::vector<std::string> comments = {
             "formtune excite: synthetic identification log (docs/formats.md §4)",
             "phi = " + phi_text(phi) + " (" + phi_source + ")", settings.str(), noise.str()};
         if (o.delay_s > 0.0) {
           std::ostringstream d;
           d.precision(17);
           d << "command dead time " << o.delay_s
             << " s: the robot acts at t on the command of t - " << o.delay_s;
           comments.push_back(d.str());
         }
         comments.push_back(
             "u_ref, w_ref are held from each row's t to the next; u, w are measured at t");
         if (opt->out.empty()) {
           write_identification_log(std::cout, log, comments);
         } else {
           io::write_file_atomically(opt->out, "identification log", [&](std::ostream& f) {
             write_identification_log(f, log, comments);
           });
         }
         if (!opt->poses_out.empty()) {
           std::ostringstream pn;
           pn << "pose noise: x, y " << o.pose_noise_xy << " m, psi " << o.pose_noise_psi
              << " rad (Gaussian)";
           std::vector<std::string> pose_comments = {
               "formtune excite: synthetic pose log of the wheel-axle midpoint (docs/formats.md "
               "§4)",
               "phi = " + phi_text(phi) + " (" + phi_source + ")", settings.str(), pn.str(),
               "x, y [m] and the unwrapped heading psi [rad] at t [s], from (0, 0, 0)"};
           io::write_file_atomically(opt->poses_out, "pose log", [&](std::ostream& f) {
             write_pose_log(f, poses, pose_comments);
           });
         }
         return 0;
       }});
}

}  // namespace formtune::cli
