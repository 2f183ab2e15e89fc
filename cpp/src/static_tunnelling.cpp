// Tunnelling between two points of the continuation, measured on the contact geometry.
#include <algorithm>
#include <cmath>
#include <exception>

#include "detail/force_laws.hpp"
#include "orthograsp/assembly.hpp"
#include "orthograsp/kernel.hpp"
#include "orthograsp/static_time.hpp"
#include "static/tunnelling.hpp"
#include "message_text.hpp"

namespace orthograsp {

namespace {

// A point given relative to `body`'s centre of mass, in the world.
Eigen::Vector2d to_world(const Model& m, const Eigen::VectorXd& q, int body, const Eigen::Vector2d& local) {
  return body_point_position(m, q, body, local + m.bodies()[body].com);
}

// A world point relative to `body`'s centre of mass, in the body's frame.
Eigen::Vector2d to_body(const Model& m, const Eigen::VectorXd& q, int body, const Eigen::Vector2d& world) {
  const Body& b = m.bodies()[body];
  if (b.coordinate < 0) return world;
  const double c = std::cos(q[b.coordinate + 2]), s = std::sin(q[b.coordinate + 2]);
  const Eigen::Vector2d d = world - Eigen::Vector2d(q[b.coordinate], q[b.coordinate + 1]);
  return {c * d.x() + s * d.y(), -s * d.x() + c * d.y()};
}

double cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

// Does the path c0 -> c1 cut the segment a-b (strictly from one side to the other)?
bool crosses(const Eigen::Vector2d& c0, const Eigen::Vector2d& c1, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double d0 = cross(ab, c0 - a), d1 = cross(ab, c1 - a);
  if (!(d0 * d1 < 0.0)) return false;
  const Eigen::Vector2d p = c0 + (c1 - c0) * (d0 / (d0 - d1));
  const double t = (p - a).dot(ab) / ab.squaredNorm();
  return t >= 0.0 && t <= 1.0;
}

}  // namespace

std::vector<ContactReport> reports_at(const Model& m, const Eigen::VectorXd& q) {
  return contact_reports(m, kStaticTime, q, Eigen::VectorXd::Zero(q.size()), Eigen::VectorXd());
}

// Has contact k's circle centre crossed its segment from `before` to `q`?
bool centre_crossed(const Model& m, int k, const Eigen::VectorXd& before, const Eigen::VectorXd& q) {
  const ContactPair& c = m.contacts()[k];
  const Shape &circle = m.shapes()[c.circle], &segment = m.shapes()[c.segment];
  const Eigen::Vector2d c0 = to_body(m, before, c.body_segment, to_world(m, before, c.body_circle, circle.a));
  const Eigen::Vector2d c1 = to_body(m, q, c.body_segment, to_world(m, q, c.body_circle, circle.a));
  return crosses(c0, c1, segment.a, segment.b);
}

Tunnelling find_tunnelling(const Model& m, const Eigen::VectorXd& before, const Eigen::VectorXd& after) {
  const std::vector<ContactReport> at_before = reports_at(m, before), at_after = reports_at(m, after);
  for (int k = 0; k < static_cast<int>(m.contacts().size()); ++k) {
    const ContactPair& c = m.contacts()[k];
    if (at_before[k].gap >= 0.0 && !at_after[k].active() && centre_crossed(m, k, before, after))
      return {TunnellingKind::CentreCrossed, k};
    const double size = detail::contact_size(m.shapes()[c.circle], m.shapes()[c.segment]);
    if (at_after[k].indentation > kTunnellingIndentationFraction * size && at_after[k].indentation > at_before[k].indentation)
      return {TunnellingKind::DeepIndentation, k};
  }
  return {};
}

Eigen::VectorXd first_touch(const Model& m, const Eigen::VectorXd& before, const Eigen::VectorXd& after, int contact,
                            const std::vector<int>& fixed) {
  Eigen::VectorXd q = after;
  for (int i = 1; i <= kTouchSteps; ++i) {
    q = before + (after - before) * (static_cast<double>(i) / kTouchSteps);
    if (reports_at(m, q)[contact].indentation > 0.0 || centre_crossed(m, contact, before, q)) break;
  }
  std::vector<Prescription> keep;
  for (int c : fixed) keep.push_back(Prescription::body(c / 3 + 1, c % 3, before[c]));
  try {
    return assemble(m, q, keep).q;
  } catch (const std::exception&) {
    return before;
  }
}

std::string describe(const Model& m, const Tunnelling& t) {
  if (!t.found()) return "no contact tunnelled";
  const std::string name = "contact '" + m.contacts()[t.contact].name + "'";
  if (t.kind == TunnellingKind::CentreCrossed) return name + ": the circle's centre crossed its segment";
  return name + ": indented beyond " + significant(kTunnellingIndentationFraction) +
         " of the smaller body's size (radius or segment length)";
}

}  // namespace orthograsp
