// A disk on a segment under the paper's contact law (Eq 10, Zhiying-Qishao) and friction
// (Eq 13): impacts as root events, the coefficient of restitution, sliding friction, and
// stiff contacts (K_c up to 1e9 N/m^1.5) run to equilibrium.
#include <algorithm>

#include "checks.hpp"
#include "test_dynamic_fixtures.hpp"

using namespace orthograsp;
using namespace dyn_fixtures;

namespace {

std::vector<Event> events_of(const DynamicResult& r, EventKind kind) {
  std::vector<Event> e;
  for (const auto& ev : r.events)
    if (ev.kind == kind) e.push_back(ev);
  return e;
}

// Independent reference for one impact: the 1-DOF indentation ODE
//   m delta'' = m gravity - max(0, K delta^n (1 + chi delta' / v_i)),  delta(0) = 0, delta'(0) = v_i,
// by classical RK4 with a step of contact_time / 2e5, until delta returns to 0.
// Returns the ratio of the separation speed to v_i.
double reference_restitution(const DiskOnSegment& d, double v_impact, double gravity) {
  ContactLaw law;
  law.type = d.law;
  law.restitution = d.restitution;
  const double chi = law.hysteresis_factor();
  const double v0 = std::max(v_impact, d.floor);
  auto accel = [&](double x, double xd) {
    double F = x > 0 ? d.stiffness * std::pow(x, d.exponent) * (1.0 + chi * xd / v0) : 0.0;
    return gravity - std::max(F, 0.0) / d.mass;
  };
  // Hertz contact time scale (m / K)^(2/5) v^(-1/5).
  const double h = std::pow(d.mass / d.stiffness, 0.4) * std::pow(v_impact, -0.2) / 2e5;
  double x = 0.0, xd = v_impact;
  for (long i = 0; i < 100000000; ++i) {
    const double k1x = xd, k1v = accel(x, xd);
    const double k2x = xd + 0.5 * h * k1v, k2v = accel(x + 0.5 * h * k1x, xd + 0.5 * h * k1v);
    const double k3x = xd + 0.5 * h * k2v, k3v = accel(x + 0.5 * h * k2x, xd + 0.5 * h * k2v);
    const double k4x = xd + h * k3v, k4v = accel(x + h * k3x, xd + h * k3v);
    const double xn = x + h / 6 * (k1x + 2 * k2x + 2 * k3x + k4x);
    const double xdn = xd + h / 6 * (k1v + 2 * k2v + 2 * k3v + k4v);
    if (i > 10 && xn <= 0.0) {
      // Linear interpolation of the speed to the crossing inside the last step.
      const double s = x / (x - xn);
      return -(xd + s * (xdn - xd)) / v_impact;
    }
    x = xn;
    xd = xdn;
  }
  return std::nan("");
}

DynamicOptions contact_options() {
  DynamicOptions o;
  o.rtol = 1e-9;
  o.atol_q = 1e-12;
  o.atol_v = 1e-10;
  return o;
}

}  // namespace

// One impact at 1 m/s, without gravity so that the ratio is the contact law's alone, for
// c_r = 0.1 ... 0.9: exactly one onset and one separation; the onset records the impact
// speed; the rebound ratio equals the independent 1-DOF integration of Eq 10 within 1e-5
// relative (solver accuracy). It is close to c_r only as far as Eq 10 allows: Eq 10 is an
// approximate hysteresis law whose own restitution exceeds c_r by 0.117 at c_r = 0.1 (the
// clamp F_N >= 0 ends the contact early) and 0.066 at 0.2, and is within 0.03 of c_r for
// c_r >= 0.3; those are the tolerances checked.
TEST(DynamicContact, ImpactRestitutionPerImpact) {
  const double v_impact = 1.0, gap0 = 1e-3;
  for (int i = 1; i <= 9; ++i) {
    DiskOnSegment d;
    d.restitution = 0.1 * i;
    d.gravity = false;
    const Model model(d.spec());
    const Eigen::Vector3d q0(0.0, d.radius + gap0, 0.0), v0(0.0, -v_impact, 0.0);
    const DynamicResult r = DynamicSolver(model, contact_options()).simulate(q0, v0, 0.03);
    CHECK(r.status == SolveStatus::Completed);
    const auto onsets = events_of(r, EventKind::Onset), separations = events_of(r, EventKind::Separation);
    CHECK(onsets.size() == 1);
    CHECK(separations.size() == 1);
    if (onsets.size() != 1 || separations.size() != 1) {
      for (const auto& e : r.events) std::printf("    %s t = %.6f v = %.6f\n", to_string(e.kind), e.time, e.velocity);
      continue;
    }
    CHECK_REL_NEAR(onsets[0].velocity, v_impact, 1e-7);  // free flight: constant speed, to rtol
    CHECK_NEAR(onsets[0].time, gap0 / v_impact, 1e-9);
    const double ratio = separations[0].velocity / onsets[0].velocity;
    const double reference = reference_restitution(d, onsets[0].velocity, 0.0);
    std::printf("  c_r %.1f: rebound/impact %.6f, reference %.6f, ratio - c_r %+.4f, steps %.0f\n", d.restitution,
                ratio, reference, ratio - d.restitution, r.statistics.at("steps"));
    CHECK_REL_NEAR(ratio, reference, 1e-5);
    const double tolerance = d.restitution < 0.15 ? 0.12 : d.restitution < 0.25 ? 0.07 : 0.03;
    CHECK(std::abs(ratio - d.restitution) <= tolerance);
  }
}

