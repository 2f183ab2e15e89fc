// The ellipse's contact pairs (against a segment, against a pad) and the circle against a
// pad: the geometry against independent references, and every derivative the kernel
// provides against central finite differences, at states on each side of the switch between
// the support point over the segment and the segment's end.
//
// Tolerances: geometry 1e-12 m against a brute-force search refined by bisection; derivatives
// |analytic - FD| <= 1e-6 * (1 + max|analytic|) per matrix (FD step 1e-6, Richardson).
#include <random>

#include "checks.hpp"
#include "detail/force_laws.hpp"
#include "finite_differences.hpp"
#include "models.hpp"
#include "orthograsp/kernel.hpp"

using namespace orthograsp;
using fixtures::pt;

namespace {

constexpr double kA = 0.03, kB = 0.018;  // the ellipse's semi-axes, m
constexpr double kTilt = 0.3;            // its a axis in the body frame, rad

ContactSpec contact(const std::string& name, const std::string& shape, const std::string& other, ContactLawType law,
                    double K, double mu) {
  ContactSpec c;
  c.name = name;
  c.circle = shape;
  c.segment = other;
  c.law.type = law;
  c.law.stiffness = K;
  c.law.exponent = 1.5;
  c.law.restitution = 0.4;
  c.law.onset_velocity_floor = 0.01;
  c.friction.coefficient = mu;
  c.friction.transition_velocity = 0.01;
  return c;
}

// A free ellipse ("egg") and a free disk, an arm on a hinge with a segment and a pad, the
// ground with a segment.
ModelSpec convex_model() {
  ModelSpec s;
  s.name = "convex";
  s.bodies = {{"egg", 0.05, 2e-5, {0.004, -0.002}}, {"arm", 0.04, 2e-5, {0.03, 0.0}}, {"disk", 0.03, 1e-5, {0, 0}}};
  s.points = {pt("ground", "O", 0, 0), pt("arm", "base", 0, 0)};
  s.joints = {fixtures::revolute("hinge", "ground", "O", "arm", "base")};
  ShapeSpec egg;
  egg.name = "egg_shape";
  egg.body = "egg";
  egg.type = ShapeType::Ellipse;
  egg.a = {0.001, 0.002};
  egg.semi_axes = {kA, kB};
  egg.angle = kTilt;
  ShapeSpec arm_seg{"arm_seg", "arm", ShapeType::Segment, {0.0, -0.006}, {0.08, -0.004}, 0.0};
  ShapeSpec floor{"floor", "ground", ShapeType::Segment, {-0.1, -0.08}, {0.2, -0.09}, 0.0};
  ShapeSpec pad{"pad", "arm", ShapeType::Circle, {0.07, 0.01}, {0, 0}, 0.008};
  ShapeSpec disk{"disk_shape", "disk", ShapeType::Circle, {0, 0}, {0, 0}, 0.015};
  s.shapes = {egg, arm_seg, floor, pad, disk};
  s.contacts = {contact("egg_arm", "egg_shape", "arm_seg", ContactLawType::HuntCrossley, 1e6, 0.3),
                contact("egg_floor", "egg_shape", "floor", ContactLawType::Hertz, 1e7, 0.0),
                contact("egg_pad", "egg_shape", "pad", ContactLawType::ZhiyingQishao, 1e6, 0.2),
                contact("disk_pad", "disk_shape", "pad", ContactLawType::Flores, 1e6, 0.1)};
  InequalitySpec in;
  in.name = "gap";
  in.type = InequalityType::ContactGap;
  in.contact = "egg_arm";
  in.lower = 0.0;
  s.inequalities.push_back(in);
  in.name = "pad_gap";
  in.contact = "egg_pad";
  s.inequalities.push_back(in);
  return s;
}

struct TestState {
  std::string label;
  VectorXd q, v, onset;
};

Eigen::Vector2d rot(double a, const Eigen::Vector2d& u) {
  return {std::cos(a) * u.x() - std::sin(a) * u.y(), std::sin(a) * u.x() + std::cos(a) * u.y()};
}
Eigen::Vector2d support(const Eigen::Vector2d& m) {
  const Eigen::Vector2d p(kA * kA * m.x(), kB * kB * m.y());
  return p / std::sqrt(kA * kA * m.x() * m.x() + kB * kB * m.y() * m.y());
}

// Moves the egg so that its ellipse centre is at `centre` (world), its body angle kept.
void place_egg(const Model& m, VectorXd& q, const Eigen::Vector2d& centre) {
  const int e = m.body_index("egg");
  const int ce = m.bodies()[e].coordinate;
  const Shape& sh = m.shapes()[m.shape_index("egg_shape")];
  const Eigen::Vector2d com = centre - rot(q[ce + 2], sh.a);
  q[ce] = com.x();
  q[ce + 1] = com.y();
}

// Random velocities and poses; then the egg against the arm's segment with its support point
// at projection parameter `along` (outside 0..1: the end decides) and `depth` below the line.
TestState make_state(const Model& m, std::mt19937& rng, const std::string& label, double along, double depth,
                     bool against_pad = false) {
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  TestState s;
  s.label = label;
  const int n = m.num_coordinates();
  s.q = VectorXd(n);
  s.v = VectorXd(n);
  for (int b = 1; b < m.num_bodies(); ++b) {
    const int c = m.bodies()[b].coordinate;
    s.q[c] = 0.02 * U(rng);
    s.q[c + 1] = 0.02 * U(rng);
    s.q[c + 2] = 0.6 * U(rng);
    s.v[c] = 0.3 * U(rng);
    s.v[c + 1] = 0.3 * U(rng);
    s.v[c + 2] = 3.0 * U(rng);
  }
  s.onset = VectorXd(m.contacts().size());
  for (int k = 0; k < s.onset.size(); ++k) s.onset[k] = 0.05 + 0.5 * std::abs(U(rng));
  const int arm = m.body_index("arm");
  const double psi = s.q[m.bodies()[m.body_index("egg")].coordinate + 2] + kTilt;
  if (against_pad) {  // the egg's boundary point with inward normal u indented by depth into the pad
    const Shape& pad = m.shapes()[m.shape_index("pad")];
    const Eigen::Vector2d h = body_point_position(m, s.q, arm, pad.a + m.bodies()[arm].com);
    const Eigen::Vector2d u = rot(along, Eigen::Vector2d(0.0, 1.0));  // `along` is the direction's angle here
    const Eigen::Vector2d ml = rot(-psi, -u), e = support(ml), nu = ml.normalized();
    place_egg(m, s.q, h - rot(psi, e + (pad.radius - depth) * nu));
    // the disk against the pad's other side, indented by the same depth
    const int cd = m.bodies()[m.body_index("disk")].coordinate;
    const Eigen::Vector2d dc = h - (pad.radius + 0.015 - depth) * u;
    s.q[cd] = dc.x();
    s.q[cd + 1] = dc.y();
    return s;
  }
  const Shape& seg = m.shapes()[m.shape_index("arm_seg")];
  const Eigen::Vector2d a = body_point_position(m, s.q, arm, seg.a + m.bodies()[arm].com);
  const Eigen::Vector2d b = body_point_position(m, s.q, arm, seg.b + m.bodies()[arm].com);
  const Eigen::Vector2d nrm = rot(0.5 * M_PI, (b - a).normalized());
  const Eigen::Vector2d ps = a + along * (b - a) - depth * nrm;
  place_egg(m, s.q, ps - rot(psi, support(rot(-psi, -nrm))));
  return s;
}

std::vector<TestState> test_states(const Model& m) {
  std::mt19937 rng(2718);
  std::vector<TestState> out;
  out.push_back(make_state(m, rng, "interior", 0.41, 2e-4));
  out.push_back(make_state(m, rng, "interior next to end A", 1e-3, 1e-4));
  out.push_back(make_state(m, rng, "end A next to the switch", -1e-3, 1e-4));
  out.push_back(make_state(m, rng, "interior next to end B", 1.0 - 1e-3, 1e-4));
  out.push_back(make_state(m, rng, "end B next to the switch", 1.0 + 1e-3, 1e-4));
  out.push_back(make_state(m, rng, "end A, well past", -0.08, 2e-3));
  out.push_back(make_state(m, rng, "separated", 0.5, -1e-3));
  out.push_back(make_state(m, rng, "pads", 0.7, 1.5e-4, true));
  out.push_back(make_state(m, rng, "pads, other side", 2.9, 1e-4, true));
  return out;
}

void check_small(double err, const std::string& what, const std::string& label) {
  CHECK(err <= 1e-6) << what + " at state '" + label + "': relative error " + std::to_string(err);
}

template <class Fn>
MatrixXd fd_jacobian(const Fn& fn, const VectorXd& x) {
  return fd::jacobian(fn, x, 1e-6);
}

// Signed distance of p to the ellipse (a, b) by a dense search of the boundary parameter
// refined by golden-section search: independent of the kernel's solve.
double reference_signed_distance(double a, double b, const Eigen::Vector2d& p) {
  auto dist = [&](double t) { return (p - Eigen::Vector2d(a * std::cos(t), b * std::sin(t))).norm(); };
  double best = 0.0, dbest = 1e300;
  for (int i = 0; i < 20000; ++i) {
    const double t = 2 * M_PI * i / 20000.0;
    if (dist(t) < dbest) dbest = dist(t), best = t;
  }
  double lo = best - 2 * M_PI / 20000.0, hi = best + 2 * M_PI / 20000.0;
  const double g = 0.5 * (std::sqrt(5.0) - 1.0);
  for (int i = 0; i < 200; ++i) {
    const double x1 = hi - g * (hi - lo), x2 = lo + g * (hi - lo);
    (dist(x1) < dist(x2) ? hi : lo) = (dist(x1) < dist(x2) ? x2 : x1);
  }
  const double inside = (p.x() / a) * (p.x() / a) + (p.y() / b) * (p.y() / b) < 1.0 ? -1.0 : 1.0;
  return inside * dist(0.5 * (lo + hi));
}

}  // namespace

