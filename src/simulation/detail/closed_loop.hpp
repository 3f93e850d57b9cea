// The closed-loop right-hand sides of one scenario (docs/model.md §5, §6), on plain
// arrays, shared by the simulator (simulator.cpp), the sampled plant
// (plant_between_samples.hpp) and the gradient's passes (sensitivity.cpp), and
// exposed for the no-allocation test and the benchmarks. Internal to
// formtune_simulation.
//
// State layouts:
//   continuous: y[27] = robots (x, y, psi, u, w) × 3, z_F (6), z_V (6);
//               the 19 metric integrands are a separate quadrature right-hand side.
//   sampled:    y[34] = robots (15), then the 19 metric integrals as states
//               (ISE 6, ∫ q~ 6, ∫ t q~ 6, effort 1), under the held command.
#pragma once

#include <atomic>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <string>
#include <type_traits>

#include "formtune/controllers/vector_math.hpp"
#include "formtune/simulation/continuous_control.hpp"
#include "formtune/simulation/simulator.hpp"

namespace formtune::detail {

inline constexpr int kRobotStates = 15;                // (x, y, psi, u, w) × 3
inline constexpr int kLoopStates = kRobotStates + 12;  // + z_F (6) + z_V (6)
// ISE 6, ∫ q~ 6, ∫ t q~ 6 (IAE and ITAE come from these: absolute_integrals.hpp), effort 1.
inline constexpr int kQuadratures = 19;
// Where each group starts among the 19.
inline constexpr int kSignedErrorIntegrals = 6, kTimedSignedErrorIntegrals = 12,
                     kEffortIntegral = 18;
inline constexpr int kSampledStates = kRobotStates + kQuadratures;
inline constexpr long kMaxStepsPerCall = 200000;  // a bound, so a chattering loop cannot hang

/// The same layouts for N robots (the virtual structure, docs/model.md §5):
/// robots (5 N), z_F and z_V (2 N each); the metric integrals ISE, ∫ q~,
/// ∫ t q~ (2 N each) and effort. LoopLayout{3} gives the constants above.
struct LoopLayout {
  int robots = 3;
  constexpr int q() const { return 2 * robots; }
  constexpr int robot_states() const { return 5 * robots; }
  constexpr int loop_states() const { return robot_states() + 2 * q(); }
  constexpr int quadratures() const { return 3 * q() + 1; }
  constexpr int signed_error_integrals() const { return q(); }
  constexpr int timed_signed_error_integrals() const { return 2 * q(); }
  constexpr int effort_integral() const { return 3 * q(); }
  constexpr int sampled_states() const { return robot_states() + quadratures(); }
};
static_assert(LoopLayout{3}.loop_states() == kLoopStates &&
              LoopLayout{3}.quadratures() == kQuadratures &&
              LoopLayout{3}.effort_integral() == kEffortIntegral &&
              LoopLayout{3}.sampled_states() == kSampledStates);

/// The number of robots of formation size D with `size` variables (3 for
/// the triangle, known at compile time).
template <int D>
constexpr int robots_of(int size) {
  if constexpr (D == kTriangle)
    return 3;
  else
    return size / 2;
}

/// "t = 12.3 s: " in front of a failure's reason (docs/model.md §5.4).
inline std::string time_prefix(double t) {
  std::ostringstream os;
  os.precision(6);
  os << "t = " << t << " s: ";
  return os.str();
}

/// For a run refused at t = 0 because its robots start in a line (the
/// triangle's collinear fold, docs/model.md §2.5): how far robot 3 is off the
/// line through robots 1 and 2, and how far the reference shape puts it.
inline std::string collinear_start_hint(const Scenario& s) {
  const Eigen::Vector2d r1 = s.initial[0].head<2>(), r2 = s.initial[1].head<2>(),
                        r3 = s.initial[2].head<2>();
  const Eigen::Vector2d a = r2 - r1, b = r3 - r1;
  const double base = a.norm();
  if (!(base > 0.0)) return "";
  const double off_m = std::abs(a.x() * b.y() - a.y() * b.x()) / base;
  const double wanted_m = s.reference.d2_m * std::sin(s.reference.beta_rad);
  std::ostringstream os;
  os.precision(3);
  os << "; at the start robot 3 is " << off_m
     << " m off the line through robots 1 and 2, where the reference shape puts it d2 sin(beta) = "
     << wanted_m << " m off: move robot 2 or 3 off that line (initial[1], initial[2])";
  return os.str();
}

/// The hint above appended to a run that ended at t = 0 on a collinear
/// start; simulate() and the gradient's run both call it, so their messages
/// stay the same.
inline void add_start_hint(const Scenario& s, SimulationResult& result) {
  if (result.status == SimulationStatus::kDegenerateFormation && result.failure_time_s == 0.0 &&
      result.message.find("collinear") != std::string::npos)
    result.message += collinear_start_hint(s);
}

/// "t = <t> s: <reason>" (docs/model.md §5.4); a divergence reads
/// "diverged at t = <t> s: <which bound>".
inline std::string failure_message(SimulationStatus status, double t, const std::string& reason) {
  if (status == SimulationStatus::kDiverged) return "diverged at " + time_prefix(t) + reason;
  return time_prefix(t) + reason;
}

inline std::string too_much_work(long max_steps) {
  return "too much work: more than " + std::to_string(max_steps) +
         " integrator steps (SimulateOptions::max_steps)";
}

/// The robots' part of a state array, (x, y, psi, u, w) of robots 1, 2, 3,
/// as the controller's formation state: on double for the simulator, on the
/// gradient's Jets for its passes (sensitivity.cpp), one layout for all.
template <typename S, int D>
void unpack_robots(const S* y, FormationStateT<S, D>& x) {
  for (int i = 0; i < x.robots(); ++i) {
    const S* r = y + 5 * i;
    x.h(2 * i) = r[0];
    x.h(2 * i + 1) = r[1];
    x.psi(i) = r[2];
    x.U(2 * i) = r[3];
    x.U(2 * i + 1) = r[4];
  }
}
template <typename S>
FormationStateT<S> unpack_robots(const S* y) {
  FormationStateT<S> x;
  unpack_robots(y, x);
  return x;
}

/// Every value finite: on double Eigen's vectorized test, on a Jet its values.
template <typename S, int D>
bool all_values_finite(const QVecT<S, D>& v) {
  if constexpr (std::is_same_v<S, double>) return v.allFinite();
  for (int k = 0; k < v.size(); ++k)
    if (!std::isfinite(scalar_value(v(k)))) return false;
  return true;
}

/// The plant derivative of the three robots under the commands U_ref: the
/// templated model of models/robot.hpp (docs/model.md §1), on the state
/// arrays, on double or the gradient's Jets; the three headings' sin and cos
/// in one vector call (controllers/vector_math.hpp).
template <typename S, int D>
void plant_derivative(const Phi& phi, double a_m, const S* y, const QVecT<S, D>& U_ref, S* ydot) {
  auto robot = [&](int i, const S& c, const S& s) {
    const S* r = y + 5 * i;
    const Eigen::Matrix<S, 3, 1> k = unicycle_kinematics<S>(c, s, r[3], r[4], a_m);
    const VelocityT<S> d =
        velocity_dynamics<S, double>(phi, r[3], r[4], U_ref(2 * i), U_ref(2 * i + 1));
    for (int j = 0; j < 3; ++j) ydot[5 * i + j] = k(j);
    ydot[5 * i + 3] = d(0);
    ydot[5 * i + 4] = d(1);
  };
  if constexpr (D == kTriangle) {
    const S psi[3] = {y[2], y[7], y[12]};
    S s[3], c[3];
    sin_cos_each(psi, s, c);
    for (int i = 0; i < 3; ++i) robot(i, c[i], s[i]);
  } else {
    using std::cos;
    using std::sin;
    for (int i = 0; i < static_cast<int>(U_ref.size()) / 2; ++i)
      robot(i, cos(y[5 * i + 2]), sin(y[5 * i + 2]));
  }
}

/// The same derivative in continuous mode, where the control step at this
/// state has already computed the points' velocities hdot = J_R(psi) U
/// (ControlOutput::h_dot, the kinematics of paper eq. (1)): psidot = w and
/// the velocity dynamics under U_ref. Saves the three headings' sin and cos
/// a second time.
template <typename S, int D>
void plant_derivative_after_step(const Phi& phi, const S* y, const ControlOutputT<S, D>& step,
                                 S* ydot) {
  for (int i = 0; i < robots_of<D>(static_cast<int>(step.U_ref.size())); ++i) {
    const S* r = y + 5 * i;
    const VelocityT<S> d =
        velocity_dynamics<S, double>(phi, r[3], r[4], step.U_ref(2 * i), step.U_ref(2 * i + 1));
    ydot[5 * i] = step.h_dot(2 * i);
    ydot[5 * i + 1] = step.h_dot(2 * i + 1);
    ydot[5 * i + 2] = r[4];
    ydot[5 * i + 3] = d(0);
    ydot[5 * i + 4] = d(1);
  }
}

/// The integrands of the metric integrals of docs/model.md §6 at time t (on
/// double, or on the gradient's Jets): q~_j^2 (ISE), then the smooth signed
/// q~_j and t q~_j whose integrals give IAE and ITAE step by step
/// (absolute_integrals.hpp), then |U_ref|^2 (effort).
template <typename S, int D>
void metric_integrands(double t, const QVecT<S, D>& q_error, const QVecT<S, D>& U_ref, S* yQdot) {
  const int n = D == kTriangle ? 6 : static_cast<int>(q_error.size());
  const LoopLayout L{n / 2};
  for (int j = 0; j < n; ++j) {
    yQdot[j] = q_error(j) * q_error(j);
    yQdot[L.signed_error_integrals() + j] = q_error(j);
    yQdot[L.timed_signed_error_integrals() + j] = t * q_error(j);
  }
  if constexpr (std::is_same_v<S, double>) {
    yQdot[L.effort_integral()] = U_ref.squaredNorm();
  } else {
    S sum = U_ref(0) * U_ref(0);
    for (int k = 1; k < n; ++k) sum += U_ref(k) * U_ref(k);
    yQdot[L.effort_integral()] = sum;
  }
}

/// q~ = q_d - q(h) (theta wrapped to (-pi, pi]) without the reference's
/// derivatives: what the sampled-mode metrics need between samples. With
/// theta tangent, theta_d - theta is taken as one atan2 of the angle between
/// the path tangent (x', y') and r1 - centroid (same value, one atan2 fewer).
template <typename S>
Vec6T<S> formation_error(const ReferenceSpec& ref, double t, const Vec6T<S>& h) {
  using std::abs;
  using std::atan2;
  using std::sqrt;
  const PathDerivatives p = centroid_path(ref, t);
  const S ax = h(2) - h(0), ay = h(3) - h(1);
  const S bx = h(4) - h(0), by = h(5) - h(1);
  const S xc = (h(0) + h(2) + h(4)) / 3.0, yc = (h(1) + h(3) + h(5)) / 3.0;
  const S X = h(0) - xc, Y = h(1) - yc;
  Vec6T<S> e;
  e(kD1) = ref.d1_m - sqrt(ax * ax + ay * ay);
  e(kD2) = ref.d2_m - sqrt(bx * bx + by * by);
  e(kBeta) = ref.beta_rad - atan2(abs(ax * by - ay * bx), ax * bx + ay * by);
  e(kXc) = p.x[0] - xc;
  e(kYc) = p.y[0] - yc;
  const HeadingSource source = heading_source(ref, p);
  if (source == HeadingSource::kTangent) {
    // theta_d = atan2(x', y'), theta = atan2(X, Y), both from +y toward +x:
    // sin(theta_d - theta) ∝ x' Y - y' X, cos(theta_d - theta) ∝ y' Y + x' X.
    const double xp = p.x[1], yp = p.y[1];
    e(kTheta) = atan2(xp * Y - yp * X, yp * Y + xp * X);
  } else {
    e(kTheta) = wrap_angle(heading_value(ref, source, t) - atan2(X, Y));
  }
  return e;
}

/// q~ = q_d - q(h) of the virtual structure (theta wrapped), from the
/// reference's values (docs/model.md §2.7, §3.6): its derivatives are
/// computed and not used. No allocation (fixed storage).
template <typename S>
QVecT<S, kAnyFormation> formation_error(const ReferenceSpec& ref, double t,
                                        const QVecT<S, kAnyFormation>& h) {
  const int n = static_cast<int>(h.size());
  ReferenceSampleN r(n);
  ShapeAtTime shape(n / 2);
  evaluate_reference(ref, t, r, shape);
  QVecT<S, kAnyFormation> q(n);
  cluster_q<S>(h, q);
  QVecT<S, kAnyFormation> e(n);
  for (int j = 0; j < n; ++j) e(j) = r.q_d(j) - q(j);
  e(n - 1) = wrap_angle(e(n - 1));
  return e;
}

/// The first failure a right-hand side sees, and the caller's stop flag.
struct RhsFailure {
  /// The caller's stop flag, seen at every right-hand-side evaluation.
  bool stopped(double t) {
    if (!stop_ || !stop_->load(std::memory_order_relaxed)) return false;
    fail(SimulationStatus::kInterrupted, t, "interrupted");
    return true;
  }

