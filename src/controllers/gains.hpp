// Cascade names and gains (docs/model.md §4). Every gain has the paper's value
// (Section 4) as its in-class default.
#pragma once

#include <Eigen/Core>
#include <array>
#include <optional>
#include <string>
#include <string_view>

#include "formtune/models/formation.hpp"
#include "formtune/models/robot.hpp"

namespace formtune {

using Vec2 = Eigen::Vector2d;

/// Outer formation law: PD, eq. (5), or sliding mode, eqs. (6)–(8).
enum class OuterLaw { kPd, kSmc };
/// Inner dynamic compensation: none, inverse dynamics (9)–(11), or sliding
/// mode on the velocity dynamics (12)–(17).
enum class InnerLaw { kNone, kDi, kSmcv };

/// One of the six cascades, named OUTER[-INNER]: pd, smc, pd-di, pd-smcv,
/// smc-smcv, smc-di.
struct CascadeKind {
  OuterLaw outer = OuterLaw::kPd;
  InnerLaw inner = InnerLaw::kSmcv;
  friend bool operator==(const CascadeKind&, const CascadeKind&) = default;
};

/// The six names, in the order of the paper's tables, then smc-di.
inline constexpr std::array<std::string_view, 6> kCascadeNames = {"pd",  "pd-di",    "pd-smcv",
                                                                  "smc", "smc-smcv", "smc-di"};

std::optional<CascadeKind> parse_cascade_name(std::string_view name);
std::string cascade_name(CascadeKind kind);

/// Switching function sig(s) of the inner SMCV (eq. (17)), docs/model.md §4.
enum class SwitchFunction { kSigmoid, kTanh, kSat, kSign };
std::optional<SwitchFunction> parse_switch_function(std::string_view name);
std::string_view switch_function_name(SwitchFunction f);

/// All gains of all cascades; a cascade reads the ones it uses. Vectors are
/// per component of q (6) or per velocity channel (u, w) shared by the three
/// robots (2). All must be > 0.
struct Gains {
  Vec6 k1 = (Vec6() << 1, 1, 2, 5, 1, 1).finished();  ///< PD (5); the paper's "[11251]" + a sixth 1
  Vec6 lambda_pF = Vec6::Ones();                      ///< SMC surface (8)
  Vec6 lambda_iF = Vec6::Ones();
  Vec6 delta_c = Vec6::Constant(0.6);     ///< SMC switching gain (7)
  Vec6 boundary_F = Vec6::Constant(0.5);  ///< s / (|s| + boundary_F) in (7)
  Vec2 QD = Vec2::Constant(7.0);          ///< DI (11)
  Vec2 lambda_pV = Vec2::Ones();          ///< SMCV surface (13)
  Vec2 lambda_iV = Vec2::Ones();
  Vec2 kV = Vec2::Constant(1.5);             ///< SMCV switching gain (17)
  Vec2 switch_width = Vec2::Constant(0.05);  ///< width of sig(s): our choice
  SwitchFunction switch_function = SwitchFunction::kSigmoid;
};

/// Names of the numeric gains and how many values each holds (6 outer, 2 inner).
struct GainInfo {
  std::string_view name;
  int size;
};
inline constexpr std::array<GainInfo, 10> kGainInfo = {{{"k1", 6},
                                                        {"lambda_pF", 6},
                                                        {"lambda_iF", 6},
                                                        {"delta_c", 6},
                                                        {"boundary_F", 6},
                                                        {"QD", 2},
                                                        {"lambda_pV", 2},
                                                        {"lambda_iV", 2},
                                                        {"kV", 2},
                                                        {"switch_width", 2}}};

/// Mutable access to a numeric gain by name (nullptr data if unknown), so
/// file loaders and the tuner share one table of names.
struct GainRef {
  double* data = nullptr;
  int size = 0;
};
GainRef gain_by_name(Gains& gains, std::string_view name);
inline const double* gain_by_name(const Gains& gains, std::string_view name) {
  return gain_by_name(const_cast<Gains&>(gains), name).data;
}

/// Whether a cascade reads the numeric gain `name`.
bool cascade_uses_gain(CascadeKind kind, std::string_view name);

/// Empty if every gain is finite and > 0, otherwise "name: what is wrong".
std::string validate_gains(const Gains& gains);

}  // namespace formtune
