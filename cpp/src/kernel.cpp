#include "orthograsp/kernel.hpp"

#include <array>
#include <cmath>
#include <limits>

#include "detail/force_laws.hpp"

namespace orthograsp {

using detail::Pose;
using detail::Vec;

namespace {

// ---- slots: an element's local coordinates, gathered from q and scattered back ----
template <int K>
std::array<double, 3 * K> gather(const Model& m, const int* bodies, const VecRef& q) {
  std::array<double, 3 * K> x{};
  for (int k = 0; k < K; ++k) {
    const int c = m.bodies()[bodies[k]].coordinate;
    if (c >= 0)
      for (int i = 0; i < 3; ++i) x[3 * k + i] = q[c + i];
  }
  return x;
}

template <int K>
std::array<int, 3 * K> global_index(const Model& m, const int* bodies) {
  std::array<int, 3 * K> idx{};
  for (int k = 0; k < K; ++k) {
    const int c = m.bodies()[bodies[k]].coordinate;
    for (int i = 0; i < 3; ++i) idx[3 * k + i] = c >= 0 ? c + i : -1;
  }
  return idx;
}

// Value, gradient and Hessian of a scalar element function fn(const S* x) -> S.
template <int K, class Fn>
double add_value(const Model& m, const int* bodies, const VecRef& q, const Fn& fn) {
  const auto x = gather<K>(m, bodies, q);
  return fn(x.data());
}

template <int K, class Fn>
void add_gradient(const Model& m, const int* bodies, const VecRef& q, const Fn& fn, double scale,
                  Eigen::Ref<VectorXd> g) {
  constexpr int N = 3 * K;
  const auto x = seed_first<N>(gather<K>(m, bodies, q));
  const auto r = fn(x.data());
  const auto idx = global_index<K>(m, bodies);
  for (int i = 0; i < N; ++i)
    if (idx[i] >= 0) g[idx[i]] += scale * r.d[i];
}

template <int K, class Fn>
void add_hessian(const Model& m, const int* bodies, const VecRef& q, const Fn& fn, double scale,
                 Eigen::Ref<MatrixXd> H) {
  constexpr int N = 3 * K;
  const auto x = seed_second<N>(gather<K>(m, bodies, q));
  const auto r = fn(x.data());
  const auto idx = global_index<K>(m, bodies);
  for (int i = 0; i < N; ++i) {
    if (idx[i] < 0) continue;
    for (int j = 0; j < N; ++j)
      if (idx[j] >= 0) H(idx[i], idx[j]) += scale * r.d[i].d[j];
  }
}

// Cheap value-only tests that let the visitors skip terms that contribute nothing at
// this state (a separated contact, a joint inside its limits, a released hold), so that
// the automatic differentiation runs only where it matters.
bool contact_touches(const Model& m, const ContactPair& c, const VecRef& q) {
  const int bodies[2] = {c.body_circle, c.body_segment};
  const auto x = gather<2>(m, bodies, q);
  return detail::contact_geometry(m.shapes()[c.circle], m.shapes()[c.segment], x.data()).gap < 0.0;
}
bool joint_outside_limits(const Model& m, const Joint& j, const VecRef& q) {
  const int bodies[2] = {j.body_a, j.body_b};
  const auto x = gather<2>(m, bodies, q);
  const double s = detail::joint_coordinate(j, x.data());
  return s > j.upper || s < j.lower;
}
bool force_active(const Force& f, double t) {
  if (f.type == ForceType::BodyHold || f.type == ForceType::JointHold) return detail::hold_active(f.spec, t);
  return true;
}

// Visits every energy term that is non-zero near q as (bodies[2], fn), with fn a generic
// function of the slot coordinates.
template <class Visitor>
void for_each_energy_term(const Model& m, double t, const VecRef& q, Visitor&& visit) {
  for (const Force& f : m.forces()) {
    if (!force_active(f, t)) continue;
    if (f.type == ForceType::Cable) {
      if (f.spec.tension.at(t) == 0.0) continue;
      for (int k = 0; k + 1 < static_cast<int>(f.path_bodies.size()); ++k) {
        const int bodies[2] = {f.path_bodies[k], f.path_bodies[k + 1]};
        visit(bodies, [&f, k, t](const auto* x) { return detail::cable_segment_energy(f, k, t, x); });
      }
      continue;
    }
    if ((f.type == ForceType::JointSpringDamper || f.type == ForceType::LinearSpringDamper) && f.spec.stiffness == 0.0 &&
        f.curve.empty())
      continue;
    if (f.type == ForceType::Load && f.spec.load_axes != LoadAxes::World) continue;  // no potential
    const Joint* joint = f.joint >= 0 ? &m.joints()[f.joint] : nullptr;
    const int bodies[2] = {f.body_a, f.body_b};
    visit(bodies, [&f, joint, t](const auto* x) { return detail::force_energy(f, joint, t, x); });
  }
  const Eigen::Vector2d& g = m.spec().gravity;
  if (g.x() != 0.0 || g.y() != 0.0)
    for (int b = 1; b < static_cast<int>(m.bodies().size()); ++b) {
      const double mass = m.bodies()[b].mass;
      if (mass == 0.0 || m.bodies()[b].coordinate < 0) continue;
      const int bodies[2] = {b, 0};
      visit(bodies, [mass, &g](const auto* x) { return detail::gravity_energy(mass, g, x); });
    }
  for (const Joint& j : m.joints()) {
    if (j.stop_stiffness == 0.0 || !joint_outside_limits(m, j, q)) continue;
    const int bodies[2] = {j.body_a, j.body_b};
    visit(bodies, [&j](const auto* x) { return detail::joint_stop_energy(j, x); });
  }
  for (const ContactPair& c : m.contacts()) {
    if (!contact_touches(m, c, q)) continue;
    const Shape& circle = m.shapes()[c.circle];
    const Shape& segment = m.shapes()[c.segment];
    const int bodies[2] = {c.body_circle, c.body_segment};
    visit(bodies, [&c, &circle, &segment](const auto* x) { return detail::contact_energy(c, circle, segment, x); });
  }
}

// Visits every dissipative term that is non-zero near (q, v) as (bodies[2], fn(x, xd, Q)).
template <class Visitor>
void for_each_dissipative_term(const Model& m, double t, const VecRef& q, const VecRef& onset, Visitor&& visit) {
  for (const Force& f : m.forces()) {
    if (f.type == ForceType::PointActuator || f.type == ForceType::ConstantForce ||
        f.type == ForceType::ConstantTorque || f.type == ForceType::Cable || f.type == ForceType::PointForce ||
        f.type == ForceType::JointTorque || !force_active(f, t))
      continue;
    const bool follower = f.type == ForceType::Load && f.spec.load_axes == LoadAxes::Body;
    if (f.type == ForceType::Load && !follower) continue;
    if (!follower && f.spec.damping == 0.0 && f.spec.angular_damping == 0.0) continue;
    const Joint* joint = f.joint >= 0 ? &m.joints()[f.joint] : nullptr;
    const int bodies[2] = {f.body_a, f.body_b};
    visit(bodies, [&f, joint, t](const auto* x, const auto* xd, auto* Q) {
      detail::force_dissipative(f, joint, t, x, xd, Q);
    });
  }
  for (const Joint& j : m.joints()) {
    if (j.stop_damping == 0.0 || !joint_outside_limits(m, j, q)) continue;
    const int bodies[2] = {j.body_a, j.body_b};
    visit(bodies, [&j](const auto* x, const auto* xd, auto* Q) { detail::joint_stop_dissipative(j, x, xd, Q); });
  }
  for (int k = 0; k < static_cast<int>(m.contacts().size()); ++k) {
    const ContactPair& c = m.contacts()[k];
    if (c.law.hysteresis_factor() == 0.0 && c.friction.coefficient == 0.0) continue;
    if (!contact_touches(m, c, q)) continue;
    const Shape& circle = m.shapes()[c.circle];
    const Shape& segment = m.shapes()[c.segment];
    const double v0 = onset.size() > k ? onset[k] : 0.0;
    const int bodies[2] = {c.body_circle, c.body_segment};
    visit(bodies, [&c, &circle, &segment, v0](const auto* x, const auto* xd, auto* Q) {
      detail::contact_dissipative(c, circle, segment, v0, x, xd, Q);
    });
  }
}

void check_sizes(const Model& m, const VecRef& q, const char* what) {
  if (q.size() != m.num_coordinates())
    throw std::invalid_argument(std::string(what) + ": expected " + std::to_string(m.num_coordinates()) +
                                " coordinates, got " + std::to_string(q.size()));
}
void check_onset(const Model& m, const VecRef& onset) {
  if (onset.size() != 0 && onset.size() != static_cast<Eigen::Index>(m.contacts().size()))
    throw std::invalid_argument("onset velocities: expected one per contact pair (" +
                                std::to_string(m.contacts().size()) + ") or none, got " +
                                std::to_string(onset.size()));
}

}  // namespace

// ---- kinematics ---------------------------------------------------------------------
Eigen::Vector2d body_point_position(const Model& m, const VecRef& q, int body, const Eigen::Vector2d& user_local) {
  const Body& b = m.bodies().at(body);
  const Eigen::Vector2d s = user_local - b.com;
  if (b.coordinate < 0) return s;
  const double c = std::cos(q[b.coordinate + 2]), sn = std::sin(q[b.coordinate + 2]);
  return {q[b.coordinate] + c * s.x() - sn * s.y(), q[b.coordinate + 1] + sn * s.x() + c * s.y()};
}

Eigen::Vector2d point_position(const Model& m, const VecRef& q, int point) {
  check_sizes(m, q, "point_position");
  const Point& p = m.points().at(point);
  const Body& b = m.bodies()[p.body];
  return body_point_position(m, q, p.body, p.local + b.com);
}

Eigen::Vector2d point_velocity(const Model& m, const VecRef& q, const VecRef& v, int point) {
  check_sizes(m, q, "point_velocity");
  check_sizes(m, v, "point_velocity");
  const Point& p = m.points().at(point);
  const int c = m.bodies()[p.body].coordinate;
  if (c < 0) return Eigen::Vector2d::Zero();
  const double* x = q.data() + c;
  const Pose<double> pose(x);
  const Vec<double> r = detail::point_velocity(pose, v.data() + c, p.local);
  return {r.x, r.y};
}

VectorXd joint_coordinates(const Model& m, const VecRef& q) {
  check_sizes(m, q, "joint_coordinates");
  VectorXd s(m.joints().size());
  for (size_t k = 0; k < m.joints().size(); ++k) {
    const Joint& j = m.joints()[k];
    if (j.type == JointType::Weld) {
      s[k] = std::numeric_limits<double>::quiet_NaN();
      continue;
    }
    const int bodies[2] = {j.body_a, j.body_b};
    s[k] = add_value<2>(m, bodies, q, [&j](const auto* x) { return detail::joint_coordinate(j, x); });
  }
  return s;
}

VectorXd joint_rates(const Model& m, const VecRef& q, const VecRef& v) {
  check_sizes(m, q, "joint_rates");
  check_sizes(m, v, "joint_rates");
  VectorXd s(m.joints().size());
  for (size_t k = 0; k < m.joints().size(); ++k) {
    const Joint& j = m.joints()[k];
    if (j.type == JointType::Weld) {
      s[k] = std::numeric_limits<double>::quiet_NaN();
      continue;
    }
    const int bodies[2] = {j.body_a, j.body_b};
    const auto x = gather<2>(m, bodies, q), xd = gather<2>(m, bodies, v);
    double grad[6];
    detail::joint_coordinate_gradient(j, x.data(), grad);
    double rate = 0.0;
    for (int i = 0; i < 6; ++i) rate += grad[i] * xd[i];
    s[k] = rate;
  }
  return s;
}

double cable_length(const Model& m, const VecRef& q, int force) {
  check_sizes(m, q, "cable_length");
  const Force& f = m.forces().at(force);
  if (f.type != ForceType::Cable) throw ModelError("force element '" + f.name + "' is not a cable");
  double length = 0.0;
  for (int k = 0; k + 1 < static_cast<int>(f.path_bodies.size()); ++k) {
    const int bodies[2] = {f.path_bodies[k], f.path_bodies[k + 1]};
    length += add_value<2>(m, bodies, q, [&f, k](const auto* x) { return detail::cable_segment_length(f, k, x); });
  }
  return length;
}

double actuator_force(const Model& m, int force, double t) {
  const Force& f = m.forces().at(force);
  if (f.type != ForceType::PointActuator && f.type != ForceType::PointForce)
    throw ModelError("force element '" + f.name + "' is not a point actuator");
  if (std::isnan(t)) throw std::invalid_argument("actuator_force: t is NaN");
  if (f.type == ForceType::PointForce) return f.spec.drive.at(t);
  return f.spec.pressure.at(t) * f.spec.area;
}

double actuator_torque(const Model& m, int force, double t) {
  const Force& f = m.forces().at(force);
  if (f.type != ForceType::JointTorque) throw ModelError("force element '" + f.name + "' is not a joint torque");
  if (std::isnan(t)) throw std::invalid_argument("actuator_torque: t is NaN");
  return f.spec.drive.at(t);
}

// ---- constraints ---------------------------------------------------------------------
VectorXd constraint_residual(const Model& m, const VecRef& q, double t) {
  check_sizes(m, q, "constraint_residual");
  if (std::isnan(t)) throw std::invalid_argument("constraint_residual: t is NaN");
  VectorXd phi(m.num_constraints());
  for (const Joint& j : m.joints()) {
    const int bodies[2] = {j.body_a, j.body_b};
    const auto x = gather<2>(m, bodies, q);
    double out[3];
    detail::joint_residual(j, x.data(), out);
    for (int r = 0; r < j.rows; ++r) phi[j.first_row + r] = out[r];
  }
  for (const Drive& d : m.drives()) {
    const Joint& j = m.joints()[d.joint];
    const int bodies[2] = {j.body_a, j.body_b};
    phi[d.row] = add_value<2>(m, bodies, q, [&j](const auto* x) { return detail::joint_coordinate(j, x); }) -
                 d.position.at(t);
  }
  return phi;
}

VectorXd constraint_time_derivative(const Model& m, double t) {
  if (std::isnan(t)) throw std::invalid_argument("constraint_time_derivative: t is NaN");
  VectorXd phit = VectorXd::Zero(m.num_constraints());
  for (const Drive& d : m.drives()) phit[d.row] = -d.position.rate(t);
  return phit;
}

MatrixXd constraint_jacobian(const Model& m, const VecRef& q) {
  check_sizes(m, q, "constraint_jacobian");
  MatrixXd J = MatrixXd::Zero(m.num_constraints(), m.num_coordinates());
  for (const Joint& j : m.joints()) {
    const int bodies[2] = {j.body_a, j.body_b};
    const auto x = seed_first<6>(gather<2>(m, bodies, q));
    Dual<double, 6> out[3];
    detail::joint_residual(j, x.data(), out);
    const auto idx = global_index<2>(m, bodies);
    for (int r = 0; r < j.rows; ++r)
      for (int i = 0; i < 6; ++i)
        if (idx[i] >= 0) J(j.first_row + r, idx[i]) += out[r].d[i];
  }
  for (const Drive& d : m.drives()) {
    const Joint& j = m.joints()[d.joint];
    const int bodies[2] = {j.body_a, j.body_b};
    VectorXd row = VectorXd::Zero(m.num_coordinates());
    add_gradient<2>(m, bodies, q, [&j](const auto* x) { return detail::joint_coordinate(j, x); }, 1.0, row);
    J.row(d.row) = row.transpose();
  }
  return J;
}

VectorXd constraint_gamma(const Model& m, const VecRef& q, const VecRef& v, double t) {
  check_sizes(m, q, "constraint_gamma");
  check_sizes(m, v, "constraint_gamma");
  if (std::isnan(t)) throw std::invalid_argument("constraint_gamma: t is NaN");
  // Second directional derivative of Phi along v: x(s) = q + s v, gamma = -d2 Phi/ds2.
  using D1 = Dual<double, 1>;
  using D2 = Dual<D1, 1>;
  VectorXd gamma(m.num_constraints());
  for (const Joint& j : m.joints()) {
    const int bodies[2] = {j.body_a, j.body_b};
    const auto xq = gather<2>(m, bodies, q), xv = gather<2>(m, bodies, v);
    std::array<D2, 6> x;
    for (int i = 0; i < 6; ++i) {
      D1 inner(xq[i]);
      inner.d[0] = xv[i];
      x[i].v = inner;
      x[i].d[0] = D1(xv[i]);
    }
    D2 out[3];
    detail::joint_residual(j, x.data(), out);
    for (int r = 0; r < j.rows; ++r) gamma[j.first_row + r] = -out[r].d[0].d[0];
  }
  for (const Drive& d : m.drives()) {
    const Joint& j = m.joints()[d.joint];
    const int bodies[2] = {j.body_a, j.body_b};
    const auto xq = gather<2>(m, bodies, q), xv = gather<2>(m, bodies, v);
    std::array<D2, 6> x;
    for (int i = 0; i < 6; ++i) {
      D1 inner(xq[i]);
      inner.d[0] = xv[i];
      x[i].v = inner;
      x[i].d[0] = D1(xv[i]);
    }
    gamma[d.row] = -detail::joint_coordinate(j, x.data()).d[0].d[0] + d.position.acceleration(t);
  }
  return gamma;
}

MatrixXd constraint_hessian_contraction(const Model& m, const VecRef& q, const VecRef& w) {
  check_sizes(m, q, "constraint_hessian_contraction");
  if (w.size() != m.num_constraints())
    throw std::invalid_argument("constraint_hessian_contraction: expected " + std::to_string(m.num_constraints()) +
                                " weights, got " + std::to_string(w.size()));
  MatrixXd H = MatrixXd::Zero(m.num_coordinates(), m.num_coordinates());
  for (const Joint& j : m.joints()) {
    const int bodies[2] = {j.body_a, j.body_b};
    auto fn = [&j, &w](const auto* x) {
      using S = std::decay_t<decltype(x[0])>;
      S out[3];
      detail::joint_residual(j, x, out);
      S sum = S(0.0);
      for (int r = 0; r < j.rows; ++r) sum += w[j.first_row + r] * out[r];
      return sum;
    };
    add_hessian<2>(m, bodies, q, fn, 1.0, H);
  }
  for (const Drive& d : m.drives()) {
    if (w[d.row] == 0.0) continue;
    const Joint& j = m.joints()[d.joint];
    const int bodies[2] = {j.body_a, j.body_b};
    add_hessian<2>(m, bodies, q, [&j](const auto* x) { return detail::joint_coordinate(j, x); }, w[d.row], H);
  }
  return H;
}

MatrixXd constraint_velocity_jacobian(const Model& m, const VecRef& q, const VecRef& v) {
  check_sizes(m, q, "constraint_velocity_jacobian");
  check_sizes(m, v, "constraint_velocity_jacobian");
  // Outer layer: direction v (Phi_q v); inner layer: gradient in the 6 slot coordinates.
  using Inner = Dual<double, 6>;
  using Outer = Dual<Inner, 1>;
  MatrixXd J = MatrixXd::Zero(m.num_constraints(), m.num_coordinates());
  for (const Joint& j : m.joints()) {
    const int bodies[2] = {j.body_a, j.body_b};
    const auto xq = gather<2>(m, bodies, q), xv = gather<2>(m, bodies, v);
    std::array<Outer, 6> x;
    for (int i = 0; i < 6; ++i) {
      x[i].v = Inner::variable(xq[i], i);
      x[i].d[0] = Inner(xv[i]);
    }
    Outer out[3];
    detail::joint_residual(j, x.data(), out);
    const auto idx = global_index<2>(m, bodies);
    for (int r = 0; r < j.rows; ++r)
      for (int i = 0; i < 6; ++i)
        if (idx[i] >= 0) J(j.first_row + r, idx[i]) += out[r].d[0].d[i];
  }
  for (const Drive& d : m.drives()) {
    const Joint& j = m.joints()[d.joint];
    const int bodies[2] = {j.body_a, j.body_b};
    const auto xq = gather<2>(m, bodies, q), xv = gather<2>(m, bodies, v);
    std::array<Outer, 6> x;
    for (int i = 0; i < 6; ++i) {
      x[i].v = Inner::variable(xq[i], i);
      x[i].d[0] = Inner(xv[i]);
    }
    const Outer out = detail::joint_coordinate(j, x.data());
    const auto idx = global_index<2>(m, bodies);
    for (int i = 0; i < 6; ++i)
      if (idx[i] >= 0) J(d.row, idx[i]) += out.d[0].d[i];
  }
  return J;
}

// ---- inertia ------------------------------------------------------------------------
VectorXd mass_diagonal(const Model& m) {
  VectorXd d(m.num_coordinates());
  for (const Body& b : m.bodies()) {
    if (b.coordinate < 0) continue;
    d[b.coordinate] = d[b.coordinate + 1] = b.mass;
    d[b.coordinate + 2] = b.inertia;
  }
  return d;
}

double kinetic_energy(const Model& m, const VecRef& v) {
  check_sizes(m, v, "kinetic_energy");
  return 0.5 * v.dot(mass_diagonal(m).cwiseProduct(v));
}

// ---- energy and forces -----------------------------------------------------------------
double potential_energy(const Model& m, double t, const VecRef& q) {
  check_sizes(m, q, "potential_energy");
  double V = 0.0;
  for_each_energy_term(m, t, q, [&](const int* bodies, const auto& fn) { V += add_value<2>(m, bodies, q, fn); });
  return V;
}

VectorXd potential_gradient(const Model& m, double t, const VecRef& q) {
  check_sizes(m, q, "potential_gradient");
  VectorXd g = VectorXd::Zero(m.num_coordinates());
  for_each_energy_term(m, t, q, [&](const int* bodies, const auto& fn) { add_gradient<2>(m, bodies, q, fn, 1.0, g); });
  return g;
}

MatrixXd potential_hessian(const Model& m, double t, const VecRef& q) {
  check_sizes(m, q, "potential_hessian");
  MatrixXd H = MatrixXd::Zero(m.num_coordinates(), m.num_coordinates());
  for_each_energy_term(m, t, q, [&](const int* bodies, const auto& fn) { add_hessian<2>(m, bodies, q, fn, 1.0, H); });
  return H;
}

VectorXd generalized_forces(const Model& m, double t, const VecRef& q, const VecRef& v, const VecRef& onset) {
  check_sizes(m, q, "generalized_forces");
  check_sizes(m, v, "generalized_forces");
  check_onset(m, onset);
  VectorXd f = -potential_gradient(m, t, q);
  for_each_dissipative_term(m, t, q, onset, [&](const int* bodies, const auto& fn) {
    const auto x = gather<2>(m, bodies, q), xd = gather<2>(m, bodies, v);
    double Q[6] = {0, 0, 0, 0, 0, 0};
    fn(x.data(), xd.data(), Q);
    const auto idx = global_index<2>(m, bodies);
    for (int i = 0; i < 6; ++i)
      if (idx[i] >= 0) f[idx[i]] += Q[i];
  });
  return f;
}

ForceJacobians generalized_force_jacobians(const Model& m, double t, const VecRef& q, const VecRef& v,
                                           const VecRef& onset) {
  check_sizes(m, q, "generalized_force_jacobians");
  check_sizes(m, v, "generalized_force_jacobians");
  check_onset(m, onset);
  const int n = m.num_coordinates();
  ForceJacobians J;
  J.f = -potential_gradient(m, t, q);
  J.dq = -potential_hessian(m, t, q);
  J.dv = MatrixXd::Zero(n, n);
  using D = Dual<double, 12>;
  for_each_dissipative_term(m, t, q, onset, [&](const int* bodies, const auto& fn) {
    const auto xq = gather<2>(m, bodies, q), xv = gather<2>(m, bodies, v);
    std::array<D, 6> x, xd;
    for (int i = 0; i < 6; ++i) {
      x[i] = D::variable(xq[i], i);
      xd[i] = D::variable(xv[i], 6 + i);
    }
    D Q[6];
    for (auto& e : Q) e = D(0.0);
    fn(x.data(), xd.data(), Q);
    const auto idx = global_index<2>(m, bodies);
    for (int i = 0; i < 6; ++i) {
      if (idx[i] < 0) continue;
      J.f[idx[i]] += Q[i].v;
      for (int k = 0; k < 6; ++k) {
        if (idx[k] < 0) continue;
        J.dq(idx[i], idx[k]) += Q[i].d[k];
        J.dv(idx[i], idx[k]) += Q[i].d[6 + k];
      }
    }
  });
  return J;
}

// ---- inequalities -------------------------------------------------------------------
VectorXd inequality_values(const Model& m, const VecRef& q) {
  check_sizes(m, q, "inequality_values");
  VectorXd h(m.inequalities().size());
  for (size_t k = 0; k < m.inequalities().size(); ++k) {
    const Inequality& in = m.inequalities()[k];
    h[k] = add_value<3>(m, in.body, q, [&in, &m](const auto* x) { return detail::inequality_value(in, m, x); });
  }
  return h;
}

MatrixXd inequality_jacobian(const Model& m, const VecRef& q) {
  check_sizes(m, q, "inequality_jacobian");
  MatrixXd J = MatrixXd::Zero(m.inequalities().size(), m.num_coordinates());
  for (size_t k = 0; k < m.inequalities().size(); ++k) {
    const Inequality& in = m.inequalities()[k];
    VectorXd row = VectorXd::Zero(m.num_coordinates());
    add_gradient<3>(m, in.body, q, [&in, &m](const auto* x) { return detail::inequality_value(in, m, x); }, 1.0, row);
    J.row(k) = row.transpose();
  }
  return J;
}

MatrixXd inequality_hessian_contraction(const Model& m, const VecRef& q, const VecRef& w) {
  check_sizes(m, q, "inequality_hessian_contraction");
  if (w.size() != static_cast<Eigen::Index>(m.inequalities().size()))
    throw std::invalid_argument("inequality_hessian_contraction: expected one weight per inequality");
  MatrixXd H = MatrixXd::Zero(m.num_coordinates(), m.num_coordinates());
  for (size_t k = 0; k < m.inequalities().size(); ++k) {
    if (w[k] == 0.0) continue;
    const Inequality& in = m.inequalities()[k];
    add_hessian<3>(m, in.body, q, [&in, &m](const auto* x) { return detail::inequality_value(in, m, x); }, w[k], H);
  }
  return H;
}

// ---- contacts ---------------------------------------------------------------------------
std::vector<ContactReport> contact_reports(const Model& m, double t, const VecRef& q, const VecRef& v,
                                           const VecRef& onset) {
  check_sizes(m, q, "contact_reports");
  check_sizes(m, v, "contact_reports");
  check_onset(m, onset);
  std::vector<ContactReport> reports;
  for (int k = 0; k < static_cast<int>(m.contacts().size()); ++k) {
    const ContactPair& c = m.contacts()[k];
    const int bodies[2] = {c.body_circle, c.body_segment};
    const auto x = gather<2>(m, bodies, q), xd = gather<2>(m, bodies, v);
    const double v0 = onset.size() > k ? onset[k] : 0.0;
    const auto r = detail::contact_force(c, m.shapes()[c.circle], m.shapes()[c.segment], v0, x.data(), xd.data());
    ContactReport rep;
    rep.name = c.name;
    rep.pair = k;
    rep.gap = r.geometry.gap;
    rep.indentation = r.indentation;
    rep.indentation_rate = r.indentation_rate;
    rep.tangential_velocity = r.tangential_velocity;
    rep.normal_force = r.normal;
    rep.tangential_force = r.tangential;
    rep.point = {r.geometry.point.x, r.geometry.point.y};
    rep.normal = {r.geometry.normal.x, r.geometry.normal.y};
    rep.tangent = {r.geometry.tangent.x, r.geometry.tangent.y};
    rep.segment_case = static_cast<int>(r.geometry.which);
    rep.along = r.geometry.along;
    reports.push_back(rep);
  }
  return reports;
}

Eigen::Vector3d joint_reaction(const Model& m, const VecRef& q, const VecRef& lambda, int joint) {
  check_sizes(m, q, "joint_reaction");
  if (lambda.size() != m.num_constraints())
    throw std::invalid_argument("joint_reaction: expected " + std::to_string(m.num_constraints()) + " multipliers");
  const Joint& j = m.joints().at(joint);
  const int bodies[2] = {j.body_a, j.body_b};
  const auto x = seed_first<6>(gather<2>(m, bodies, q));
  Dual<double, 6> out[3];
  detail::joint_residual(j, x.data(), out);
  // Generalized constraint force on B: -(dPhi_j/dq_B)^T lambda_j.
  Eigen::Vector3d Q = Eigen::Vector3d::Zero();
  for (int r = 0; r < j.rows; ++r)
    for (int i = 0; i < 3; ++i) Q[i] -= out[r].d[3 + i] * lambda[j.first_row + r];
  // Moment about B's joint point instead of its centre of mass.
  const std::array<double, 3> xb{x[3].v, x[4].v, x[5].v};
  const Pose<double> PB(xb.data());
  const Vec<double> rb = PB.rotate(j.b);
  Q[2] -= rb.x * Q[1] - rb.y * Q[0];
  return Q;
}

}  // namespace orthograsp
