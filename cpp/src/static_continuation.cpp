// One start through the continuation chain (K_c stages, then the model as given), and
// the verdict on where it ended, measured by our own checks.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <exception>
#include <limits>
#include <optional>
#include <thread>

#include "static/checks.hpp"
#include "static/continuation.hpp"
#include "static/parallel_for.hpp"
#include "static/tunnelling.hpp"
#include "message_text.hpp"

namespace orthograsp {

namespace {

void add(std::map<std::string, double>& stats, const std::string& key, double value) { stats[key] += value; }

bool any_contact_indented(const Model& m, const VectorXd& q) {
  const VectorXd v = VectorXd::Zero(q.size());
  for (const ContactReport& r : contact_reports(m, kStaticTime, q, v, VectorXd()))
    if (r.indentation > 0.0) return true;
  return false;
}

// The contacts' softest stiffness (the chain's stages give all contacts one).
double softest_stiffness(const Model& m) {
  double k = std::numeric_limits<double>::infinity();
  for (const ContactPair& c : m.contacts()) k = std::min(k, c.law.stiffness);
  return k;
}

Model with_contact_stiffness(const Model& m, double k) {
  ModelSpec spec = m.spec();
  for (ContactSpec& c : spec.contacts) c.law.stiffness = k;
  return Model(std::move(spec));
}

// One backend call (Newton first when asked) on `model` from s.q, recorded in s.
void solve_stage(const Model& model, int stage, bool final_stage, StageState& s, const StaticOptions& options,
                 double energy_scale, bool newton_first) {
  const auto t0 = std::chrono::steady_clock::now();
  const StaticProblem problem(model, s.q, options.fixed_coordinates, options.length_scale, energy_scale);
  BackendSettings settings;
  settings.tolerance = options.tolerance;
  if (!final_stage && options.stage_tolerance > 0.0 && options.backend == StaticBackend::Ipopt &&
      options.hessian == StaticHessian::Exact)
    settings.tolerance = std::max(options.tolerance, options.stage_tolerance);
  settings.constraint_tolerance = 1e-2 * options.constraint_tolerance / options.length_scale;
  settings.max_iterations = options.max_iterations;
  settings.max_wall_time = options.max_wall_time;
  settings.exact_hessian = options.hessian == StaticHessian::Exact;
  settings.linear_solver = options.linear_solver;
  // (Exact Hessian only: with L-BFGS the warm start multiplied the iterations by 5.)
  if (options.warm_start && settings.exact_hessian && s.last_backend_stage >= 0 && s.last.backend_success) {
    settings.warm_lambda = s.last.lambda;
    settings.warm_mu = s.last.mu;
  }
  const VectorXd x0 = problem.variables(s.q);
  BackendOutcome out;
  bool solved = false;
  if (newton_first) {
    BackendSettings tight = settings;
    tight.tolerance = options.tolerance;  // cheap to converge fully: merged points stay merged
    tight.max_iterations = std::min(settings.max_iterations, 100);
    out = solve_with_newton(problem, x0, tight);
    add(s.statistics, "newton_calls", 1);
    add(s.statistics, "newton_iterations", out.iterations);
    solved = out.backend_success && out.x.allFinite();
    if (!solved) {
      add(s.statistics, "newton_fallbacks", 1);
      s.notes += "stage " + std::to_string(stage) + ": " + out.message + ", Ipopt fallback; ";
      add(s.statistics, "evaluation_time", out.evaluation_time);
    }
  }
  if (!solved)
    out = options.backend == StaticBackend::Ipopt ? solve_with_ipopt(problem, x0, settings)
                                                  : solve_with_slsqp(problem, x0, settings);
  add(s.statistics, "backend_calls", 1);
  add(s.statistics, "iterations", out.iterations);
  add(s.statistics, "objective_evaluations", out.objective_evaluations);
  add(s.statistics, "gradient_evaluations", out.gradient_evaluations);
  add(s.statistics, "constraint_evaluations", out.constraint_evaluations);
  add(s.statistics, "jacobian_evaluations", out.jacobian_evaluations);
  add(s.statistics, "hessian_evaluations", out.hessian_evaluations);
  add(s.statistics, "evaluation_time", out.evaluation_time);

  const bool finite = out.x.allFinite() && out.x.size() == x0.size();
  if (finite && (out.backend_success || final_stage)) {
    s.q = problem.coordinates(out.x);
    s.last_backend_stage = stage;
    s.backend_lambda = out.lambda.size() == problem.num_equalities() && out.lambda.allFinite()
                           ? problem.equality_multipliers_si(out.lambda)
                           : VectorXd();
    s.settled = !final_stage && out.backend_success && !any_contact_indented(model, s.q);
  } else {
    s.notes += "stage " + std::to_string(stage) + " failed (" + out.message + ", code " + std::to_string(out.code) +
               "), continued from the previous point; ";
    add(s.statistics, "failed_stages", 1);
  }
  s.last = out;
  add(s.statistics, "backend_time", std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
}

}  // namespace

void run_stage(const std::vector<Model>& chain, int stage, StageState& s, const StaticOptions& options,
               double energy_scale, bool newton_first) {
  const bool final_stage = stage + 1 == static_cast<int>(chain.size());
  const std::string name = "stage " + std::to_string(stage);
  const Model* model = &chain[stage];
  std::optional<Model> stiffer;  // a refined stage, when this one tunnels
  VectorXd from = s.q;           // where the stage starts: s.q, or where the bodies first touched
  bool from_touch = false;
  for (double k = softest_stiffness(*model);;) {
    StageState trial = s;
    trial.q = from;
    solve_stage(*model, stage, final_stage, trial, options, energy_scale, newton_first);
    const Tunnelling t = find_tunnelling(*model, s.q, trial.q);
    if (!t.found() || (final_stage && from_touch)) {
      if (t.found()) trial.notes += name + " (the model as given): " + describe(*model, t) + " again, not refined further; ";
      s = std::move(trial);
      return;
    }
    // The point is dropped (the work is counted). The stage is solved again from where the
    // bodies first touched on the way (a start there sees the contact's stiffness), a decade
    // stiffer; one that would reach the next stage's stiffness is left to the next stage.
    s.statistics = trial.statistics;
    add(s.statistics, "tunnelling_refinements", 1);
    s.notes += name + (final_stage ? " (the model as given)" : " at K_c " + significant(k)) + ": " + describe(*model, t);
    from = first_touch(*model, s.q, trial.q, t.contact, options.fixed_coordinates);
    from_touch = true;
    if (!final_stage) {
      k *= kTunnellingStiffening;
      if (k >= softest_stiffness(chain[stage + 1])) {
        s.notes += ", left to the next stage; ";
        return;
      }
      stiffer.emplace(with_contact_stiffness(*model, k));
      model = &*stiffer;
    }
    s.notes += ", solved again " + (final_stage ? std::string() : "at K_c " + significant(k) + " ") +
               "from where the bodies first touch; ";
  }
}

StaticResult finish_static_result(const Model& model, const StageState& s, const StaticOptions& options,
                            double energy_scale, int final_stage) {
  StaticResult r;
  r.q = s.q;
  r.v = VectorXd::Zero(s.q.size());
  r.statistics = s.statistics;
  const StaticProblem problem(model, s.q, options.fixed_coordinates, options.length_scale, energy_scale);
  const EquilibriumCheck check = check_equilibrium(problem, s.q, options);
  const bool ran_final = s.last_backend_stage == final_stage;
  // Settled earlier (no contact indented): the stiffness stages cannot change the point,
  // so the last successful backend call counts for the final model too.
  const bool backend_ok = (ran_final || s.settled) && s.last.backend_success;
  const bool feasible = check.constraint_residual <= options.constraint_tolerance &&
                        check.inequality_violation <= options.constraint_tolerance;
  const std::string backend = (options.backend == StaticBackend::Ipopt ? "Ipopt " : "SLSQP ") + s.last.message +
                              " (code " + std::to_string(s.last.code) + ")";
  const std::string measured = "|Phi|inf " + significant(check.constraint_residual) + " m, inequality violation " +
                               significant(check.inequality_violation) + ", KKT residual " + significant(check.kkt_residual) +
                               (check.multiplier_sign_violation > 0 ? ", wrong-sign multiplier " +
                                                                          significant(check.multiplier_sign_violation)
                                                                    : std::string());
  if (check.ok(options)) {
    r.status = SolveStatus::Converged;
    r.success = true;
    r.reason = "equilibrium verified: " + measured + "; backend: " + backend;
    if (!backend_ok) r.reason += " (accepted on our own checks)";
  } else if (!feasible && s.last.message == "Infeasible_Problem_Detected") {
    r.status = SolveStatus::Infeasible;
    r.reason = "backend reports an infeasible problem: " + backend + "; " + measured;
  } else if (feasible) {
    r.status = SolveStatus::NotConverged;
    r.reason = "feasible but not stationary: " + measured + "; backend: " + backend;
  } else {
    r.status = SolveStatus::Failed;
    r.reason = "constraints not met: " + measured + "; backend: " + backend;
  }
  if (!s.notes.empty()) r.reason += "; " + s.notes;

  // Multipliers: the backend's (Ipopt) when it solved the final model, else Eq 17's
  // least-squares fit; both follow Phi_q^T lambda = -grad V.
  const bool backend_multipliers = ran_final && s.backend_lambda.size() == model.num_constraints();
  r.lambda = backend_multipliers ? s.backend_lambda : check.lambda;
  r.contacts = contact_reports(model, kStaticTime, s.q, r.v, VectorXd());
  r.reactions = joint_reactions(model, s.q, r.lambda);
  if (r.success)
    r.stability = evaluate_stability(problem, s.q, check, options);
  else
    r.stability.not_evaluated_because = to_string(r.status);

  auto& st = r.statistics;
  st["energy"] = potential_energy(model, kStaticTime, s.q);
  st["energy_scale"] = energy_scale;
  st["constraint_residual"] = check.constraint_residual;
  st["inequality_violation"] = check.inequality_violation;
  st["kkt_residual"] = check.kkt_residual;
  st["active_inequalities"] = static_cast<double>(check.active.size());
  st["backend_code"] = s.last.code;
  st["multipliers_from_backend"] = backend_multipliers ? 1.0 : 0.0;
  if (backend_multipliers && check.lambda.size() > 0) {
    // How far the backend's multipliers are from the least-squares (Eq 17) ones.
    const double scale = std::max(1.0, check.lambda.cwiseAbs().maxCoeff());
    st["multiplier_difference"] = (s.backend_lambda - check.lambda).cwiseAbs().maxCoeff() / scale;
  }
  st["min_eigenvalue"] = r.stability.min_eigenvalue;
  return r;
}

void parallel_for(int count, int threads, const std::function<void(int)>& fn) {
  const int workers = std::max(1, std::min(threads, count));
  if (workers == 1) {
    for (int i = 0; i < count; ++i) fn(i);
    return;
  }
  // An exception must not leave a worker thread (that would terminate the process): each
  // item's is kept, the remaining items are skipped, and the lowest item's is rethrown here.
  std::vector<std::exception_ptr> failed(count);
  std::atomic<bool> stop{false};
  std::atomic<int> next{0};
  auto work = [&]() {
    for (int i = next++; i < count && !stop; i = next++) {
      try {
        fn(i);
      } catch (...) {
        failed[i] = std::current_exception();
        stop = true;
      }
    }
  };
  std::vector<std::thread> pool;
  for (int w = 1; w < workers; ++w) pool.emplace_back(work);
  work();
  for (auto& t : pool) t.join();
  for (const std::exception_ptr& e : failed)
    if (e) std::rethrow_exception(e);
}

}  // namespace orthograsp
