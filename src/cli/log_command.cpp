// formtune log from-poses POSES.csv --commands COMMANDS.csv --out LOG.csv
//   [--rate HZ] [--window S] [--degree N] [--gap S] [--offset A]
// Turns a pose log (t, x, y, psi) and a command log (t, u_ref, w_ref) into an
// identification log (docs/formats.md §4) with a segment column; prints what it
// did and the lateral-velocity data-quality figure.
#include <algorithm>
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>

#include "cli/command.hpp"
#include "cli/option_checks.hpp"
#include "formtune/formats/atomic_file.hpp"
#include "formtune/models/errors.hpp"
#include "formtune/formats/identification_log.hpp"
#include "formtune/formats/pose_log_file.hpp"
#include "formtune/tuning/identification/pose_log.hpp"

namespace formtune::cli {

void add_log_command(CLI::App& app, CommandList& commands) {
  struct Options {
    std::string poses, commands, out;
    FromPosesSettings from;
  };
  auto opt = std::make_shared<Options>();
  CLI::App* log =
      app.add_subcommand("log", "Make identification logs (docs/formats.md §4) from other data");
  log->require_subcommand(1);
  CLI::App* sub = log->add_subcommand(
      "from-poses",
      "Identification log from a pose log (t,x,y,psi) and a command log (t,u_ref,w_ref): "
      "Savitzky-Golay differentiation, u along the heading, w from the unwrapped heading, "
      "commands zero-order held, segments cut at gaps");
  sub->add_option("POSES", opt->poses, "pose log: CSV with columns t, x, y, psi")->required();
  sub->add_option("--commands", opt->commands, "command log: CSV with columns t, u_ref, w_ref")
      ->required();
  sub->add_option("--out", opt->out,
                  "the identification log to write (columns t,u_ref,w_ref,u,w,segment)")
      ->required();
  sub->add_option("--rate", opt->from.rate_hz, "output rate [Hz] (default: the poses' median rate)")
      ->check(number_above(0.0));
  sub->add_option("--window", opt->from.half_window_s,
                  "smoothing half window [s] (default: max(0.1 s, 3 median pose intervals))")
      ->check(number_above(0.0));
  sub->add_option("--degree", opt->from.degree, "local polynomial degree (default 4)")
      ->check(whole_number_in(1, 5));
  sub->add_option("--gap", opt->from.max_gap_s,
                  "cut segments at pose gaps longer than this [s] (default: max(0.2 s, 10 median "
                  "intervals))")
      ->check(number_above(0.0));
  sub->add_option(
      "--offset", opt->from.offset_a,
      "distance of the pose point ahead of the wheel axle [m] (default 0), for the lateral check");

  commands.push_back(
      {log, [opt]() -> int {
         io::FileRoles files;
         files.input(opt->poses, "pose log");
         files.input(opt->commands, "command log");
         files.output(opt->out, "identification log");
         files.check();
         const PoseLog poses = read_pose_log(opt->poses);
         const CommandLog cmds = read_command_log(opt->commands);
         const FromPosesResult r = log_from_poses(poses, cmds, opt->from);
         std::size_t samples = 0;
         for (const auto& s : r.segments) samples += s.size();
         std::ostringstream settings;
         settings << "rate " << r.rate_hz << " Hz, Savitzky-Golay degree " << opt->from.degree
                  << ", half window " << r.half_window_s << " s, segments cut at pose gaps > "
                  << r.max_gap_s << " s";
         std::ostringstream quality;
         quality << std::setprecision(3) << "lateral velocity (non-holonomic residual, offset "
                 << opt->from.offset_a << " m): rms " << r.lateral_rms << " m/s, max |.| "
                 << r.lateral_max_abs << " m/s; rms u " << r.u_rms << " m/s";
         // Where the log has no velocity although the poses were not cut
         // there: the first holes by time, all of them counted.
         std::ostringstream holes;
         if (r.hole_count > 0) {
           holes << std::setprecision(10) << r.hole_samples << " samples left out in "
                 << r.hole_count << (r.hole_count == 1 ? " stretch" : " stretches")
                 << " whose smoothing window reached into a pose interval longer than the "
                    "half window (no derivative is taken across one):";
           const std::size_t shown = std::min<std::size_t>(r.holes.size(), 5);
           for (std::size_t i = 0; i < shown; ++i)
             holes << (i ? ", " : " t = ") << r.holes[i].first << "–" << r.holes[i].second << " s";
           if (r.hole_count > shown) holes << ", …";
         }
         std::vector<std::string> comments = {
             "formtune log from-poses: identification log (docs/formats.md §4) from " + opt->poses +
                 " and " + opt->commands,
             settings.str(),
             "u = xdot cos(psi) + ydot sin(psi), w = dpsi/dt (unwrapped); u_ref, w_ref the last "
             "command at or before t",
             quality.str(),
             "segment: separate stretches between pose gaps (identify fits each as an experiment)"};
         if (r.hole_count > 0) comments.push_back(holes.str());
         io::write_file_atomically(opt->out, "identification log", [&](std::ostream& f) {
           write_segmented_log(f, r.segments, comments);
         });
         std::cout << "formtune log from-poses: " << poses.size() << " poses, " << cmds.size()
                   << " commands -> " << samples << " samples in " << r.segments.size()
                   << (r.segments.size() == 1 ? " segment" : " segments") << " (" << r.gaps
                   << (r.gaps == 1 ? " gap" : " gaps") << " over " << r.max_gap_s << " s";
         if (r.dropped_segments)
           std::cout << ", " << r.dropped_segments << " stretch(es) too short, dropped";
         std::cout << ")\n  " << settings.str() << "\n  " << quality.str() << "\n";
         if (r.hole_count > 0) std::cout << "  " << holes.str() << "\n";
         std::cout << "wrote " << opt->out << "\n";
         return 0;
       }});
}

}  // namespace formtune::cli
