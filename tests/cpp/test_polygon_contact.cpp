// The rounded convex polygon's contact pairs: against a segment (the clipped-boundary point
// model) and against a pad. Analytic checks of the model, and every derivative the kernel
// provides against central finite differences at states on each side of a vertex leaving
// the segment's span and of a vertex crossing the offset line.
//
// Tolerances: geometry and forces 1e-9 relative (closed forms); derivatives
// |analytic - FD| <= 1e-6 * (1 + max|analytic|) per matrix (FD step 1e-6, Richardson), at
// states at least 2e-5 m from a switch (one-sided: the second derivative jumps there).
#include <random>

#include "checks.hpp"
#include "detail/force_laws.hpp"
#include "finite_differences.hpp"
#include "models.hpp"
#include "orthograsp/kernel.hpp"

using namespace orthograsp;
using fixtures::pt;

namespace {

constexpr double kHalf = 0.012;    // the block's half side, m
constexpr double kCorner = 0.003;  // its corner radius, m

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

ShapeSpec block_shape(double half, double corner) {
  ShapeSpec s;
  s.name = "block_shape";
  s.body = "block";
  s.type = ShapeType::Polygon;
  // a square off its centre of mass and a fifth, cut corner: not symmetric
  s.vertices = {{-half + 0.001, -half}, {half + 0.001, -half}, {half + 0.001, half}, {-half * 0.4, half},
                {-half + 0.001, half * 0.5}};
  s.corner_radius = corner;
  return s;
}

// A free block, an arm on a hinge with a segment and a pad, the ground with a segment.
ModelSpec polygon_model() {
  ModelSpec s;
  s.name = "polygon";
  s.bodies = {{"block", 0.05, 2e-5, {0.002, -0.001}}, {"arm", 0.04, 2e-5, {0.03, 0.0}}};
  s.points = {pt("ground", "O", 0, 0), pt("arm", "base", 0, 0)};
  s.joints = {fixtures::revolute("hinge", "ground", "O", "arm", "base")};
  ShapeSpec arm_seg{"arm_seg", "arm", ShapeType::Segment, {0.0, -0.006}, {0.05, -0.004}, 0.0};
  ShapeSpec floor{"floor", "ground", ShapeType::Segment, {-0.1, -0.2}, {0.2, -0.21}, 0.0};
  ShapeSpec pad{"pad", "arm", ShapeType::Circle, {0.07, 0.03}, {0, 0}, 0.006};
  s.shapes = {block_shape(kHalf, kCorner), arm_seg, floor, pad};
  s.contacts = {contact("block_arm", "block_shape", "arm_seg", ContactLawType::HuntCrossley, 1e6, 0.3),
                contact("block_floor", "block_shape", "floor", ContactLawType::Hertz, 1e7, 0.0),
                contact("block_pad", "block_shape", "pad", ContactLawType::ZhiyingQishao, 1e6, 0.2)};
  InequalitySpec in;
  in.name = "gap";
  in.type = InequalityType::ContactGap;
  in.contact = "block_arm";
  in.lower = 0.0;
  s.inequalities.push_back(in);
  in.name = "pad_gap";
  in.contact = "block_pad";
  s.inequalities.push_back(in);
  return s;
}

Eigen::Vector2d rot(double a, const Eigen::Vector2d& u) {
  return {std::cos(a) * u.x() - std::sin(a) * u.y(), std::sin(a) * u.x() + std::cos(a) * u.y()};
}

struct TestState {
  std::string label;
  VectorXd q, v, onset;
};

struct SegmentFrame {
  Eigen::Vector2d a, t, n;
  double length;
};
SegmentFrame arm_frame(const Model& m, const VectorXd& q) {
  const int arm = m.body_index("arm");
  const Shape& seg = m.shapes()[m.shape_index("arm_seg")];
  const Eigen::Vector2d a = body_point_position(m, q, arm, seg.a + m.bodies()[arm].com);
  const Eigen::Vector2d b = body_point_position(m, q, arm, seg.b + m.bodies()[arm].com);
  const Eigen::Vector2d t = (b - a).normalized();
  return {a, t, rot(0.5 * M_PI, t), (b - a).norm()};
}

// Places the block so that its vertex `k` lies at `along` (m from end A along the segment)
// and `height` above the segment's line, with the block's edge k -> k+1 at `tilt` (rad) to
// the segment; random other poses and velocities.
TestState make_state(const Model& m, std::mt19937& rng, const std::string& label, int k, double along, double height,
                     double tilt) {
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
  for (int i = 0; i < s.onset.size(); ++i) s.onset[i] = 0.05 + 0.5 * std::abs(U(rng));
  const SegmentFrame f = arm_frame(m, s.q);
  const Shape& sh = m.shapes()[m.shape_index("block_shape")];
  const int cb = m.bodies()[m.body_index("block")].coordinate;
  const Eigen::Vector2d e = sh.vertices[(k + 1) % sh.vertices.size()] - sh.vertices[k];
  const double phi = std::atan2(f.t.y(), f.t.x()) - std::atan2(e.y(), e.x()) + tilt;
  const Eigen::Vector2d vertex = f.a + along * f.t + height * f.n;
  const Eigen::Vector2d com = vertex - rot(phi, sh.vertices[k]);
  s.q[cb] = com.x();
  s.q[cb + 1] = com.y();
  s.q[cb + 2] = phi;
  return s;
}

// The block against the pad: the pad's centre at `outside` from the block's point at edge k's
// parameter w (w < 0: beyond vertex k, in its corner region).
void place_pad(const Model& m, TestState& s, int k, double w, double outside) {
  const Shape& sh = m.shapes()[m.shape_index("block_shape")];
  const int cb = m.bodies()[m.body_index("block")].coordinate;
  const Eigen::Vector2d vk = sh.vertices[k], vj = sh.vertices[(k + 1) % sh.vertices.size()];
  const Eigen::Vector2d e = (vj - vk).normalized(), out(e.y(), -e.x());
  Eigen::Vector2d local = vk + std::max(w, 0.0) * (vj - vk);
  Eigen::Vector2d dir = out;
  if (w < 0.0) dir = (out + 0.8 * -e).normalized();
  local += outside * dir;
  const Eigen::Vector2d world = Eigen::Vector2d(s.q[cb], s.q[cb + 1]) + rot(s.q[cb + 2], local);
  // move the arm (a hinge at the origin) is awkward: move the block instead
  const int arm = m.body_index("arm");
  const Shape& pad = m.shapes()[m.shape_index("pad")];
  const Eigen::Vector2d h = body_point_position(m, s.q, arm, pad.a + m.bodies()[arm].com);
  s.q[cb] += h.x() - world.x();
  s.q[cb + 1] += h.y() - world.y();
}

std::vector<TestState> test_states(const Model& m) {
  std::mt19937 rng(2718);
  std::vector<TestState> out;
  const double r = kCorner;
  // vertex 0 as the corner (its edge to vertex 1 rising at 0.4 rad: only the corner reaches the line)
  out.push_back(make_state(m, rng, "corner inside the span", 0, 0.02, r - 2e-4, 0.4));
  out.push_back(make_state(m, rng, "corner just inside end A", 0, 2e-5, r - 1e-4, 0.4));
  out.push_back(make_state(m, rng, "corner just past end A (clip point)", 0, -2e-5, r - 1e-4, 0.4));
  // vertex 1 1 mm past end B, edge 0 -> 1 falling at 0.3 rad: its clip point on B's line
  out.push_back(make_state(m, rng, "corner past end B (clip point)", 1, 0.05104, r - 6e-4, 0.5 * M_PI - 0.3));
  // edge 0 -> 1 nearly flat: vertex 1 pressed; vertex 0 just above / just below the line
  out.push_back(make_state(m, rng, "flat face, vertex 0 just above", 0, 0.01, r + 2e-5, -0.01));
  out.push_back(make_state(m, rng, "flat face, vertex 0 just below", 0, 0.01, r - 2e-5, -0.01));
  out.push_back(make_state(m, rng, "flat face straddling end B", 0, 0.04, r - 1e-4, 0.003));
  out.push_back(make_state(m, rng, "separated", 0, 0.02, r + 1e-3, 0.4));
  TestState face = make_state(m, rng, "pad on a face", 0, 0.02, r + 5e-3, 0.4);
  place_pad(m, face, 1, 0.4, kCorner + 0.006 - 1.5e-4);
  out.push_back(face);
  TestState corner = make_state(m, rng, "pad at a corner", 0, 0.02, r + 5e-3, 0.4);
  place_pad(m, corner, 2, -1.0, kCorner + 0.006 - 1e-4);
  out.push_back(corner);
  // the obtuse corner at vertex 4 1 mm inside end A: its other edge's clip point pressed,
  // halfway up its weight's ramp
  out.push_back(make_state(m, rng, "obtuse corner near end A (clip point on its ramp)", 4, 1e-3, r - 1e-3, 0.397));
  return out;
}

void check_small(double err, const std::string& what, const std::string& label) {
  CHECK(err <= 1e-6) << what + " at state '" + label + "': relative error " + std::to_string(err);
}

template <class Fn>
MatrixXd fd_jacobian(const Fn& fn, const VectorXd& x) {
  return fd::jacobian(fn, x, 1e-6);
}

detail::PolygonSegmentGeometry<double> arm_points(const Model& m, const VectorXd& q) {
  const ContactPair& c = m.contacts()[m.contact_index("block_arm")];
  double x[6];
  for (int slot = 0; slot < 2; ++slot) {
    const int b = slot == 0 ? c.body_circle : c.body_segment;
    const int cb = m.bodies()[b].coordinate;
    for (int i = 0; i < 3; ++i) x[3 * slot + i] = cb < 0 ? 0.0 : q[cb + i];
  }
  return detail::polygon_segment_geometry(m.shapes()[c.circle], m.shapes()[c.segment], x);
}

}  // namespace

