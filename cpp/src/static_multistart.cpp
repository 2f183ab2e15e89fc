// Multistart over initial positions of one body (the object). All starts advance through
// the continuation stages in lockstep, so that starts that reached the same point are
// merged after every stage (the rest of their path is identical) and starts whose object
// touches nothing stop early; each stage's starts run on a thread pool.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <mutex>

#include "orthograsp/assembly.hpp"
#include "orthograsp/static_problem.hpp"
#include "orthograsp/static_solver.hpp"

namespace orthograsp {

namespace {

constexpr double kStaticTime = kInf;

bool same_point(const VectorXd& a, const VectorXd& b, double tol) { return (a - b).cwiseAbs().maxCoeff() <= tol; }

bool object_touched(const Model& m, const VectorXd& q, int body) {
  const VectorXd v = VectorXd::Zero(q.size());
  for (const ContactReport& r : contact_reports(m, kStaticTime, q, v, VectorXd())) {
    const ContactPair& c = m.contacts()[r.pair];
    if ((c.body_circle == body || c.body_segment == body) && r.indentation > 0.0) return true;
  }
  return false;
}

// Merges states that converged to the same point; returns the survivors' indices.
std::vector<int> merge_states(std::vector<StageState>& states, const std::vector<int>& alive, double tol) {
  std::vector<int> kept;
  for (int i : alive) {
    bool merged = false;
    for (int k : kept)
      if (states[k].settled == states[i].settled && same_point(states[k].q, states[i].q, tol)) {
        states[k].starts += states[i].starts;
        states[i].starts = 0;
        merged = true;
        break;
      }
    if (!merged) kept.push_back(i);
  }
  return kept;
}

}  // namespace

Result StaticSolver::solve_multistart(const Eigen::VectorXd& q0, const Eigen::MatrixXd& starts) const {
  if (model_.grasp_indices().object < 0)
    throw ModelError("StaticSolver.solve_multistart: the model declares no object body (set its grasp rule)");
  return multistart(q0, starts, model_);
}

Result StaticSolver::solve_multistart(const Eigen::VectorXd& q0, const std::string& object_body,
                                      const Eigen::MatrixXd& starts) const {
  const int body = model_.body_index(object_body);  // ModelError when unknown
  if (model_.grasp_indices().object >= 0) {
    if (model_.grasp_indices().object != body)
      throw std::invalid_argument("StaticSolver.solve_multistart: object '" + object_body +
                                  "' is not the grasp rule's object body '" + model_.grasp().object_body + "'");
    return multistart(q0, starts, model_);
  }
  // A model without a rule: the default rule on this object, no required groups.
  ModelSpec spec = model_.spec();
  spec.grasp = GraspRule{};
  spec.grasp.object_body = object_body;
  return multistart(q0, starts, Model(std::move(spec)));
}

Result StaticSolver::multistart(const Eigen::VectorXd& q0, const Eigen::MatrixXd& starts,
                                const Model& rule_model) const {
  const auto t0 = std::chrono::steady_clock::now();
  if (q0.size() != model_.num_coordinates())
    throw std::invalid_argument("StaticSolver.solve_multistart: expected " + std::to_string(model_.num_coordinates()) +
                                " coordinates, got " + std::to_string(q0.size()));
  if (starts.cols() != 2) throw std::invalid_argument("StaticSolver.solve_multistart: starts must be (k, 2)");
  if (!q0.allFinite() || !starts.allFinite())
    throw std::invalid_argument("StaticSolver.solve_multistart: non-finite q0 or starts");
  const int body = rule_model.grasp_indices().object;
  const int num_starts = static_cast<int>(starts.rows());

  // Assemble every start: the object's centre of mass prescribed, fixed coordinates kept.
  std::vector<StageState> states(num_starts);
  std::vector<int> alive;
  int assembly_failures = 0;
  std::mutex mutex;
  parallel_for(num_starts, options_.threads, [&](int i) {
    std::vector<Prescription> p = {Prescription::body(body, 0, starts(i, 0)), Prescription::body(body, 1, starts(i, 1))};
    for (int c : options_.fixed_coordinates)
      if (c / 3 + 1 != body || c % 3 == 2) p.push_back(Prescription::body(c / 3 + 1, c % 3, q0[c]));
    try {
      states[i].q = assemble(model_, q0, p).q;
    } catch (const std::exception&) {
      states[i].q.resize(0);
    }
  });
  for (int i = 0; i < num_starts; ++i) {
    if (states[i].q.size() == 0) ++assembly_failures;
    else alive.push_back(i);
  }
  const double energy_scale = options_.energy_scale > 0.0 ? options_.energy_scale
                                                          : reference_energy(model_, q0, options_.length_scale);

  const int final_stage = static_cast<int>(chain_.size()) - 1;
  int pruned = 0;
  for (int k = 0; k <= final_stage; ++k) {
    std::vector<int> running;
    for (int i : alive)
      if (!states[i].settled) running.push_back(i);
    parallel_for(static_cast<int>(running.size()), options_.threads, [&](int t) {
      StageState& s = states[running[t]];
      try {
        run_stage(chain_[k], k, k == final_stage, s, options_, energy_scale);
      } catch (const std::exception& e) {
        s.notes += std::string("stage failed with an exception: ") + e.what() + "; ";
      }
    });
    // A start whose object touches nothing cannot come to hold it by stiffening contacts.
    if (options_.prune_starts && k < final_stage)
      for (int i : running)
        if (!states[i].settled && states[i].last.backend_success && !object_touched(chain_[k], states[i].q, body)) {
          states[i].settled = true;
          states[i].notes += "pruned after stage " + std::to_string(k) + ": the object touches nothing; ";
          pruned += states[i].starts;
        }
    alive = merge_states(states, alive, options_.merge_tolerance);
  }

  // Verify each distinct end point at the model as given.
  std::vector<Result> finals(alive.size());
  parallel_for(static_cast<int>(alive.size()), options_.threads, [&](int t) {
    finals[t] = finish_static_result(model_, states[alive[t]], options_, energy_scale, final_stage);
  });

  Result r;
  std::map<std::string, double> totals;
  int converged_starts = 0, kept_starts = 0;
  std::vector<int> minimum_of(alive.size(), -1);
  for (const StageState& s : states)
    for (const auto& [key, value] : s.statistics) totals[key] += value;
  for (size_t t = 0; t < alive.size(); ++t) {
    if (!finals[t].success) continue;
    converged_starts += states[alive[t]].starts;
    // Starts that merged only now (e.g. pruned vs continued) are one minimum.
    int same = -1;
    for (size_t j = 0; j < r.minima.size(); ++j)
      if (same_point(r.minima[j].q, finals[t].q, options_.merge_tolerance)) same = static_cast<int>(j);
    if (same >= 0) {
      r.minima[same].starts += states[alive[t]].starts;
      minimum_of[t] = same;
      continue;
    }
    Minimum mn;
    mn.q = finals[t].q;
    mn.energy = finals[t].statistics.at("energy");
    mn.kkt_residual = finals[t].statistics.at("kkt_residual");
    mn.stability = finals[t].stability;
    mn.starts = states[alive[t]].starts;
    mn.grasp = evaluate_grasp(rule_model, kStaticTime, mn.q);
    mn.hold_force = mn.grasp.hold_force;
    mn.holds_object = mn.grasp.holds;
    minimum_of[t] = static_cast<int>(r.minima.size());
    r.minima.push_back(mn);
  }
  for (const Minimum& mn : r.minima)
    if (mn.holds_object) kept_starts += mn.starts;

  // The paper's rule among the holding minima: lowest projected gradient; stable first.
  int best = -1;
  auto better = [&](int a, int b) {
    const Minimum &A = r.minima[a], &B = r.minima[b];
    if (A.holds_object != B.holds_object) return A.holds_object;
    if (A.stability.stable != B.stability.stable) return A.stability.stable;
    return A.kkt_residual < B.kkt_residual;
  };
  for (int j = 0; j < static_cast<int>(r.minima.size()); ++j)
    if (best < 0 || better(j, best)) best = j;

  if (best >= 0) {
    size_t t = 0;
    while (minimum_of[t] != best) ++t;
    const std::vector<Minimum> minima = std::move(r.minima);
    r = finals[t];
    r.minima = minima;
    r.grasp = r.minima[best].grasp;
    if (!r.minima[best].holds_object) {
      r.status = "no_grasp";
      r.success = false;
      r.reason = "no converged point holds the object (selected point: " + r.grasp.explanation +
                 "); the lowest KKT residual is reported: " + r.reason;
    } else {
      r.reason = "grasp selected from " + std::to_string(r.minima.size()) + " distinct point(s): " + r.reason;
    }
  } else {
    r.status = "failed";
    r.success = false;
    r.q = q0;
    r.reason = "no start converged (" + std::to_string(assembly_failures) + " of " + std::to_string(num_starts) +
               " starts could not be assembled)";
    if (!finals.empty()) r.reason += "; first failure: " + finals.front().reason;
    r.stability.verdict = "not evaluated: failed";
  }
  for (const auto& [key, value] : totals) r.statistics[key] = value;
  r.statistics["starts_tried"] = num_starts;
  r.statistics["starts_assembled"] = num_starts - assembly_failures;
  r.statistics["starts_converged"] = converged_starts;
  r.statistics["starts_kept"] = kept_starts;
  r.statistics["starts_pruned"] = pruned;
  r.statistics["distinct_minima"] = static_cast<double>(r.minima.size());
  r.statistics["stages"] = static_cast<double>(chain_.size());
  r.wall_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.statistics["wall_time"] = r.wall_time;
  return r;
}

}  // namespace orthograsp
