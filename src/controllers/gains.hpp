// Cascade names and gains (docs/model.md §4). Every gain has the paper's value
// (Section 4) as its in-class default; for_each_gain is the one list of them.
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

/// The one list of the numeric gains (docs/model.md §4.6) on a scalar S:
/// double for the simulator and the robot (Gains), a ceres::Jet seeded with
/// the directions of the tuned values for the exact gradient of the tuning
/// cost (formtune/simulation/sensitivity.hpp). The laws are templates on the
/// gain set, so both run the same code. Every gain has the paper's value
/// (Section 4) as its in-class default. Vectors are per component of q (6) or
/// per velocity channel (u, w) shared by the robots (2). All must be > 0.
///
/// The field list is written once, in for_each_gain below: names, sizes,
/// which cascade reads which gain, lookups by name, validation, seeding, the
/// readers, writers and fingerprints all walk it.
template <typename S>
struct GainsT {
  /// One value per formation variable: 6 for the triangle, 2N for the
  /// virtual structure of N robots (docs/model.md §4.6), in fixed storage.
  using FormationS = QVecT<S, kAnyFormation>;
  using Vec2S = Eigen::Matrix<S, 2, 1>;
  FormationS k1 = (Vec6() << 1, 1, 2, 5, 1, 1)
                      .finished()
                      .cast<S>();  ///< PD (5); the paper's "[11251]" + a sixth 1
  FormationS lambda_pF = FormationS::Constant(6, S(1.0));  ///< SMC surface (8)
  FormationS lambda_iF = FormationS::Constant(6, S(1.0));
  FormationS delta_c = FormationS::Constant(6, S(0.6));     ///< SMC switching gain (7)
  FormationS boundary_F = FormationS::Constant(6, S(0.5));  ///< s / (|s| + boundary_F) in (7)
  Vec2S QD = Vec2S::Constant(S(7.0));                       ///< DI (11)
  Vec2S lambda_pV = Vec2S::Constant(S(1.0));                ///< SMCV surface (13)
  Vec2S lambda_iV = Vec2S::Constant(S(1.0));
  Vec2S kV = Vec2S::Constant(S(1.5));             ///< SMCV switching gain (17)
  Vec2S switch_width = Vec2S::Constant(S(0.05));  ///< width of sig(s): our choice
  SwitchFunction switch_function = SwitchFunction::kSigmoid;

  /// The formation gains' size (6, or 2N).
  int formation_size() const { return static_cast<int>(k1.size()); }
};
using Gains = GainsT<double>;

/// Which part of a cascade reads a gain.
enum class GainUser { kPdOuter, kSmcOuter, kDiInner, kSmcvInner };

/// A numeric gain's name, how many values it holds and which law reads it.
struct GainInfo {
  std::string_view name;
  /// 2 for the inner gains (one per velocity channel u, w, shared by the
  /// robots); 0 for the formation gains, which hold one value per formation
  /// variable (size_for).
  int channel_size;
  GainUser used_by;

  bool per_formation_variable() const { return channel_size == 0; }
  /// The values it holds in a formation of `formation_size` variables (6 for
  /// the triangle, 2N for N robots in the virtual structure).
  constexpr int size_for(int formation_size) const {
    return channel_size ? channel_size : formation_size;
  }
};

/// Calls visit(info, member) for every numeric gain of `gains` (a GainsT<S>,
/// const or not), in the order of docs/model.md §4.6: the one field list.
template <typename GainSet, typename Visitor>
constexpr void for_each_gain(GainSet& gains, Visitor&& visit) {
  visit(GainInfo{"k1", 0, GainUser::kPdOuter}, gains.k1);
  visit(GainInfo{"lambda_pF", 0, GainUser::kSmcOuter}, gains.lambda_pF);
  visit(GainInfo{"lambda_iF", 0, GainUser::kSmcOuter}, gains.lambda_iF);
  visit(GainInfo{"delta_c", 0, GainUser::kSmcOuter}, gains.delta_c);
  visit(GainInfo{"boundary_F", 0, GainUser::kSmcOuter}, gains.boundary_F);
  visit(GainInfo{"QD", 2, GainUser::kDiInner}, gains.QD);
  visit(GainInfo{"lambda_pV", 2, GainUser::kSmcvInner}, gains.lambda_pV);
  visit(GainInfo{"lambda_iV", 2, GainUser::kSmcvInner}, gains.lambda_iV);
  visit(GainInfo{"kV", 2, GainUser::kSmcvInner}, gains.kV);
  visit(GainInfo{"switch_width", 2, GainUser::kSmcvInner}, gains.switch_width);
}

namespace detail {
/// The field list's members without values, for the compile-time table
/// below (Eigen's vectors are not constexpr; for_each_gain only names them).
struct GainShapes {
  int k1, lambda_pF, lambda_iF, delta_c, boundary_F, QD, lambda_pV, lambda_iV, kV, switch_width;
};
constexpr int count_gains() {
  GainShapes shapes{};
  int n = 0;
  for_each_gain(shapes, [&](const GainInfo&, const auto&) { ++n; });
  return n;
}
}  // namespace detail

/// Every numeric gain's GainInfo, in for_each_gain's order (derived from it).
inline constexpr auto kGainInfo = [] {
  std::array<GainInfo, detail::count_gains()> table{};
  detail::GainShapes shapes{};
  int i = 0;
  for_each_gain(shapes, [&](const GainInfo& info, const auto&) { table[i++] = info; });
  return table;
}();

/// The GainInfo of the numeric gain `name`, or nullptr if there is none.
constexpr const GainInfo* gain_info(std::string_view name) {
  for (const GainInfo& info : kGainInfo)
    if (info.name == name) return &info;
  return nullptr;
}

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

/// The defaults of the virtual structure of `robots` robots (docs/model.md
/// §4.6): every formation gain's paper value for each of the 2N variables,
/// k1 = 1 for the shape variables (rho1, bx_i, by_i: the paper's d1, d2
/// value) and the paper's 5, 1, 1 for xc, yc, theta. The inner gains are
/// the paper's. For robots = 3 this is not the triangle's Gains{} (its q is
/// another set of variables).
Gains virtual_structure_gains(int robots);

/// Empty if every formation gain of `gains` holds `formation_size` values;
/// else "name: expected 6 values (2N = 6 for 3 robots), got 4".
std::string formation_gain_size_problem(const Gains& gains, int formation_size);

/// Whether a cascade reads the numeric gain `name`.
bool cascade_uses_gain(CascadeKind kind, std::string_view name);

/// Empty if every gain is finite and > 0, otherwise "name: what is wrong".
std::string validate_gains(const Gains& gains);

}  // namespace formtune