  /// On double, or on the gradient's Jets: their values decide, as they do
  /// every step size (dormand_prince.hpp).
  template <typename S>
  bool finite_or_fail(double t, const S* v, int n, const char* what) {
    for (int k = 0; k < n; ++k) {
      if (!std::isfinite(scalar_value(v[k]))) {
        fail(SimulationStatus::kNonFinite, t, std::string("non-finite ") + what);
        return false;
      }
    }
    return true;
  }

  void fail(SimulationStatus status, double t, std::string reason) {
    if (failure_status_ != SimulationStatus::kOk) return;  // keep the first
    failure_status_ = status;
    failure_time_ = t;
    failure_reason_ = std::move(reason);
  }

  /// Within the divergence bounds of docs/model.md §5.4 (the speeds of the
  /// robot states y, the commands U_ref; on a Jet, their values); else
  /// records the failure. No allocation unless it fails.
  template <typename S, int D>
  bool bounded(double t, const S* y, const QVecT<S, D>& U_ref) {
    const int robots = robots_of<D>(static_cast<int>(U_ref.size()));
    for (int i = 0; i < robots; ++i)
      for (int k = 3; k < 5; ++k)
        if (!(std::abs(scalar_value(y[5 * i + k])) <= max_speed_)) {
          diverge(t, std::string(k == 3 ? "u" : "w") + std::to_string(i + 1),
                  scalar_value(y[5 * i + k]), k == 3 ? "m/s" : "rad/s", "max_speed", max_speed_);
          return false;
        }
    for (int j = 0; j < 2 * robots; ++j)
      if (!(std::abs(scalar_value(U_ref(j))) <= max_command_)) {
        diverge(t, std::string(j % 2 == 0 ? "u_ref" : "w_ref") + std::to_string(j / 2 + 1),
                scalar_value(U_ref(j)), j % 2 == 0 ? "m/s" : "rad/s", "max_command", max_command_);
        return false;
      }
    return true;
  }