TEST(ConvexContact, EllipseNearestPointMatchesABruteForceSearch) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  for (const auto& ab : {Eigen::Vector2d(0.03, 0.018), Eigen::Vector2d(0.01, 0.04), Eigen::Vector2d(0.02, 0.02)}) {
    for (int i = 0; i < 60; ++i) {
      // points outside and, within the smallest radius of curvature, inside
      const double t = M_PI * U(rng), s = i % 2 ? 0.004 * U(rng) : 0.03 * std::abs(U(rng));
      const double a = ab.x(), b = ab.y();
      const Eigen::Vector2d nrm = Eigen::Vector2d(b * std::cos(t), a * std::sin(t)).normalized();
      const Eigen::Vector2d p = Eigen::Vector2d(a * std::cos(t), b * std::sin(t)) + s * nrm;
      const auto e = detail::ellipse_nearest(a, b, detail::Vec<double>{p.x(), p.y()});
      CHECK_NEAR(e.signed_distance, reference_signed_distance(a, b, p), 1e-12)
          << "a " << a << " b " << b << " point " << p.transpose();
      // within the smallest radius of curvature the point's own normal line gives the nearest point
      const double curvature_radius = std::min(a, b) * std::min(a, b) / std::max(a, b);
      if (s > -curvature_radius) CHECK_NEAR(e.signed_distance, s, 1e-12) << "built on its normal line at distance " << s;
    }
    // on an axis: the quadrant reduction's special cases
    for (const Eigen::Vector2d p : {Eigen::Vector2d(0.0, 0.05), Eigen::Vector2d(0.05, 0.0), Eigen::Vector2d(0.0, -0.004),
                                    Eigen::Vector2d(-0.004, 0.0)}) {
      const auto e = detail::ellipse_nearest(ab.x(), ab.y(), detail::Vec<double>{p.x(), p.y()});
      CHECK_NEAR(e.signed_distance, reference_signed_distance(ab.x(), ab.y(), p), 1e-12) << p.transpose();
    }
  }
}

