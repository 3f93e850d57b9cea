// The figures of the identification report (identification_report.hpp), each
// a Figure for render_figure (plot.hpp). An internal header of the report
// layer: only identification_report.cpp includes it.
#pragma once

#include <cstddef>
#include <string>

#include "formtune/reports/identification_report.hpp"
#include "formtune/reports/plot.hpp"
#include "formtune/tuning/identification/identification.hpp"

namespace formtune {

/// Measured and simulated u, w of one log against time (the `index`-th log,
/// from 0, of the set `set_title`), at most options.max_plot_points per series.
Figure log_figure(const std::string& set_title, std::size_t index,
                  const identification::LogFit& log, const IdentificationReportOptions& options);

/// Residuals (simulated − measured) of the set's logs against time, and their
/// histograms (options.histogram_bins) against the normal density of the noise
/// estimate of `r`.
Figure residual_figure(const std::string& set_title, const identification::FitQuality& q,
                       const identification::IdentificationReport& r,
                       const IdentificationReportOptions& options);

/// The residuals' autocorrelation and their cross-correlation with the
/// commands against the 95% band of white noise.
Figure adequacy_figure(const std::string& set_title, const identification::Adequacy& a);

}  // namespace formtune
