// Synthetic logs for the identification tests, made by the code `formtune
// excite` runs (tuning/identification/excitation.hpp).
#pragma once

#include "formtune/tuning/identification/excitation.hpp"

namespace formtune::identification::testing {

inline IdentificationLog make_log(const Phi& phi, double noise, std::uint64_t seed,
                                  Signal signal = Signal::kPrbs, double duration_s = 120.0,
                                  double rate_hz = 50.0) {
  ExcitationSettings o;
  o.signal = signal;
  o.duration_s = duration_s;
  o.rate_hz = rate_hz;
  o.noise_u = noise;
  o.noise_w = noise;
  o.seed = seed;
  IdentificationLog log = excite(phi, make_commands(o), o);
  log.source = "synthetic-" + std::to_string(seed) + ".csv";
  return log;
}

}  // namespace formtune::identification::testing
