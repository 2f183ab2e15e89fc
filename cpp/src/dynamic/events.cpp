#include "dynamic/events.hpp"

#include <algorithm>
#include <cmath>

#include "detail/force_laws.hpp"

namespace orthograsp::dynamic {

namespace {

// Slot array (pose of body a, pose of body b) read from q; ground is the zero pose.
void gather_slots(const Model& m, int body_a, int body_b, const double* q, double* x) {
  const int bodies[2] = {body_a, body_b};
  for (int k = 0; k < 2; ++k) {
    const int c = m.bodies()[bodies[k]].coordinate;
    for (int i = 0; i < 3; ++i) x[3 * k + i] = c >= 0 ? q[c + i] : 0.0;
  }
}

}  // namespace

EventTracker::EventTracker(const Model& model) : model_(model) {
  for (int j = 0; j < static_cast<int>(model.joints().size()); ++j) {
    const Joint& joint = model.joints()[j];
    if (joint.type == JointType::Weld) continue;
    if (std::isfinite(joint.lower)) limits_.push_back({j, -1});
    if (std::isfinite(joint.upper)) limits_.push_back({j, +1});
  }
  in_contact_.assign(model.contacts().size(), 0);
  in_stop_.assign(limits_.size(), 0);
}

void EventTracker::root_values(const double* q, double* g) const {
  const Model& m = model_;
  const int nc = num_contacts();
  double x[6];
  for (int k = 0; k < nc; ++k) {
    const ContactPair& c = m.contacts()[k];
    gather_slots(m, c.body_circle, c.body_segment, q, x);
    g[k] = detail::contact_geometry(m.shapes()[c.circle], m.shapes()[c.segment], x).gap;
  }
  for (size_t i = 0; i < limits_.size(); ++i) {
    const Joint& j = m.joints()[limits_[i].joint];
    gather_slots(m, j.body_a, j.body_b, q, x);
    const double coordinate = detail::joint_coordinate(j, x);
    g[nc + i] = limits_[i].side < 0 ? coordinate - j.lower : j.upper - coordinate;
  }
}

double EventTracker::contact_step_limit(const double* q, const double* v) const {
  const Model& m = model_;
  double limit = kInf;
  double x[6], xd[6];
  for (int k = 0; k < num_contacts(); ++k) {
    const ContactPair& c = m.contacts()[k];
    gather_slots(m, c.body_circle, c.body_segment, q, x);
    gather_slots(m, c.body_circle, c.body_segment, v, xd);
    const Shape& circle = m.shapes()[c.circle];
    const auto r = detail::contact_force(c, circle, m.shapes()[c.segment], 0.0, x, xd);
    const double approach = r.indentation_rate;  // -d(gap)/dt
    if (r.geometry.gap > 0.0 && approach > 0.0)
      limit = std::min(limit, (r.geometry.gap + 0.5 * detail::convex_shape_size(circle)) / approach);
  }
  return limit;
}

void EventTracker::start(const VectorXd& q) {
  const int nc = num_contacts();
  std::vector<double> g(num_roots());
  root_values(q.data(), g.data());
  for (int k = 0; k < nc; ++k) in_contact_[k] = g[k] < 0.0;
  for (size_t i = 0; i < limits_.size(); ++i) in_stop_[i] = g[nc + i] < 0.0;
}

bool EventTracker::apply_roots(double t, const VectorXd& q, const VectorXd& v, const std::vector<int>& roots,
                               VectorXd& onset, std::vector<Event>& events) {
  const Model& m = model_;
  const int nc = num_contacts();
  const VectorXd rates = limits_.empty() ? VectorXd() : joint_rates(m, q, v);
  std::vector<ContactReport> reports;
  bool changed = false;
  for (int r = 0; r < num_roots(); ++r) {
    if (roots[r] == 0) continue;
    const bool falling = roots[r] < 0;
    if (r < nc) {
      if (reports.empty()) reports = contact_reports(m, t, q, v, onset);
      const double rate = reports[r].indentation_rate;
      if (falling && !in_contact_[r]) {
        in_contact_[r] = 1;
        onset[r] = std::max(rate, 0.0);
        events.push_back(Event{t, EventKind::Onset, m.contacts()[r].name, r, rate});
      } else if (!falling && in_contact_[r]) {
        in_contact_[r] = 0;
        onset[r] = 0.0;
        events.push_back(Event{t, EventKind::Separation, m.contacts()[r].name, r, -rate});
      } else {
        ++ignored_roots_;
        continue;
      }
    } else {
      const int i = r - nc;
      const int j = limits_[i].joint;
      if (falling && !in_stop_[i]) {
        in_stop_[i] = 1;
        events.push_back(Event{t, EventKind::Limit, m.joints()[j].name, j, rates[j]});
      } else if (!falling && in_stop_[i]) {
        in_stop_[i] = 0;
        events.push_back(Event{t, EventKind::LimitExit, m.joints()[j].name, j, rates[j]});
      } else {
        ++ignored_roots_;
        continue;
      }
    }
    ++root_events_;
    changed = true;
  }
  return changed;
}

void EventTracker::add_releases(double ts, std::vector<Event>& events) const {
  for (int k = 0; k < static_cast<int>(model_.forces().size()); ++k) {
    const Force& f = model_.forces()[k];
    if ((f.type == ForceType::BodyHold || f.type == ForceType::JointHold) && f.spec.release_time == ts)
      events.push_back(Event{ts, EventKind::Release, f.name, k, 0.0});
  }
}

SwitchSchedule::SwitchSchedule(const Model& model, double t0, double t_end) : t_end_(t_end), last_switch_(-kInf) {
  for (double ts : model.switching_times()) {
    last_switch_ = std::max(last_switch_, ts);
    if (ts > t0 && ts < t_end) stops_.push_back(ts);
  }
  std::sort(stops_.begin(), stops_.end());
  stops_.erase(std::unique(stops_.begin(), stops_.end()), stops_.end());
  stops_.push_back(t_end);
}

}  // namespace orthograsp::dynamic