TEST(ConvexContact, EllipseWithEqualAxesIsTheCircle) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  Shape circle{"c", ShapeType::Circle, 1, {0.001, -0.002}, {0, 0}, 0.02};
  Shape ellipse = circle;
  ellipse.type = ShapeType::Ellipse;
  ellipse.semi_axes = {0.02, 0.02};
  ellipse.angle = 0.7;
  Shape seg{"s", ShapeType::Segment, 2, {-0.03, 0.0}, {0.04, 0.001}, 0.0};
  Shape pad{"p", ShapeType::Circle, 2, {0.01, -0.005}, {0, 0}, 0.006};
  for (int i = 0; i < 200; ++i) {
    const double x[6] = {0.06 * U(rng), 0.03 + 0.03 * U(rng), 3.0 * U(rng), 0.005 * U(rng), 0.005 * U(rng), 0.3 * U(rng)};
    for (const Shape* other : {&seg, &pad}) {
      const auto gc = detail::contact_geometry(circle, *other, x), ge = detail::contact_geometry(ellipse, *other, x);
      CHECK_NEAR(ge.gap, gc.gap, 1e-12);
      CHECK_NEAR(ge.point.x, gc.point.x, 1e-12);
      CHECK_NEAR(ge.point.y, gc.point.y, 1e-12);
      CHECK_NEAR(ge.normal.x, gc.normal.x, 1e-9);
      CHECK_NEAR(ge.normal.y, gc.normal.y, 1e-9);
      if (other == &seg) CHECK_EQ(static_cast<int>(ge.which), static_cast<int>(gc.which));
    }
  }
}