TEST(PolygonContact, StatesAreWhatTheyClaim) {
  const Model m(polygon_model());
  const auto states = test_states(m);
  const int k = m.contact_index("block_arm");
  auto report = [&](int i, const std::string& name) {
    return contact_reports(m, 0.0, states[i].q, states[i].v, states[i].onset)[m.contact_index(name)];
  };
  CHECK_EQ(arm_points(m, states[0].q).points.size(), 1u);
  CHECK_NEAR(report(0, "block_arm").indentation, 2e-4, 1e-12);
  // the vertex, and the clip point of its other edge at its ramp's foot
  CHECK_EQ(arm_points(m, states[1].q).points.size(), 2u);
  CHECK(arm_points(m, states[1].q).points[1].weight < 1e-4);
  CHECK_EQ(arm_points(m, states[2].q).points.size(), 1u);  // the clip point of the edge under end A
  CHECK_NEAR(report(2, "block_arm").indentation, 1e-4 - 2e-5 * std::tan(0.4), 1e-9);
  CHECK_EQ(arm_points(m, states[3].q).points.size(), 1u);
  CHECK_EQ(arm_points(m, states[4].q).points.size(), 1u);
  CHECK_EQ(arm_points(m, states[5].q).points.size(), 2u);
  CHECK(arm_points(m, states[6].q).points.size() >= 2u);
  CHECK(!report(7, "block_arm").active());
  CHECK_NEAR(report(8, "block_pad").gap, -1.5e-4, 1e-12);
  CHECK_NEAR(report(9, "block_pad").gap, -1e-4, 1e-12);
  const auto ramp = arm_points(m, states[10].q);
  CHECK_EQ(ramp.points.size(), 2u);
  CHECK(ramp.points[1].weight > 0.2 && ramp.points[1].weight < 0.8) << ramp.points[1].weight;
  (void)k;
}

