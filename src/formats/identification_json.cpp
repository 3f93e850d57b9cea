#include "formtune/formats/identification_json.hpp"

#include <iomanip>
#include <optional>
#include <ostream>
#include <vector>

#include "formtune/formats/atomic_file.hpp"
#include "formtune/formats/csv.hpp"

namespace formtune {

namespace {

using identification::ChannelFit;
using identification::FitQuality;
using identification::IdentificationReport;
using identification::LogFit;

nlohmann::json opt_number(const std::optional<double>& v) {
  return v ? nlohmann::json(*v) : nlohmann::json(nullptr);
}

nlohmann::json channel_json(const ChannelFit& c) {
  return {{"nrmse", opt_number(c.nrmse_pct)},
          {"rms", c.rms},
          {"mean", c.mean},
          {"max_abs", c.max_abs},
          {"outliers", c.outliers}};
}

nlohmann::json whiteness_json(const identification::Whiteness& w) {
  return {{"white", w.white},
          {"rejected_lags", w.rejected_lags},
          {"ljung_box", {{"q", w.ljung_box_q}, {"p_value", w.p_value}}},
          {"lags_outside_band", w.lags_outside_band},
          {"autocorrelation", w.autocorrelation},
          {"lag_p_values", w.lag_p_values}};
}

nlohmann::json adequacy_json(const identification::Adequacy& a) {
  nlohmann::json cross = nlohmann::json::array();
  for (const auto& c : a.cross)
    cross.push_back({{"residual", c.residual},
                     {"command", c.command},
                     {"max_abs", c.max_abs},
                     {"max_lag", c.max_lag},
                     {"statistic", c.statistic},
                     {"p_value", c.p_value},
                     {"uncorrelated", c.uncorrelated},
                     {"values", c.values}});
  return {{"white", a.white},
          {"uncorrelated_with_commands", a.uncorrelated_with_commands},
          {"alpha", a.alpha},
          {"lags", a.lags},
          {"band", a.band},
          {"samples", a.samples},
          {"holm",
           {{"hypotheses", a.hypotheses},
            {"p_value", a.p_value},
            {"channel", a.p_value_channel},
            {"lag", a.p_value_lag}}},
          {"ljung_box",
           {{"u", {{"q", a.u.ljung_box_q}, {"p_value", a.u.p_value}, {"dof", a.lags}}},
            {"w", {{"q", a.w.ljung_box_q}, {"p_value", a.w.p_value}, {"dof", a.lags}}}}},
          {"u", whiteness_json(a.u)},
          {"w", whiteness_json(a.w)},
          {"cross_correlation", cross}};
}

nlohmann::json fit_json(const FitQuality& q) {
  nlohmann::json logs = nlohmann::json::array();
  for (const auto& l : q.logs)
    logs.push_back({{"file", l.source},
                    {"samples", l.t_s.size()},
                    {"u_nrmse", opt_number(l.u.nrmse_pct)},
                    {"w_nrmse", opt_number(l.w.nrmse_pct)},
                    {"adequacy", adequacy_json(l.adequacy)}});
  return {{"u_nrmse", opt_number(q.u.nrmse_pct)},
          {"w_nrmse", opt_number(q.w.nrmse_pct)},
          {"u", channel_json(q.u)},
          {"w", channel_json(q.w)},
          {"samples", q.samples},
          {"files", q.files},
          {"adequacy", adequacy_json(q.adequacy)},
          {"logs", logs}};
}

}  // namespace

IdentifiedRobot identified_robot_of(const IdentificationReport& report) {
  IdentifiedRobot robot;
  robot.phi = report.phi;
  robot.std_error = report.std_error;
  robot.covariance = report.covariance;
  robot.unidentifiable = report.unidentifiable;
  for (int i = 0; i < 6; ++i)
    if (report.fixed[i]) robot.fixed.push_back(kPhiNames[i]);
  robot.files = report.fit.files;
  robot.method = identification::method_name(report.method);
  robot.loss = identification::loss_name(report.loss);
  robot.samples = report.samples;
  robot.delay_s = report.delay_s;
  return robot;
}

nlohmann::json identification_json(const IdentificationReport& r, const std::string& out_path) {
  nlohmann::json j;
  j["phi"] = std::vector<double>(r.phi.data(), r.phi.data() + 6);
  j["std_error"] = nlohmann::json::array();
  j["ci95"] = nlohmann::json::array();
  j["correlation"] = nlohmann::json::array();
  for (int i = 0; i < 6; ++i) {
    j["std_error"].push_back(opt_number(r.std_error[i]));
    j["ci95"].push_back(r.ci95[i] ? nlohmann::json({r.ci95[i]->first, r.ci95[i]->second})
                                  : nlohmann::json(nullptr));
    nlohmann::json row = nlohmann::json::array();
    for (int k = 0; k < 6; ++k) row.push_back(opt_number(r.correlation[i][k]));
    j["correlation"].push_back(row);
  }
  nlohmann::json cov = nlohmann::json::array();
  for (int i = 0; i < 6; ++i) {
    nlohmann::json row = nlohmann::json::array();
    for (int k = 0; k < 6; ++k) row.push_back(r.covariance(i, k));
    cov.push_back(row);
  }
  j["covariance"] = cov;
  j["fit"] = fit_json(r.fit);
  j["validation"] = r.validation ? fit_json(*r.validation) : nlohmann::json(nullptr);
  j["unidentifiable"] = r.unidentifiable;
  nlohmann::json reasons = nlohmann::json::object();
  for (const auto& [name, why] : r.reasons) reasons[name] = why;
  j["reasons"] = reasons;
  nlohmann::json fixed = nlohmann::json::array();
  for (int i = 0; i < 6; ++i)
    if (r.fixed[i]) fixed.push_back(kPhiNames[i]);
  j["fixed"] = fixed;
  j["method"] = identification::method_name(r.method);
  j["loss"] = {{"type", identification::loss_name(r.loss)},
               {"scale", r.loss == identification::Loss::kNone ? nlohmann::json(nullptr)
                                                               : nlohmann::json(r.loss_scale)}};
  j["samples"] = r.samples;
  j["files"] = r.fit.files;
  j["noise"] = {{"u", r.noise_u}, {"w", r.noise_w}};
  j["residual_variance"] = r.residual_variance;
  j["delay_s"] = opt_number(r.delay_s);
  j["delay"] = r.delay_s
                   ? nlohmann::json{{"at_bound", r.delay_at_bound},
                                    {"estimated", r.delay_estimated},
                                    {"std_error", opt_number(r.delay_std_error)},
                                    {"ci95", r.delay_ci95 ? nlohmann::json({r.delay_ci95->first,
                                                                            r.delay_ci95->second})
                                                          : nlohmann::json(nullptr)}}
                   : nlohmann::json(nullptr);
  if (r.honest) {
    nlohmann::json se = nlohmann::json::array(), ci = nlohmann::json::array();
    for (int i = 0; i < 6; ++i) {
      se.push_back(opt_number(r.honest->std_error[i]));
      ci.push_back(r.honest->ci95[i]
                       ? nlohmann::json({r.honest->ci95[i]->first, r.honest->ci95[i]->second})
                       : nlohmann::json(nullptr));
    }
    j["honest"] = {
        {"method", r.honest->method},
        {"bandwidth", r.honest->bandwidth},
        {"std_error", se},
        {"ci95", ci},
        {"delay_std_error", opt_number(r.honest->delay_std_error)},
        {"delay_ci95", r.honest->delay_ci95 ? nlohmann::json({r.honest->delay_ci95->first,
                                                              r.honest->delay_ci95->second})
                                            : nlohmann::json(nullptr)}};
  } else {
    j["honest"] = nullptr;
  }
  j["adequacy"] = adequacy_json(r.fit.adequacy);
  j["equation_error_phi"] =
      std::vector<double>(r.equation_error_phi.data(), r.equation_error_phi.data() + 6);
  nlohmann::json stages = nlohmann::json::array();
  for (const auto& s : r.stages)
    stages.push_back({{"stage", s.name},
                      {"iterations", s.iterations},
                      {"initial_cost", s.initial_cost},
                      {"final_cost", s.final_cost},
                      {"termination", s.termination},
                      {"time_s", s.time_s}});
  j["solver"] = stages;
  j["interrupted"] = r.status == identification::IdentificationStatus::kInterrupted;
  j["out"] = out_path.empty() ? nlohmann::json(nullptr) : nlohmann::json(out_path);
  return j;
}

void write_fit_csv(const std::filesystem::path& path, const LogFit& log) {
  io::AtomicFile file(path, "fit table");
  std::ostream& out = file.stream();
  put_comment_line(
      out, log.source + ": measured and simulated velocities (residual = simulated - measured)");
  out << "t,u_ref,w_ref,u,w,u_sim,w_sim\n" << std::setprecision(10);
  for (std::size_t k = 0; k < log.t_s.size(); ++k)
    out << log.t_s[k] << "," << log.u_ref[k] << "," << log.w_ref[k] << "," << log.u_measured[k]
        << "," << log.w_measured[k] << "," << log.u_simulated[k] << "," << log.w_simulated[k]
        << "\n";
  file.commit();
}

}  // namespace formtune