TEST(ConvexContact, GapIsContinuousAcrossTheSwitchToTheEnd) {
  // Walk the egg along the arm's segment through end A at a fixed depth: the gap, the normal
  // and the point move continuously (no jump above the walk's own step).
  const Model m(convex_model());
  std::mt19937 rng(3);
  const int k = m.contact_index("egg_arm");
  double last_gap = 0.0;
  Eigen::Vector2d last_point, last_normal;
  int switches = 0, last_case = -1;
  for (int i = 0; i <= 400; ++i) {
    std::mt19937 same(3);  // the same random poses at every step
    const TestState s = make_state(m, same, "walk", 0.02 - 4e-2 * i / 400.0, 1e-4);
    const ContactReport r = contact_reports(m, 0.0, s.q, s.v, s.onset)[k];
    if (i > 0) {
      CHECK_NEAR(r.gap, last_gap, 5e-6);
      CHECK_NEAR((r.point - last_point).norm(), 0.0, 1e-5);
      CHECK_NEAR((r.normal - last_normal).norm(), 0.0, 2e-3);
      if (r.segment_case != last_case) ++switches;
    }
    last_gap = r.gap;
    last_point = r.point;
    last_normal = r.normal;
    last_case = r.segment_case;
  }
  CHECK_EQ(switches, 1);
}

TEST(ConvexContact, StatesAreWhatTheyClaim) {
  const Model m(convex_model());
  const int k = m.contact_index("egg_arm");
  const auto states = test_states(m);
  auto report = [&](int i, const std::string& name) {
    return contact_reports(m, 0.0, states[i].q, states[i].v, states[i].onset)[m.contact_index(name)];
  };
  CHECK_EQ(report(0, "egg_arm").segment_case, 1);
  CHECK_NEAR(report(0, "egg_arm").gap, -2e-4, 1e-12);
  CHECK_EQ(report(1, "egg_arm").segment_case, 1);
  CHECK_EQ(report(2, "egg_arm").segment_case, 0);
  CHECK(report(2, "egg_arm").active());
  CHECK_EQ(report(3, "egg_arm").segment_case, 1);
  CHECK_EQ(report(4, "egg_arm").segment_case, 2);
  CHECK(report(4, "egg_arm").active());
  CHECK_EQ(report(5, "egg_arm").segment_case, 0);
  CHECK(report(5, "egg_arm").active());
  CHECK(!report(6, "egg_arm").active());
  for (int i : {7, 8}) {
    CHECK_NEAR(report(i, "egg_pad").gap, i == 7 ? -1.5e-4 : -1e-4, 1e-12);
    CHECK_NEAR(report(i, "disk_pad").gap, i == 7 ? -1.5e-4 : -1e-4, 1e-12);
  }
  (void)k;
}

TEST(ConvexContact, PotentialDerivatives) {
  const Model m(convex_model());
  for (const auto& s : test_states(m)) {
    const VectorXd g = potential_gradient(m, 0.0, s.q);
    const MatrixXd gfd =
        fd_jacobian([&](const VectorXd& q) { return VectorXd::Constant(1, potential_energy(m, 0.0, q)); }, s.q);
    check_small(fd::relative_error(g.transpose(), gfd), "grad V", s.label);
    const MatrixXd H = potential_hessian(m, 0.0, s.q);
    check_small(fd::relative_error(H, fd_jacobian([&](const VectorXd& q) { return potential_gradient(m, 0.0, q); }, s.q)),
                "Hess V", s.label);
    check_small(fd::relative_error(H, H.transpose()), "Hess V symmetry", s.label);
  }
}

