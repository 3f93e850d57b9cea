// The results of an identification as files: the `identify --json` object
// (also DIR/identification.json of `identify --report DIR`), the
// identified-robot file's content (what `identify --out` writes) and the
// per-log fit tables DIR/fits/STEM.csv of the report.
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "formtune/formats/identified_robot.hpp"
#include "formtune/tuning/identification/identification.hpp"

namespace formtune {

/// The `identify --json` object (docs/identification.md): phi, std_error, ci95,
/// correlation, covariance, fit, validation, unidentifiable, reasons, fixed,
/// method, loss, samples, files, noise, residual_variance, equation_error_phi,
/// solver, interrupted, out (`out_path`, null when empty). Values the data do
/// not determine are null, never NaN.
nlohmann::json identification_json(const identification::IdentificationReport& report,
                                   const std::string& out_path = "");

/// The identified-robot file's content (docs/formats.md §5) for a report:
/// what `identify --out` writes.
IdentifiedRobot identified_robot_of(const identification::IdentificationReport& report);

/// Writes one log's fit table (t, u_ref, w_ref, u, w, u_sim, w_sim, every
/// sample, after a comment line naming the log) to `path`, atomically.
void write_fit_csv(const std::filesystem::path& path, const identification::LogFit& log);

}  // namespace formtune
