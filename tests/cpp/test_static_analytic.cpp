// Static model against analytic solutions:
//  - a disk pressed onto a segment by a known force: indentation (F/K)^(1/n) within
//    1e-6 relative, K from 1e5 to 1e10, both backends;
//  - a four-bar with a torsional spring and an input torque: equilibrium angle within
//    1e-8 rad and joint reactions within 1e-8 relative of the virtual-work / two-force-
//    member solution; the backend's multipliers equal Eq 17's within 1e-8 relative;
//  - a lever pressing a disk into an asymmetric V (statically determinate): the three
//    contact forces equal the statics solution at the solved pose within 1e-6 relative;
//  - Ipopt and SLSQP agree within 1e-6 relative on these cases.
#include <Eigen/Dense>
#include <cmath>

#include "checks.hpp"
#include "models.hpp"
#include "orthograsp/assembly.hpp"
#include "orthograsp/kernel.hpp"
#include "orthograsp/static_solver.hpp"

using namespace orthograsp;
using fixtures::pt;

namespace {

constexpr double kPi = 3.14159265358979323846;

double rel(double a, double b) { return std::abs(a - b) / std::max(std::abs(b), 1e-300); }

StaticOptions options_for(StaticBackend backend) {
  StaticOptions o;
  o.backend = backend;
  return o;
}

// ---- disk on a segment ------------------------------------------------------------
constexpr double kDiskRadius = 0.02, kDiskForce = 10.0;

Model disk_on_segment(double K, double n) {
  ModelSpec s;
  s.name = "disk_on_segment";
  s.bodies = {{"disk", 0.1, 1e-5, {0, 0}}};
  s.points = {pt("disk", "c", 0, 0)};
  ShapeSpec seg{"floor", "ground", ShapeType::Segment, {-0.05, 0.0}, {0.05, 0.0}, 0.0};
  ShapeSpec circle{"rim", "disk", ShapeType::Circle, {0, 0}, {0, 0}, kDiskRadius};
  s.shapes = {seg, circle};
  ContactSpec c;
  c.name = "disk_floor";
  c.circle = "rim";
  c.segment = "floor";
  c.law.stiffness = K;
  c.law.exponent = n;
  s.contacts = {c};
  ForceSpec f;
  f.name = "press";
  f.type = ForceType::ConstantForce;
  f.a = {"disk", "c"};
  f.force = {0.0, -kDiskForce};
  s.forces = {f};
  return Model(s);
}

TEST(StaticAnalytic, DiskIndentationMatchesForceLaw) {
  for (StaticBackend backend : {StaticBackend::Ipopt, StaticBackend::Slsqp}) {
    for (double n : {1.5, 1.0}) {
      for (double K : {1e5, 1e6, 1e7, 1e8, 1e9, 1e10}) {
        StaticOptions o = options_for(backend);
        o.fixed_coordinates = {0, 2};  // x has no energy, nor has the spin
        const StaticSolver solver(disk_on_segment(K, n), o);
        // Start at half the expected indentation: out of contact the disk feels only the
        // constant force (no curvature), and a Newton step from there overshoots the segment.
        const double expected = std::pow(kDiskForce / K, 1.0 / n);
        const Eigen::Vector3d q0(0.0, kDiskRadius - 0.5 * expected, 0.0);
        const StaticResult r = solver.solve(q0);
        CHECK(r.status == SolveStatus::Converged);
        if (!r.success) std::printf("  %s K=%g n=%g: %s\n", backend == StaticBackend::Ipopt ? "ipopt" : "slsqp", K, n,
                                    r.reason.c_str());
        const double delta = kDiskRadius - r.q[1];
        CHECK_REL_NEAR(delta, expected, 1e-6);
        if (rel(delta, expected) > 1e-6)
          std::printf("  %s K=%g n=%g: delta %.12g expected %.12g\n", backend == StaticBackend::Ipopt ? "ipopt" : "slsqp",
                      K, n, delta, expected);
        CHECK_REL_NEAR(r.contacts.at(0).indentation, expected, 1e-6);
        CHECK_REL_NEAR(r.contacts.at(0).normal_force, kDiskForce, 1e-6);
        CHECK(r.statistics.at("constraint_residual") <= 1e-9);
      }
    }
  }
}

TEST(StaticAnalytic, DiskWithContinuationReachesStiffContact) {
  StaticOptions o;
  o.fixed_coordinates = {0, 2};
  o.stiffness_stages = {1e5, 1e6, 1e7, 1e8};
  const StaticSolver solver(disk_on_segment(1e10, 1.5), o);
  const StaticResult r = solver.solve(Eigen::Vector3d(0.0, kDiskRadius - 0.5e-3, 0.0));  // starts deep in the floor
  CHECK(r.success);
  CHECK_REL_NEAR(kDiskRadius - r.q[1], std::pow(kDiskForce / 1e10, 1.0 / 1.5), 1e-6);
  CHECK(r.statistics.at("backend_calls") == 5.0);
}

// ---- four-bar: spring on the rocker joint, torque on the crank ---------------------
constexpr double kA = 0.02, kB = 0.07, kC = 0.05, kD = 0.06;
constexpr double kSpring = 0.5, kTorque = 0.02, kThetaRest = 1.0;

struct FourBarPose {
  Eigen::Vector2d A, B;
  double beta, psi;  // coupler and rocker angles
};

// Closed-form position analysis: B on the circles (A, b) and (D, c), upper branch.
FourBarPose four_bar_pose(double theta) {
  FourBarPose p;
  const Eigen::Vector2d D(kD, 0.0);
  p.A = kA * Eigen::Vector2d(std::cos(theta), std::sin(theta));
  const Eigen::Vector2d AD = D - p.A;
  const double L = AD.norm();
  const double along = (kB * kB - kC * kC + L * L) / (2 * L);
  const double h = std::sqrt(kB * kB - along * along);
  const Eigen::Vector2d e = AD / L, e_perp(-e.y(), e.x());
  p.B = p.A + along * e + h * e_perp;
  p.beta = std::atan2(p.B.y() - p.A.y(), p.B.x() - p.A.x());
  p.psi = std::atan2(p.B.y(), p.B.x() - kD);
  return p;
}

Eigen::VectorXd four_bar_q(double theta) {
  const FourBarPose p = four_bar_pose(theta);
  Eigen::VectorXd q(9);
  q << kA / 2 * std::cos(theta), kA / 2 * std::sin(theta), theta,                                    //
      p.A.x() + kB / 2 * std::cos(p.beta), p.A.y() + kB / 2 * std::sin(p.beta), p.beta,            //
      kD + kC / 2 * std::cos(p.psi), kC / 2 * std::sin(p.psi), p.psi;
  return q;
}

// Virtual work: tau = k (psi - psi0) dpsi/dtheta; differentiating A + b e(beta) = D + c e(psi)
// and projecting on e(beta): dpsi/dtheta = a sin(beta - theta) / (c sin(beta - psi)).
double virtual_work_residual(double theta) {
  const FourBarPose p = four_bar_pose(theta);
  const double psi0 = four_bar_pose(kThetaRest).psi;
  const double dpsi = kA * std::sin(p.beta - theta) / (kC * std::sin(p.beta - p.psi));
  return kTorque - kSpring * (p.psi - psi0) * dpsi;
}

double virtual_work_angle() {
  // Bisection on a bracket around the rest angle (the residual changes sign there).
  double lo = kThetaRest - 0.6, hi = kThetaRest + 0.6;
  CHECK(virtual_work_residual(lo) * virtual_work_residual(hi) < 0);
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (virtual_work_residual(lo) * virtual_work_residual(mid) <= 0 ? hi : lo) = mid;
  }
  return 0.5 * (lo + hi);
}