TEST(ConvexContact, ForceDerivatives) {
  const Model m(convex_model());
  for (const auto& s : test_states(m)) {
    const ForceJacobians J = generalized_force_jacobians(m, 0.0, s.q, s.v, s.onset);
    check_small(fd::relative_error(J.f, generalized_forces(m, 0.0, s.q, s.v, s.onset)), "f consistency", s.label);
    check_small(fd::relative_error(
                    J.dq, fd_jacobian([&](const VectorXd& q) { return generalized_forces(m, 0.0, q, s.v, s.onset); }, s.q)),
                "df/dq", s.label);
    check_small(fd::relative_error(
                    J.dv, fd_jacobian([&](const VectorXd& v) { return generalized_forces(m, 0.0, s.q, v, s.onset); }, s.v)),
                "df/dv", s.label);
    const VectorXd f0 = generalized_forces(m, 0.0, s.q, VectorXd::Zero(s.q.size()), s.onset);
    check_small(fd::relative_error(f0, -potential_gradient(m, 0.0, s.q)), "f(q, 0) = -grad V", s.label);
  }
}

TEST(ConvexContact, InequalityDerivatives) {
  const Model m(convex_model());
  for (const auto& s : test_states(m)) {
    const MatrixXd J = inequality_jacobian(m, s.q);
    check_small(fd::relative_error(J, fd_jacobian([&](const VectorXd& q) { return inequality_values(m, q); }, s.q)),
                "dh/dq", s.label);
    const VectorXd w = VectorXd::LinSpaced(m.inequalities().size(), 1.0, -0.5);
    const MatrixXd H = inequality_hessian_contraction(m, s.q, w);
    check_small(fd::relative_error(H, fd_jacobian([&](const VectorXd& q) -> VectorXd {
                                     return inequality_jacobian(m, q).transpose() * w;
                                   }, s.q)),
                "sum w_k Hess h_k", s.label);
  }
}

TEST(ConvexContact, ElasticForceActsAtTheContactPointAlongTheNormal) {
  // The energy's gradient on the egg is the force F_N n applied at the reported point: its
  // moment about the egg's centre of mass is (point - com) x F (support-point property).
  const Model m(convex_model());
  const int e = m.bodies()[m.body_index("egg")].coordinate;
  for (const auto& s : test_states(m)) {
    ModelSpec only = m.spec();
    only.contacts = {m.spec().contacts[0]};
    only.inequalities.clear();
    const Model one(only);
    const ContactReport r = contact_reports(one, 0.0, s.q, VectorXd::Zero(s.q.size()), VectorXd())[0];
    if (!r.active()) continue;
    const VectorXd f = -potential_gradient(one, 0.0, s.q);
    const Eigen::Vector2d F = r.normal_force * r.normal;
    const Eigen::Vector2d arm = r.point - Eigen::Vector2d(s.q[e], s.q[e + 1]);
    CHECK_NEAR(f[e], F.x(), 1e-9 * (1 + F.norm()));
    CHECK_NEAR(f[e + 1], F.y(), 1e-9 * (1 + F.norm()));
    CHECK_NEAR(f[e + 2], arm.x() * F.y() - arm.y() * F.x(), 1e-9 * (1 + F.norm())) << s.label;
  }
}

TEST(ConvexContact, ModelRefusesBadShapesAndPairs) {
  ModelSpec s = convex_model();
  s.shapes[0].semi_axes = {0.0, 0.01};
  CHECK_THROWS(Model{s}, ModelError);
  s = convex_model();
  s.shapes[0].semi_axes = {0.02, -0.01};
  CHECK_THROWS(Model{s}, ModelError);
  s = convex_model();
  s.contacts[0].circle = "floor";  // a segment as the convex shape
  CHECK_THROWS(Model{s}, ModelError);
  s = convex_model();
  s.contacts[1].segment = "egg_shape";  // an ellipse as the counterpart
  s.contacts[1].circle = "disk_shape";
  CHECK_THROWS(Model{s}, ModelError);
}