  void diverge(double t, const std::string& what, double value, const char* unit, const char* bound,
               double limit) {
    char buf[256];
    std::snprintf(buf, sizeof buf, "|%s| = %.4g %s > simulation.divergence.%s = %.4g", what.c_str(),
                  std::abs(value), unit, bound, limit);
    fail(SimulationStatus::kDiverged, t, buf);
  }

  /// The bounds of bounded() (SimulationSettings::max_speed, max_command).
  void set_bounds(const SimulationSettings& o) {
    max_speed_ = o.max_speed;
    max_command_ = o.max_command;
  }

  double max_speed_ = HUGE_VAL;
  double max_command_ = HUGE_VAL;
  const std::atomic<bool>* stop_ = nullptr;
  SimulationStatus failure_status_ = SimulationStatus::kOk;
  double failure_time_ = 0.0;
  std::string failure_reason_;
};

/// Sampled mode between samples: the 5 N plant states under the held
/// command and the 6 N + 1 metric integrands, ydot at (t, y) (docs/model.md
/// §5.2, §6; 34 states for the triangle): on double for SampledPlant and the
/// simulator, on the gradient's Jets for its sampled pass
/// (plant_between_samples.hpp). Allocates nothing.
template <typename S, int D = kTriangle>
class SampledPlantRhsT : public RhsFailure {
 public:
  SampledPlantRhsT(const ReferenceSpec& reference, double a_m, const Phi& phi_plant, int robots = 3)
      : reference_(reference),
        a_m_(a_m),
        phi_plant_(phi_plant),
        layout_{robots},
        held_U_ref_(zero_vector<QVecT<S, D>>(2 * robots)) {}

