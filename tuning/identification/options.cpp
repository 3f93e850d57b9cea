// Names, defaults and validation of the identification options (identification.hpp).
#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>

#include "formtune/models/errors.hpp"
#include "formtune/tuning/identification/identification.hpp"

namespace formtune::identification {

const char* method_name(Method m) {
  return m == Method::kOutputError ? "output-error" : "equation-error";
}

const char* loss_name(Loss l) {
  switch (l) {
    case Loss::kHuber: return "huber";
    case Loss::kCauchy: return "cauchy";
    case Loss::kNone: break;
  }
  return "none";
}

const char* status_name(IdentificationStatus status) {
  return status == IdentificationStatus::kInterrupted ? "interrupted" : "ok";
}

double default_loss_scale(Loss l) {
  switch (l) {
    case Loss::kHuber: return 1.345;
    case Loss::kCauchy: return 2.385;
    case Loss::kNone: break;
  }
  return 0.0;
}

std::string IdentificationSettings::validate() const {
  // "identification option FIELD = VALUE: RULE", for the first broken rule.
  auto fail = [](const std::string& field, double value, const std::string& rule) {
    std::ostringstream msg;
    msg << "identification option " << field << " = " << value << ": " << rule;
    return msg.str();
  };
  for (int i = 0; i < 6; ++i) {
    if (fixed[i] && !std::isfinite(*fixed[i]))
      return fail(std::string("fix ") + kPhiNames[i], *fixed[i], "must be finite");
    if (fixed[i] && i < 2 && !(*fixed[i] > 0.0))
      return fail(std::string("fix ") + kPhiNames[i], *fixed[i], "must be > 0");
    if (!std::isfinite(initial_guess[i]))
      return fail("initial_guess", initial_guess[i], "must be finite");
  }
  if (!(initial_guess[0] > 0.0) || !(initial_guess[1] > 0.0))
    return fail("initial_guess phi1/phi2", std::min(initial_guess[0], initial_guess[1]),
                "must be > 0");
  if (!(loss_scale >= 0.0) || !std::isfinite(loss_scale))
    return fail("loss_scale", loss_scale, "must be >= 0 (0 = default)");
  if (!(shooting_segment_s > 0.0))
    return fail("shooting_segment_s", shooting_segment_s, "must be > 0");
  if (!(continuity_weight > 0.0))
    return fail("continuity_weight", continuity_weight, "must be > 0");
  if (!(max_step_s > 0.0)) return fail("max_step_s", max_step_s, "must be > 0");
  if (derivative.degree < 1 || derivative.degree > 5)
    return fail("derivative.degree", derivative.degree, "must be in 1..5");
  if (!(derivative.half_window_s > 0.0))
    return fail("derivative.half_window_s", derivative.half_window_s, "must be > 0");
  if (!(max_delay_s > 0.0) || !std::isfinite(max_delay_s))
    return fail("max_delay_s", max_delay_s, "must be > 0");
  if (delay_s && !(*delay_s >= 0.0 && *delay_s <= max_delay_s))
    return fail("delay_s", *delay_s, "must be in [0, max_delay_s]");
  if (delay_s && estimate_delay)
    return fail("delay_s", *delay_s, "cannot be given when the delay is estimated");
  if (estimate_delay && method == Method::kEquationError)
    return fail("estimate_delay", 1, "needs the output-error method");
  if (!(adequacy_alpha > 0.0 && adequacy_alpha < 1.0))
    return fail("adequacy_alpha", adequacy_alpha, "must be in (0, 1)");
  if (adequacy_lags < 1) return fail("adequacy_lags", adequacy_lags, "must be >= 1");
  if (max_iterations <= 0) return fail("max_iterations", max_iterations, "must be > 0");
  if (num_threads < 0) return fail("num_threads", num_threads, "must be >= 0");
  if (!(rank_tolerance > 0.0 && rank_tolerance < 1.0))
    return fail("rank_tolerance", rank_tolerance, "must be in (0, 1)");
  return {};
}

}  // namespace formtune::identification
