// The grasp rule: validation at Model build, and its evaluation at a state.
#include "orthograsp/grasp.hpp"

#include <algorithm>
#include <cmath>
#include <set>
#include <stdexcept>

#include "orthograsp/kernel.hpp"
#include "orthograsp/model.hpp"
#include "detail/load_force.hpp"
#include "message_text.hpp"
#include "static/loaded_grasp.hpp"

namespace orthograsp {

namespace {

[[noreturn]] void fail(const std::string& what) { throw ModelError("grasp rule: " + what); }

std::string join(const std::vector<std::string>& names) {
  std::string s;
  for (const std::string& n : names) s += (s.empty() ? "" : ", ") + n;
  return s;
}

// Adds the loads on `body` and its weight to `net` (only those present, so that a model
// without them keeps its numbers bit for bit).
void add_external_force(const Model& model, double t, const Eigen::VectorXd& q, int body, Eigen::Vector2d& net) {
  const int c = model.bodies()[body].coordinate;
  for (const Force& f : model.forces())
    if (f.type == ForceType::Load && f.body_a == body) net += detail::load_world_force(f, t, q.data() + c);
  const Eigen::Vector2d& g = model.spec().gravity;
  if (g.x() != 0.0 || g.y() != 0.0) net += model.bodies()[body].mass * g;
}

// The lever of the object's moment check: the largest semi-axis of its ellipses, and its
// polygons' largest reach from their vertices' mean plus the corner radius (0: the object
// has only circles, whose normal forces pass through their centres).
double noncircular_extent(const Model& model, int body) {
  double extent = 0.0;
  for (const Shape& sh : model.shapes()) {
    if (sh.body != body) continue;
    if (sh.type == ShapeType::Ellipse) extent = std::max(extent, sh.semi_axes.maxCoeff());
    if (sh.type == ShapeType::Polygon) {
      Eigen::Vector2d c = Eigen::Vector2d::Zero();
      for (const Eigen::Vector2d& v : sh.vertices) c += v / static_cast<double>(sh.vertices.size());
      for (const Eigen::Vector2d& v : sh.vertices) extent = std::max(extent, (v - c).norm() + sh.corner_radius);
    }
  }
  return extent;
}

}  // namespace

const char* grasp_verdict_name(GraspVerdict v) {
  switch (v) {
    case GraspVerdict::Holds: return "holds";
    case GraspVerdict::NoObjectDeclared: return "no_object_declared";
    case GraspVerdict::NothingTouches: return "nothing_touches";
    case GraspVerdict::MissingGroup: return "missing_group";
    case GraspVerdict::Unbalanced: return "unbalanced";
  }
  return "?";
}

GraspIndices resolve_grasp_rule(const Model& model) {
  const GraspRule& rule = model.grasp();
  GraspIndices out;
  if (!(std::isfinite(rule.contact_force_threshold) && rule.contact_force_threshold >= 0.0))
    fail("contact_force_threshold must be finite and >= 0 (got " + significant(rule.contact_force_threshold) + ")");
  if (!(std::isfinite(rule.net_force_ratio) && rule.net_force_ratio >= 0.0))
    fail("net_force_ratio must be finite and >= 0 (got " + significant(rule.net_force_ratio) + ")");
  if (rule.object_body.empty()) {
    if (!rule.required_groups.empty()) fail("groups are given but no object body");
    return out;
  }
  for (int b = 0; b < model.num_bodies(); ++b)
    if (model.bodies()[b].name == rule.object_body) out.object = b;
  if (out.object < 0) fail("unknown object body '" + rule.object_body + "'");
  if (model.bodies()[out.object].coordinate < 0) fail("the object body cannot be ground");
  std::set<std::string> group_names;
  for (const GraspGroup& g : rule.required_groups) {
    if (g.name.empty()) fail("a group has an empty name");
    if (!group_names.insert(g.name).second) fail("group '" + g.name + "' is given twice");
    if (g.contacts.empty()) fail("group '" + g.name + "' names no contact");
    std::vector<int> indices;
    std::set<std::string> seen;
    for (const std::string& name : g.contacts) {
      if (!seen.insert(name).second) fail("group '" + g.name + "': contact '" + name + "' is named twice");
      int index = -1;
      for (int c = 0; c < static_cast<int>(model.contacts().size()); ++c)
        if (model.contacts()[c].name == name) index = c;
      if (index < 0) fail("group '" + g.name + "': unknown contact pair '" + name + "'");
      const ContactPair& pair = model.contacts()[index];
      if (pair.body_circle != out.object && pair.body_segment != out.object)
        fail("group '" + g.name + "': contact '" + name + "' does not involve the object body '" + rule.object_body +
             "'");
      indices.push_back(index);
    }
    out.groups.push_back(indices);
  }
  return out;
}

GraspEvaluation evaluate_grasp(const Model& model, double t, const Eigen::VectorXd& q) {
  return evaluate_grasp(model, t, q, VectorXd::Zero(q.size()));
}

GraspEvaluation evaluate_grasp(const Model& model, double t, const Eigen::VectorXd& q, const Eigen::VectorXd& v) {
  return evaluate_grasp(model, t, q, v, VectorXd());
}

GraspEvaluation evaluate_grasp(const Model& model, double t, const Eigen::VectorXd& q, const Eigen::VectorXd& v,
                               const Eigen::VectorXd& onset) {
  return evaluate_grasp_with_object_force(model, t, q, v, onset, nullptr);
}

GraspEvaluation evaluate_grasp_with_object_force(const Model& model, double t, const Eigen::VectorXd& q,
                                                 const Eigen::Vector2d& force) {
  return evaluate_grasp_with_object_force(model, t, q, VectorXd::Zero(q.size()), VectorXd(), &force);
}

GraspEvaluation evaluate_grasp_with_object_force(const Model& model, double t, const Eigen::VectorXd& q,
                                                 const Eigen::VectorXd& v, const Eigen::VectorXd& onset,
                                                 const Eigen::Vector2d* object_force) {
  if (onset.size() != 0 && onset.size() != static_cast<Eigen::Index>(model.contacts().size()))
    throw std::invalid_argument("evaluate_grasp: onset must have one value per contact pair (" +
                                std::to_string(model.contacts().size()) + ") or none");
  if (v.size() != q.size() || !v.allFinite())
    throw std::invalid_argument("evaluate_grasp: v must be finite and have the size of q (" +
                                std::to_string(q.size()) + ")");
  if (q.size() != model.num_coordinates())
    throw std::invalid_argument("evaluate_grasp: expected " + std::to_string(model.num_coordinates()) +
                                " coordinates, got " + std::to_string(q.size()));
  if (!q.allFinite()) throw std::invalid_argument("evaluate_grasp: q is not finite");
  GraspEvaluation e;
  const GraspRule& rule = model.grasp();
  const GraspIndices& idx = model.grasp_indices();
  if (idx.object < 0) {
    e.verdict = GraspVerdict::NoObjectDeclared;
    e.explanation = "the model declares no object body: no grasp is evaluated";
    return e;
  }
  const std::vector<ContactReport> reports = contact_reports(model, t, q, v, onset);
  std::vector<bool> touching(model.contacts().size(), false);
  for (const ContactReport& r : reports) {
    const ContactPair& pair = model.contacts()[r.pair];
    const bool on_circle = pair.body_circle == idx.object;
    if (!on_circle && pair.body_segment != idx.object) continue;
    // The report's forces act on the circle; on the segment's body they are reversed.
    const Eigen::Vector2d force = r.normal_force * r.normal + r.tangential_force * r.tangent;
    e.net_force += on_circle ? force : Eigen::Vector2d(-force);
    e.hold_force += r.normal_force;
    if (r.normal_force > rule.contact_force_threshold) {
      touching[r.pair] = true;
      e.touching.push_back(r.name);
    }
  }
  // The object carries its loads and weight: the contacts balance them, not zero.
  add_external_force(model, t, q, idx.object, e.net_force);
  if (object_force != nullptr) e.net_force += *object_force;  // a load outside the model (escape force)
  for (size_t g = 0; g < idx.groups.size(); ++g) {
    bool any = false;
    for (int c : idx.groups[g]) any = any || touching[c];
    if (!any) e.missing_groups.push_back(rule.required_groups[g].name);
  }
  const double net = e.net_force.norm();
  const double extent = noncircular_extent(model, idx.object);
  if (extent > 0.0) e.net_moment = generalized_forces(model, t, q, v, onset)[model.bodies()[idx.object].coordinate + 2];
  const bool turns = extent > 0.0 && !(std::abs(e.net_moment) <= rule.net_force_ratio * e.hold_force * extent);
  const std::string threshold = significant(rule.contact_force_threshold) + " N";
  if (e.touching.empty()) {
    e.verdict = GraspVerdict::NothingTouches;
    e.explanation = "no contact on '" + rule.object_body + "' is above " + threshold;
  } else if (!e.missing_groups.empty()) {
    e.verdict = GraspVerdict::MissingGroup;
    e.explanation = "no contact above " + threshold + " in group(s) " + join(e.missing_groups) + " (touching: " +
                    join(e.touching) + ")";
  } else if (!(net <= rule.net_force_ratio * e.hold_force)) {
    e.verdict = GraspVerdict::Unbalanced;
    e.explanation = "net contact force on '" + rule.object_body + "' is " + significant(net) + " N, more than " +
                    significant(rule.net_force_ratio) + " x F_hold = " + significant(rule.net_force_ratio * e.hold_force) +
                    " N";
  } else if (turns) {
    e.verdict = GraspVerdict::Unbalanced;
    e.explanation = "net moment on '" + rule.object_body + "' is " + significant(e.net_moment) + " N m, more than " +
                    significant(rule.net_force_ratio) + " x F_hold x its extent = " +
                    significant(rule.net_force_ratio * e.hold_force * extent) + " N m";
  } else {
    e.verdict = GraspVerdict::Holds;
    e.holds = true;
    e.explanation = "holds: " + join(e.touching) + " touch '" + rule.object_body + "', F_hold " +
                    significant(e.hold_force) + " N, net force " + significant(net) + " N";
  }
  return e;
}

}  // namespace orthograsp