  bool operator()(double t, const S* y, S* ydot) {
    if (stopped(t)) return false;
    if (!bounded(t, y, held_U_ref_)) return false;
    plant_derivative<S, D>(phi_plant_, a_m_, y, held_U_ref_, ydot);
    QVecT<S, D> h = sized_vector<QVecT<S, D>>(layout_.q());
    for (int i = 0; i < layout_.robots; ++i) {
      h(2 * i) = y[5 * i];
      h(2 * i + 1) = y[5 * i + 1];
    }
    metric_integrands<S, D>(t, formation_error<S>(reference_, t, h), held_U_ref_,
                            ydot + layout_.robot_states());
    return finite_or_fail(t, ydot, layout_.sampled_states(), "state derivative");
  }

  ReferenceSpec reference_;
  double a_m_;
  Phi phi_plant_;
  LoopLayout layout_;
  QVecT<S, D> held_U_ref_;
};
using SampledPlantRhs = SampledPlantRhsT<double>;

/// The continuous closed loop of one scenario: the controller, the plant's
/// current parameters; records the first failure a right-hand side sees.
/// The right-hand sides allocate nothing (checked in a test). D = kTriangle
/// for the paper's variables, kAnyFormation for the virtual structure.
template <int D = kTriangle>
class ClosedLoopT : public RhsFailure {
 public:
  using Output = ControlOutputT<double, D>;
  using Vec = QVecT<double, D>;