Model spring_four_bar() {
  ModelSpec s = fixtures::four_bar(kA, kB, kC, kD);
  ForceSpec spring;
  spring.name = "rocker_spring";
  spring.type = ForceType::JointSpringDamper;
  spring.joint = "D";
  spring.stiffness = kSpring;
  spring.rest = four_bar_pose(kThetaRest).psi;
  ForceSpec torque;
  torque.name = "input";
  torque.type = ForceType::ConstantTorque;
  torque.body = "crank";
  torque.torque = kTorque;
  s.forces = {spring, torque};
  return Model(s);
}

TEST(StaticAnalytic, FourBarEquilibriumAndReactions) {
  const double theta = virtual_work_angle();
  const FourBarPose p = four_bar_pose(theta);
  // The coupler is a two-force member: force f u on the rocker at B (u from A to B),
  // with f from the rocker's moment balance about D.
  const Eigen::Vector2d u = (p.B - p.A).normalized();
  const double psi0 = four_bar_pose(kThetaRest).psi;
  const Eigen::Vector2d DB = p.B - Eigen::Vector2d(kD, 0.0);
  const double f = kSpring * (p.psi - psi0) / (DB.x() * u.y() - DB.y() * u.x());
  // Force on each joint's body B from its body A: O on crank, A on coupler, B on rocker, D on rocker.
  const Eigen::Vector2d expected[4] = {f * u, f * u, f * u, -f * u};

  StaticResult results[2];
  int i = 0;
  for (StaticBackend backend : {StaticBackend::Ipopt, StaticBackend::Slsqp}) {
    const Model model = spring_four_bar();
    const StaticSolver solver(model, options_for(backend));
    const StaticResult r = solver.solve(four_bar_q(kThetaRest - 0.3));
    CHECK(r.status == SolveStatus::Converged);
    if (!r.success) std::printf("  %s\n", r.reason.c_str());
    CHECK_NEAR(r.q[2], theta, 1e-8);
    CHECK_NEAR(r.q[8], p.psi, 1e-8);
    const double scale = std::abs(f);
    for (int j = 0; j < 4; ++j) {
      CHECK_NEAR(r.reactions.at(j).force_moment.x(), expected[j].x(), 1e-8 * scale);
      CHECK_NEAR(r.reactions.at(j).force_moment.y(), expected[j].y(), 1e-8 * scale);
      CHECK_NEAR(r.reactions.at(j).force_moment.z(), 0.0, 1e-8 * scale * kA);  // pins carry no moment
    }
    // Eq 17: lambda = (Phi_q Phi_q^T)^-1 Phi_q f with f = -grad V.
    const Eigen::MatrixXd J = constraint_jacobian(model, r.q);
    const Eigen::VectorXd force = -potential_gradient(model, kInf, r.q);
    const Eigen::VectorXd lambda17 = (J * J.transpose()).ldlt().solve(J * force);
    const double lscale = lambda17.cwiseAbs().maxCoeff();
    CHECK((r.lambda - lambda17).cwiseAbs().maxCoeff() <= 1e-8 * lscale);
    if (backend == StaticBackend::Ipopt) CHECK(r.statistics.at("multipliers_from_backend") == 1.0);
    CHECK(r.stability.verdict == StabilityVerdict::Stable);  // spring against torque: a minimum
    results[i++] = r;
  }
  CHECK((results[0].q - results[1].q).cwiseAbs().maxCoeff() <= 1e-6 * results[0].q.cwiseAbs().maxCoeff());
  CHECK((results[0].lambda - results[1].lambda).cwiseAbs().maxCoeff() <=
        1e-6 * results[0].lambda.cwiseAbs().maxCoeff());
}

