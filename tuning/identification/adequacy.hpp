// Model adequacy (internal to formtune::identification): whiteness of the
// residuals and their correlation with the commands (identification.hpp Adequacy).
#pragma once

#include <vector>

#include "formtune/tuning/identification/identification.hpp"

namespace formtune::identification::detail {

// The adequacy of residuals (simulated - measured) ru, rw against the commands
// u_ref, w_ref, all of one length n > lags, with `lags` lags and level `alpha`.
Adequacy adequacy(const std::vector<double>& ru, const std::vector<double>& rw,
                  const std::vector<double>& u_ref, const std::vector<double>& w_ref, int lags,
                  double alpha);

// The same over several logs: autocorrelations pooled (each log's lagged
// products summed, so no lag crosses from one log to the next).
Adequacy adequacy(const std::vector<const LogFit*>& logs, int lags, double alpha);

// Upper-tail probability of the chi-square distribution (Boost.Math).
double chi_square_upper_tail(double x, double dof);

}  // namespace formtune::identification::detail