  explicit ClosedLoopT(const Scenario& s)
      : scenario_(s),
        controller_(cascade_config(s)),
        phi_plant_(s.robot.phi),
        layout_{static_cast<int>(s.initial.size())},
        scratch_(layout_.q()) {
    set_bounds(s.simulation);
  }

  const LoopLayout& layout() const { return layout_; }

  /// Continuous mode: ydot of the whole cascade at (t, y) (27 values for the
  /// triangle, 9 N for N robots).
  bool continuous_rhs(double t, const double* y, double* ydot) {
    if (stopped(t)) return false;
    Output& out = scratch_;
    if (!control_continuous(t, y, out)) return false;
    if (!bounded(t, y, out.U_ref)) return false;
    plant_derivative_after_step(phi_plant_, y, out, ydot);
    const int n = D == kTriangle ? 6 : layout_.q();
    const int z_F0 = layout_.robot_states(), z_V0 = z_F0 + n;
    for (int j = 0; j < n; ++j) {
      const double p_error = out.U_c(j) - y[5 * (j / 2) + 3 + j % 2];
      // zdot_F = q~, zdot_V = U_c - U_r, unless anti-windup holds them (docs/model.md §1.4).
      ydot[z_F0 + j] = out.z_F_held ? 0.0 : out.q_error(j);
      ydot[z_V0 + j] = controller_.holds_z_V(out.U_excess, j, p_error) ? 0.0 : p_error;
    }
    return finite_or_fail(t, ydot, layout_.loop_states(), "state derivative");
  }

  /// Continuous mode: the metric integrands at (t, y).
  bool quadrature_rhs(double t, const double* y, double* yQdot) {
    Output& out = scratch_;
    if (!control_continuous(t, y, out)) return false;
    metric_integrands<double, D>(t, out.q_error, out.U_ref, yQdot);
    return finite_or_fail(t, yQdot, layout_.quadratures(), "metric integrand");
  }

  /// The cascade at (t, y) for a trace row: like control_continuous but
  /// records nothing (a trace must not change the run).
  void observe(double t, const double* y, Output& out) const { step_at(t, y, out); }

  bool control_continuous(double t, const double* y, Output& out) {
    step_at(t, y, out);
    if (out.degeneracy != FormationDegeneracy::kNone) {
      fail(SimulationStatus::kDegenerateFormation, t,
           std::string("degenerate formation: ") + describe(out.degeneracy));
      return false;
    }
    return true;
  }

  const Scenario& scenario_;
  CascadeController controller_;
  Phi phi_plant_;
  LoopLayout layout_;
  Output scratch_;

 private:
  void step_at(double t, const double* y, Output& out) const {
    const int n = layout_.q();
    FormationStateT<double, D> x(layout_.robots);
    unpack_robots(y, x);
    if constexpr (D == kTriangle) {
      const Eigen::Map<const Vec6> z_F(y + kRobotStates), z_V(y + kRobotStates + 6);
      step_continuous(controller_, x, z_F, z_V, evaluate_reference(scenario_.reference, t), out);
    } else {
      const Vec z_F = Eigen::Map<const Eigen::VectorXd>(y + layout_.robot_states(), n);
      const Vec z_V = Eigen::Map<const Eigen::VectorXd>(y + layout_.robot_states() + n, n);
      step_continuous(controller_, x, z_F, z_V, reference_sample<D>(scenario_.reference, t), out);
    }
  }
};
using ClosedLoop = ClosedLoopT<kTriangle>;

}  // namespace formtune::detail