// ---- lever pressing a disk into an asymmetric V (fixtures::lever_and_disk) ----------
using fixtures::kLeverTorque;
using fixtures::kPivot;
using fixtures::kSlope1;
using fixtures::kSlope2;
using fixtures::lever_and_disk;
using fixtures::lever_start;

TEST(StaticAnalytic, LeverDiskContactForcesStaticallyDeterminate) {
  StaticResult results[2];
  int i = 0;
  for (StaticBackend backend : {StaticBackend::Ipopt, StaticBackend::Slsqp}) {
    StaticOptions o = options_for(backend);
    o.fixed_coordinates = {5};  // the disk's spin
    o.stiffness_stages = {1e5, 1e7};
    const Model model = lever_and_disk(1e9);
    const StaticSolver solver(model, o);
    // Start near contact: a start far from it lets the first, curvature-free steps swing
    // the pad through the disk (the gap is a distance, it has no inside).
    const StaticResult r = solver.solve(lever_start(-0.004, 0.022, -0.15));
    CHECK(r.status == SolveStatus::Converged);
    CHECK(r.statistics.count("failed_stages") == 0);
    CHECK(r.statistics.at("active_inequalities") == 0.0);
    if (!r.success) std::printf("  %s\n", r.reason.c_str());
    // Statics at the solved pose: lever moment about P gives the pad force, the disk's
    // force balance the two flank forces (flank normals are fixed: interior contacts).
    const Eigen::Vector2d c(r.q[3], r.q[4]);
    const double phi = r.q[2];
    const Eigen::Vector2d n_pad(std::sin(phi), -std::cos(phi));  // right normal of the pad (B -> A reversed)
    const Eigen::Vector2d n1(-std::sin(kSlope1), -std::cos(kSlope1));
    const Eigen::Vector2d n2(std::sin(kSlope2), -std::cos(kSlope2));
    // The normals point from the segment to the disk centre: flip to that orientation.
    auto towards_centre = [&](Eigen::Vector2d n, const Eigen::Vector2d& on_segment) {
      return (c - on_segment).dot(n) < 0 ? Eigen::Vector2d(-n) : n;
    };
    const Eigen::Vector2d np = towards_centre(n_pad, kPivot + 0.06 * Eigen::Vector2d(std::cos(phi), std::sin(phi)));
    const Eigen::Vector2d f1 = towards_centre(n1, Eigen::Vector2d::Zero());
    const Eigen::Vector2d f2 = towards_centre(n2, Eigen::Vector2d::Zero());
    // Lever: tau + cross(x_C - P, -N_pad np) = 0, and cross(x_C - P, np) = cross(c - P, np).
    const Eigen::Vector2d cp = c - kPivot;
    const double N_pad = kLeverTorque / (cp.x() * np.y() - cp.y() * np.x());
    Eigen::Matrix2d M;
    M << f1, f2;
    const Eigen::Vector2d N12 = M.lu().solve(-N_pad * np);
    CHECK(N_pad > 0 && N12[0] > 0 && N12[1] > 0);
    CHECK_REL_NEAR(r.contacts.at(0).normal_force, N12[0], 1e-6);
    CHECK_REL_NEAR(r.contacts.at(1).normal_force, N12[1], 1e-6);
    CHECK_REL_NEAR(r.contacts.at(2).normal_force, N_pad, 1e-6);
    results[i++] = r;
  }
  for (int k = 0; k < 3; ++k)
    CHECK_REL_NEAR(results[1].contacts[k].normal_force, results[0].contacts[k].normal_force, 1e-6);
  CHECK((results[0].q - results[1].q).cwiseAbs().maxCoeff() <= 1e-6 * results[0].q.cwiseAbs().maxCoeff());

}

}  // namespace