TEST(PolygonContact, PotentialDerivatives) {
  const Model m(polygon_model());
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

TEST(PolygonContact, ForceDerivatives) {
  const Model m(polygon_model());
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

TEST(PolygonContact, InequalityDerivatives) {
  const Model m(polygon_model());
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

TEST(PolygonContact, EnergyIsContinuousAcrossAVertexLeavingTheSpan) {
  // Walk the corner through end A in steps of 1e-5 m at a fixed height (its edge rising at
  // 0.4 rad): the vertex hands over to the clip point. Per step the energy may change by at
  // most F_max tan(0.4) step, the normal force by dF/ds step (about 0.06 N); double counting
  // at the handover would jump by the whole energy (4e-5 J) and force (1 N).
  const Model m(polygon_model());
  const double step = 1e-5, F_max = 1e6 * std::pow(1e-4, 1.5);
  double last_energy = 0.0, last_force = 0.0;
  bool vertex_seen = false, clip_seen = false;
  for (int i = 0; i <= 400; ++i) {
    std::mt19937 same(3);
    const double along = 2e-3 - step * i;
    const TestState s = make_state(m, same, "walk", 0, along, kCorner - 1e-4, 0.4);
    const double V = potential_energy(m, 0.0, s.q);
    const ContactReport r = contact_reports(m, 0.0, s.q, VectorXd::Zero(s.q.size()), VectorXd())[0];
    if (r.active()) (along > 0.0 ? vertex_seen : clip_seen) = true;
    if (i > 0) {
      CHECK_NEAR(V, last_energy, 1.1 * F_max * std::tan(0.4) * step) << "at " << along;
      CHECK_NEAR(r.normal_force, last_force, 0.1) << "at " << along;
    }
    last_energy = V;
    last_force = r.normal_force;
  }
  CHECK(vertex_seen && clip_seen);
  CHECK_EQ(last_force, 0.0);  // the clip point has risen above the line
}

TEST(PolygonContact, OneCornerIsACircleAtThatVertex) {
  // A rounded corner alone on the segment is the circle of the corner radius at the vertex:
  // the same gap, point, normal and energy (1e-12).
  const Model m(polygon_model());
  std::mt19937 rng(5);
  const TestState s = make_state(m, rng, "corner", 0, 0.02, kCorner - 2e-4, 0.4);
  const ContactPair& c = m.contacts()[m.contact_index("block_arm")];
  const Shape& poly = m.shapes()[c.circle];
  Shape circle = poly;
  circle.type = ShapeType::Circle;
  circle.a = poly.vertices[0];
  circle.radius = kCorner;
  double x[6];
  const int cb = m.bodies()[c.body_circle].coordinate, ca = m.bodies()[c.body_segment].coordinate;
  for (int i = 0; i < 3; ++i) x[i] = s.q[cb + i], x[3 + i] = s.q[ca + i];
  const auto gp = detail::contact_geometry(poly, m.shapes()[c.segment], x);
  const auto gc = detail::contact_geometry(circle, m.shapes()[c.segment], x);
  CHECK_NEAR(gp.gap, gc.gap, 1e-12);
  CHECK_NEAR((Eigen::Vector2d(gp.point.x, gp.point.y) - Eigen::Vector2d(gc.point.x, gc.point.y)).norm(), 0.0, 1e-12);
  CHECK_NEAR((Eigen::Vector2d(gp.normal.x, gp.normal.y) - Eigen::Vector2d(gc.normal.x, gc.normal.y)).norm(), 0.0, 1e-12);
  CHECK_NEAR(detail::contact_energy(c, poly, m.shapes()[c.segment], x),
             detail::contact_energy(c, circle, m.shapes()[c.segment], x), 1e-12);
}

TEST(PolygonContact, FlatFaceActsAtTheOverlapsCentreAndTiltRestores) {
  // A square flat on a long segment, pressed in by d: two equal points at its corners, the
  // resultant 2 K d^n at the face's middle; tilted by +a (counter-clockwise), the moment on
  // the block is negative (it turns back).
  ModelSpec s;
  s.bodies = {{"block", 0.05, 2e-5, {0, 0}}};
  ShapeSpec sq;
  sq.name = "sq";
  sq.body = "block";
  sq.type = ShapeType::Polygon;
  sq.vertices = {{-kHalf, -kHalf}, {kHalf, -kHalf}, {kHalf, kHalf}, {-kHalf, kHalf}};
  sq.corner_radius = kCorner;
  s.shapes = {sq, ShapeSpec{"plate", "ground", ShapeType::Segment, {-0.1, 0.0}, {0.1, 0.0}, 0.0}};
  s.contacts = {contact("c", "sq", "plate", ContactLawType::Hertz, 1e6, 0.0)};
  const Model m(s);
  const double d = 1e-4, K = 1e6, n = 1.5;
  VectorXd q(3);
  q << 0.013, kHalf + kCorner - d, 0.0;
  const ContactReport r = contact_reports(m, 0.0, q, VectorXd::Zero(3), VectorXd())[0];
  CHECK_NEAR(r.normal_force, 2.0 * K * std::pow(d, n), 1e-9 * r.normal_force);
  CHECK_NEAR(r.point.x(), 0.013, 1e-9);
  CHECK_NEAR(r.point.y(), 0.0, 1e-12);
  const VectorXd f = -potential_gradient(m, 0.0, q);
  CHECK_NEAR(f[1], 2.0 * K * std::pow(d, n), 1e-9 * r.normal_force);
  CHECK_NEAR(f[2], 0.0, 1e-12);
  q[2] = 0.01;
  CHECK(-potential_gradient(m, 0.0, q)[2] < 0.0);
  q[2] = -0.01;
  CHECK(-potential_gradient(m, 0.0, q)[2] > 0.0);
}

TEST(PolygonContact, ModelRefusesBadPolygons) {
  auto message = [](ModelSpec s) -> std::string {
    try {
      Model m(s);
    } catch (const ModelError& e) {
      return e.what();
    }
    return "";
  };
  ModelSpec s = polygon_model();
  s.shapes[0].vertices = {{0, 0}, {0.01, 0}};
  CHECK(message(s).find("at least 3 vertices") != std::string::npos) << message(s);
  s = polygon_model();
  std::reverse(s.shapes[0].vertices.begin(), s.shapes[0].vertices.end());  // clockwise
  CHECK(message(s).find("vertex 0") != std::string::npos) << message(s);
  s = polygon_model();
  s.shapes[0].vertices = {{0, 0}, {0.02, 0}, {0.005, 0.005}, {0.0, 0.02}};  // a dent at vertex 2
  CHECK(message(s).find("vertex 2") != std::string::npos) << message(s);
  s = polygon_model();
  s.shapes[0].corner_radius = -0.001;
  CHECK(message(s).find("corner radius") != std::string::npos) << message(s);
  s = polygon_model();
  s.contacts[1].segment = "block_shape";  // a polygon as the counterpart
  s.contacts[1].circle = "pad";
  CHECK(message(s).find("is a polygon") != std::string::npos) << message(s);
}