// Several bounces: onsets and separations alternate, each impact has exactly one onset
// (counted independently as gap sign changes in a 0.1 ms sampled history), and in flight
// gravity conserves the speed: each impact speed equals the previous rebound speed (1e-6).
TEST(DynamicContact, BouncingDiskOneOnsetPerImpact) {
  DiskOnSegment d;
  d.restitution = 0.5;
  d.stiffness = 1e7;  // short contacts, so that several bounces fit into 0.3 s
  const Model model(d.spec());
  DynamicOptions o = contact_options();
  o.record_history = true;
  o.history_interval = 1e-4;
  const DynamicResult r = DynamicSolver(model, o).simulate(Eigen::Vector3d(0.0, d.radius + 0.05, 0.0),
                                                    Eigen::Vector3d::Zero(), 0.3);
  CHECK(r.status == SolveStatus::Completed);
  int sampled_impacts = 0;
  for (int i = 0; i + 1 < r.history.t.size(); ++i)
    if (r.history.q(i, 1) - d.radius >= 0.0 && r.history.q(i + 1, 1) - d.radius < 0.0) ++sampled_impacts;
  const auto onsets = events_of(r, EventKind::Onset);
  std::printf("  %zu onsets, %d impacts in the sampled history, %zu events\n", onsets.size(), sampled_impacts,
              r.events.size());
  CHECK(onsets.size() >= 3);
  CHECK(static_cast<int>(onsets.size()) == sampled_impacts);
  for (size_t i = 0; i < r.events.size(); ++i)
    CHECK(r.events[i].kind == (i % 2 == 0 ? EventKind::Onset : EventKind::Separation));
  for (size_t i = 2; i < r.events.size(); i += 2)
    CHECK_REL_NEAR(r.events[i].velocity, r.events[i - 1].velocity, 1e-6);
}

// Sliding with friction (Eq 13): a disk resting at its static indentation and sliding at
// 0.5 m/s decelerates at mu g while the slip speed exceeds v_T (1e-6 relative).
TEST(DynamicContact, SlidingDiskDeceleratesAtMuG) {
  for (double mu : {0.12, 0.3}) {
    DiskOnSegment d;
    d.friction = mu;
    const Model model(d.spec());
    const double delta0 = std::pow(d.mass * kG / d.stiffness, 1.0 / d.exponent);
    DynamicOptions o = contact_options();
    o.record_history = true;
    o.history_interval = 1e-3;
    const DynamicResult r = DynamicSolver(model, o).simulate(Eigen::Vector3d(0.0, d.radius - delta0, 0.0),
                                                      Eigen::Vector3d(0.5, 0.0, 0.0), 0.03);
    CHECK(r.status == SolveStatus::Completed);
    const auto& H = r.history;
    const int i1 = 5, i2 = static_cast<int>(H.t.size()) - 2;
    const double a = (H.v(i2, 0) - H.v(i1, 0)) / (H.t[i2] - H.t[i1]);
    const double slip = H.v(i2, 0) + H.v(i2, 2) * d.radius;  // contact point speed (omega < 0 rolls forward)
    std::printf("  mu %.2f: a = %.9f m/s^2, -mu g = %.9f, slip at the end %.3f m/s\n", mu, a, -mu * kG, slip);
    CHECK(slip > d.transition_velocity);
    CHECK_REL_NEAR(a, -mu * kG, 1e-6);
    CHECK(r.events.empty());  // in contact from the start: no onset
  }
}

// Stiff contacts to equilibrium for K_c = 1e5 ... 1e9 N/m^1.5 (the paper's dynamic model
// stopped at 1e5): the drop under gravity, and a disk pulled onto the segment by a spring
// (no gravity). At rest the indentation is (F/K_c)^(1/n) within 1e-6 relative, F the
// weight or the spring force at the final state.
TEST(DynamicContact, StiffContactsSettleAtTheHertzIndentation) {
  for (double K : {1e5, 1e6, 1e7, 1e8, 1e9}) {
    for (int pressed = 0; pressed < 2; ++pressed) {
      DiskOnSegment d;
      d.stiffness = K;
      d.restitution = 0.5;
      if (pressed) {
        d.gravity = false;
        d.spring = 10.0;  // N/m from (0, -0.1): about 1.2 N
      }
      const Model model(d.spec());
      DynamicOptions o;
      o.rtol = 1e-8;
      o.atol_q = 1e-14;
      o.atol_v = 1e-11;
      o.settle_kinetic_energy = 1e-20;
      o.settle_speed = 1e-9;
      o.settle_window = 0.02;
      o.t_end = 10.0;
      const Eigen::Vector3d q0(0.0, d.radius + (pressed ? 0.002 : 0.01), 0.0);
      const DynamicResult r = DynamicSolver(model, o).solve(q0);
      const double F = pressed ? d.spring * (r.q[1] + 0.1) : d.mass * kG;
      const double expected = std::pow(F / K, 1.0 / d.exponent);
      const double delta = r.contacts.at(0).indentation;
      std::printf("  K %.0e %-7s: %s at t = %.3f s, steps %5.0f, jac %4.0f, events %zu, delta/expected - 1 = %.1e\n", K,
                  pressed ? "spring" : "drop", to_string(r.status), r.time, r.statistics.at("steps"),
                  r.statistics.at("jacobian_evaluations"), r.events.size(), delta / expected - 1.0);
      if (r.status != SolveStatus::Settled) std::printf("    %s\n", r.reason.c_str());
      CHECK(r.status == SolveStatus::Settled);
      CHECK_REL_NEAR(delta, expected, 1e-6);
      CHECK_REL_NEAR(r.contacts.at(0).normal_force, F, 1e-6);
    }
  }
}
