// Warm solves in a sweep: continuation in the design parameters from a neighbouring
// design's solution, with the full multistart as the fallback when the grasp changes
// character (see StaticSolver::solve_warm).
#include <algorithm>
#include <chrono>
#include <stdexcept>

#include "orthograsp/assembly.hpp"
#include "static/checks.hpp"
#include "static/continuation.hpp"
#include "orthograsp/static_solver.hpp"

namespace orthograsp {

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

StaticResult StaticSolver::solve_warm(const StaticResult& previous, const Eigen::VectorXd& q_hint, const Eigen::VectorXd& q0,
                                const Eigen::MatrixXd& starts) const {
  const auto t0 = std::chrono::steady_clock::now();
  const int n = model_.num_coordinates();
  if (model_.grasp_indices().object < 0)
    throw ModelError("StaticSolver.solve_warm: the model declares no object body (set its grasp rule)");
  if (q_hint.size() != 0 && q_hint.size() != n)
    throw std::invalid_argument("StaticSolver.solve_warm: q_hint has " + std::to_string(q_hint.size()) +
                                " entries, the model has " + std::to_string(n) + " coordinates");
  if (q_hint.size() != 0 && !q_hint.allFinite()) throw std::invalid_argument("StaticSolver.solve_warm: q_hint is not finite");

  // The fallback's inputs: given, else the previous multistart's (its q0 assembled here).
  VectorXd fallback_q0 = q0;
  Eigen::MatrixXd fallback_starts = starts;
  if (fallback_q0.size() == 0 && previous.multistart_q0.size() == n) {
    try {
      fallback_q0 = assemble(model_, previous.multistart_q0, {}).q;
    } catch (const std::exception&) {
      fallback_q0.resize(0);
    }
  }
  if (fallback_starts.size() == 0) fallback_starts = previous.multistart_starts;
  const bool can_fall_back = fallback_q0.size() == n && fallback_starts.rows() > 0 && (fallback_starts.cols() == 2 || fallback_starts.cols() == 3);
  auto fall_back = [&](const std::string& why, const std::map<std::string, double>& spent) {
    if (!can_fall_back)
      throw std::invalid_argument("StaticSolver.solve_warm: " + why +
                                  ", and no q0 / starts for the full multistart (pass them, or a previous result "
                                  "from solve_multistart)");
    StaticResult r = solve_multistart(fallback_q0, fallback_starts);
    for (const auto& [key, value] : spent) r.statistics["warm_" + key] = value;
    r.warm_start = WarmStartOutcome::FellBack;
    r.reason = "warm start not kept (" + why + "); full multistart: " + r.reason;
    r.wall_time = seconds_since(t0);
    r.statistics["wall_time"] = r.wall_time;
    return r;
  };

  const VectorXd& from = q_hint.size() ? q_hint : previous.q;
  if (from.size() != n || !from.allFinite()) return fall_back("no usable previous solution", {});
  StageState s;
  std::vector<Prescription> keep;
  for (int c : options_.fixed_coordinates) keep.push_back(Prescription::body(c / 3 + 1, c % 3, from[c]));
  try {
    s.q = assemble(model_, from, keep).q;
  } catch (const std::exception& e) {
    return fall_back(std::string("the previous point does not assemble on this design: ") + e.what(), {});
  }
  const double energy_scale =
      options_.energy_scale > 0.0 ? options_.energy_scale : reference_energy(model_, s.q, options_.length_scale);
  const int final_stage = static_cast<int>(chain_.size()) - 1;

  // The model as given first; through the stiffness stages only when that fails.
  StageState direct = s;
  run_stage(chain_, final_stage, direct, options_, energy_scale, true);
  StaticResult r = finish_static_result(model_, direct, options_, energy_scale, final_stage);
  if (!r.success) {
    std::map<std::string, double> spent = direct.statistics;
    for (int k = 0; k <= final_stage; ++k) {
      if (s.settled) break;
      run_stage(chain_, k, s, options_, energy_scale, true);
    }
    for (const auto& [key, value] : spent) s.statistics[key] += value;
    r = finish_static_result(model_, s, options_, energy_scale, final_stage);
  }
  r.grasp = evaluate_grasp(model_, kStaticTime, r.q);
  std::string why;
  if (!r.success) why = std::string("not converged: ") + to_string(r.status);
  else if (!r.grasp.holds) why = "does not hold: " + r.grasp.explanation;
  else if (!r.stability.stable) why = "not stable: " + r.stability.text();
  else if (previous.grasp.touching != r.grasp.touching) why = "the touching contacts changed";
  if (!why.empty()) return fall_back(why, r.statistics);

  Minimum mn;
  mn.q = r.q;
  mn.energy = r.statistics.at("energy");
  mn.kkt_residual = r.statistics.at("kkt_residual");
  mn.stability = r.stability;
  mn.starts = 1;
  mn.grasp = r.grasp;
  r.minima = {mn};
  r.warm_start = WarmStartOutcome::Continued;
  r.reason = "continued from the previous design's solution: " + r.reason;
  r.multistart_q0 = fallback_q0;
  r.multistart_starts = fallback_starts;
  r.statistics["stages"] = static_cast<double>(chain_.size());
  r.wall_time = seconds_since(t0);
  r.statistics["wall_time"] = r.wall_time;
  return r;
}

}  // namespace orthograsp
