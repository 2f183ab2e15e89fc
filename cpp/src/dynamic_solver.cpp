// DynamicSolver: the IDA driver. A run integrates step by step (IDA_ONE_STEP); its parts
// live in their own internal files and are tested alone:
//  - dynamic/events:   root functions, onsets / separations / stops, switching schedule;
//  - dynamic/retries:  re-initialisation after IDA failures, the order cap and its lifting;
//  - dynamic/settle:   the equilibrium test of solve();
//  - dynamic/history:  the bounded time history;
//  - dynamic/sundials: RAII for the SUNDIALS objects.
//  - dynamic/integrator: the IDA callbacks, the integrator set-up and restarts.
// This file holds the argument checks and the loop.
#include "orthograsp/dynamic_solver.hpp"

#include <ida/ida.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunlinsol/sunlinsol_klu.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunmatrix/sunmatrix_sparse.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>

#include "dynamic/events.hpp"
#include "dynamic/history.hpp"
#include "dynamic/integrator.hpp"
#include "dynamic/retries.hpp"
#include "dynamic/settle.hpp"
#include "dynamic/sundials.hpp"
#include "dynamic/text.hpp"
#include "orthograsp/assembly.hpp"

namespace orthograsp {

namespace {

using dynamic::check_flag;
using dynamic::fmt;
using dynamic::MapVec;

using dynamic::Counters;
using dynamic::Integrator;
using dynamic::RunState;


// The arguments of a run checked before anything is set up.
void check_run_arguments(const Model& model, const DynamicOptions& opt, const VecRef& q0_in, const VecRef& v0_in,
                         double t_end) {
  const int n = model.num_coordinates();
  if (n == 0)
    throw std::invalid_argument("DynamicSolver: model '" + model.name() +
                                "' has no moving body (0 coordinates): there is nothing to integrate");
  if (q0_in.size() != n)
    throw std::invalid_argument("DynamicSolver: q0 has " + std::to_string(q0_in.size()) + " entries, the model has " +
                                std::to_string(n) + " coordinates");
  if (v0_in.size() != 0 && v0_in.size() != n)
    throw std::invalid_argument("DynamicSolver: v0 has " + std::to_string(v0_in.size()) + " entries, expected " +
                                std::to_string(n) + " (or none for rest)");
  // The history grid index is a long: refuse an interval that asks for absurdly many
  // samples (below that, the history is decimated to max_history_samples).
  if (opt.record_history && opt.history_interval > 0.0 && (t_end - opt.start_time) / opt.history_interval > 1e12)
    throw std::invalid_argument("DynamicOptions: history_interval = " + fmt(opt.history_interval) +
                                " s asks for more than 1e12 samples over the run (at most max_history_samples = " +
                                std::to_string(opt.max_history_samples) + " are kept)");
}

// One run from a consistent initial state: IDA stepped one step at a time, each returned
// state checked, recorded and tested, until the run ends; then its result.
class IntegrationRun {
 public:
  IntegrationRun(const Model& model, const DynamicOptions& opt, RunState& state, dynamic::SwitchSchedule& schedule,
                 const ConsistentState& cs, double t_end, bool settle, double settle_from, DynamicResult& result)
      : model_(model),
        opt_(opt),
        state_(state),
        schedule_(schedule),
        result_(result),
        n_(model.num_coordinates()),
        m_(model.num_constraints()),
        t0_(opt.start_time),
        t_end_(t_end),
        settle_(settle),
        ida_(state, opt, t0_, cs, schedule.next_stop()),
        mem_(ida_.mem),
        retry_(opt),
        settler_(opt, mass_diagonal(model), settle_from),
        history_(opt, mass_diagonal(model)),
        nc_(state.events.num_contacts()),
        t_(t0_),
        next_sample_(t0_ + opt.history_interval),
        q_good_(cs.q),
        v_good_(cs.v),
        t_good_(t0_),
        roots_found_(std::max(state.events.num_roots(), 1)) {
    history_.add(0, t0_, cs.q, cs.v);
  }

  // Steps until the run ends (settled, t_end, a budget, a failure that cannot be retried).
  void integrate(const std::chrono::steady_clock::time_point& wall_start) {
    while (true) {
      const double active_stop = set_stop(ida_.yy.map().data(), ida_.yy.map().data() + n_);
      realtype tret = t_;
      const int flag = IDASolve(mem_, schedule_.next_stop(), &tret, ida_.yy.v, ida_.yp.v, IDA_ONE_STEP);
      MapVec y = ida_.yy.map(), ydot = ida_.yp.map();
      const bool finite = y.allFinite() && ydot.allFinite();

      if (flag < 0 || !finite) {
        if (restart_after_failure(flag)) continue;
        break;
      }

      const double t_prev = t_;
      t_ = tret;
      const VectorXd q = y.segment(0, n_), v = y.segment(n_, n_);
      accept_step(q, v);
      track_closure(q, v);
      record_history(flag, t_prev, q, v);
      const bool need_restart = handle_root_or_stop(flag, active_stop, q, v);

      // Settling, at every returned state after the last switch.
      if (settle_ && !end_status_ && settler_.update(t_, v, ydot.segment(n_, n_))) {
        end_status_ = SolveStatus::Settled;
        end_reason_ = settler_.reason(t_);
      }
      if (end_status_) break;
      if (budget_exhausted(wall_start)) break;
      if (need_restart && !restart_after_event(q, v)) break;
    }
    ida_.counters.add(mem_);
  }

  // The final state, its multipliers, contacts and reactions, the history and the counts.
  void write_result() {
    DynamicResult& result = result_;
    const MapVec y = ida_.yy.map();
    const double t = t_;
    result.status = end_status_.value_or(SolveStatus::Failed);
    result.success = result.status == SolveStatus::Settled || result.status == SolveStatus::Completed;
    result.reason = end_reason_;
    result.time = t;
    result.q = y.segment(0, n_);
    result.v = y.segment(n_, n_);
    result.lambda = y.segment(2 * n_, m_);
    // The reported multipliers are those of the final (q, v) itself (Eq 12 solved for
    // lambda), not IDA's algebraic iterate, whose tolerance is loose (atol_algebraic).
    if (result.success) {
      try {
        result.lambda = consistent_state(model_, t, result.q, result.v, state_.onset, false).lambda;
      } catch (const std::exception&) {
      }
    }
    result.contacts = contact_reports(model_, t, result.q, result.v, state_.onset);
    result.reactions = joint_reactions(model_, result.q, result.lambda);
    history_.add(-1, t, result.q, result.v);
    if (history_.enabled()) result.history = history_.take(n_);
    result.degradation = retry_.degradation(t, max_order_used_);
    write_statistics(result);
  }

 private:
  // The stop time of the next step: the next switching time or t_end, or earlier as a
  // guard against tunnelling (EventTracker::contact_step_limit). IDASetMaxStep would only
  // act a step late (IDA picks the next step size when it completes one); a stop time acts
  // at once. Reaching a guard is an ordinary step: no restart.
  double set_stop(const double* q, const double* v) {
    double stop = schedule_.next_stop();
    if (nc_ > 0) {
      realtype tn = t_;
      IDAGetCurrentTime(mem_, &tn);
      const double limit = state_.events.contact_step_limit(q, v);
      if (tn + limit < stop) stop = tn + limit;
    }
    check_flag(IDASetStopTime(mem_, stop), "IDASetStopTime");
    return stop;
  }

  // Failure: re-initialise from the last good state (dynamic/retries.hpp). True when IDA
  // was restarted; false when the run ends here (at the last good state).
  bool restart_after_failure(int flag) {
    double hlast = 0.0;
    IDAGetLastStep(mem_, &hlast);
    const std::string cause = flag < 0 ? dynamic::ida_flag_name(flag) : std::string("non-finite state");
    std::string what = cause;
    if (!state_.callback_error.empty()) what += " (" + state_.callback_error + ")";
    else if (flag < 0 && !state_.ida_message.empty()) what += " (" + state_.ida_message + ")";
    if (retry_.can_retry(!state_.callback_error.empty())) {
      const auto plan = retry_.retry(t_good_, hlast, cause);
      state_.ida_message.clear();
      ida_.set_algebraic_tolerance(plan.algebraic_tolerance);
      try {
        ida_.restart(t_good_, q_good_, v_good_, plan.initial_step, plan.max_order, schedule_.next_stop());
        t_ = t_good_;
        return true;
      } catch (const std::exception& e) {
        what += "; re-initialisation failed: " + std::string(e.what());
      }
    }
    end_status_ = SolveStatus::Failed;
    end_reason_ = retry_.failure_reason(what, t_good_, hlast);
    t_ = t_good_;
    try {
      ida_.load(consistent_state(model_, t_good_, q_good_, v_good_, state_.onset, false));
    } catch (const std::exception&) {
      ida_.yy.map().setZero();
      ida_.yy.map().segment(0, n_) = q_good_;
      ida_.yy.map().segment(n_, n_) = v_good_;
    }
    return false;
  }

  // A returned state is the last good one; a success lifts the order cap of a retry.
  void accept_step(const VectorXd& q, const VectorXd& v) {
    q_good_ = q;
    v_good_ = v;
    t_good_ = t_;
    int order = 0;
    if (IDAGetLastOrder(mem_, &order) == IDA_SUCCESS) max_order_used_ = std::max(max_order_used_, order);
    if (retry_.step_succeeded()) {
      check_flag(IDASetMaxOrd(mem_, opt_.max_order), "IDASetMaxOrd");
      retry_.cap_lifted(t_, false);
    }
  }

  // Closure diagnostics at every returned state.
  void track_closure(const VectorXd& q, const VectorXd& v) {
    if (m_ > 0) {
      max_phi_ = std::max(max_phi_, constraint_residual(model_, q, t_).cwiseAbs().maxCoeff());
      VectorXd phiv = constraint_jacobian(model_, q) * v;
      if (!model_.drives().empty()) phiv += constraint_time_derivative(model_, t_);
      max_phiv_ = std::max(max_phiv_, phiv.cwiseAbs().maxCoeff());
    }
  }

  // History: on the sample grid (interpolated by IDA) or every history_every-th step.
  void record_history(int flag, double t_prev, const VectorXd& q, const VectorXd& v) {
    if (!history_.enabled()) return;
    if (opt_.history_interval > 0.0) {
      while (next_sample_ <= t_ && next_sample_ > t_prev) {
        if (IDAGetDky(mem_, next_sample_, 0, ida_.work.v) == IDA_SUCCESS) {
          const MapVec w = ida_.work.map();
          history_.add(sample_index_, next_sample_, w.segment(0, n_), w.segment(n_, n_));
        }
        sample_index_ = history_.next_index(sample_index_);
        next_sample_ = t0_ + opt_.history_interval * static_cast<double>(sample_index_);
      }
    } else if (flag == IDA_SUCCESS) {
      long nst = 0;
      IDAGetNumSteps(mem_, &nst);
      const long step = static_cast<long>(ida_.counters.steps) + nst;
      if (step % opt_.history_every == 0) history_.add(step / opt_.history_every, t_, q, v);
    }
  }

  // A root (a contact or stop event) or a switching time reached; t_end ends the run.
  // True when IDA must restart.
  bool handle_root_or_stop(int flag, double active_stop, const VectorXd& q, const VectorXd& v) {
    bool need_restart = false;
    if (flag == IDA_ROOT_RETURN) {
      IDAGetRootInfo(mem_, roots_found_.data());
      need_restart = state_.events.apply_roots(t_, q, v, roots_found_, state_.onset, result_.events);
    } else if (flag == IDA_TSTOP_RETURN && active_stop == schedule_.next_stop()) {
      if (schedule_.at_end()) {
        end_status_ = settle_ ? SolveStatus::NotSettled : SolveStatus::Completed;
        end_reason_ = settle_ ? "time limit t_end = " + fmt(t_end_) + " s reached before the settle criteria held for " +
                                    fmt(opt_.settle_window) + " s"
                              : "reached t_end = " + fmt(t_end_) + " s";
      } else {
        state_.events.add_releases(schedule_.next_stop(), result_.events);
        schedule_.advance();
        need_restart = true;
      }
    }
    return need_restart;
  }

  // The step, event and wall-time budgets; true (and the run ends) when one is spent.
  bool budget_exhausted(const std::chrono::steady_clock::time_point& wall_start) {
    const double t = t_;
    long nst = 0;
    IDAGetNumSteps(mem_, &nst);
    if (ida_.counters.steps + nst >= opt_.max_steps) {
      end_status_ = SolveStatus::Failed;
      end_reason_ = "step budget max_steps = " + std::to_string(opt_.max_steps) + " exhausted at t = " + fmt(t) + " s";
      return true;
    }
    if (state_.events.root_events() >= opt_.max_events) {
      end_status_ = SolveStatus::Failed;
      end_reason_ = "event budget max_events = " + std::to_string(opt_.max_events) + " exhausted at t = " + fmt(t) +
                    " s (chattering contact or stop?)";
      return true;
    }
    if (std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count() > opt_.max_wall_time) {
      end_status_ = SolveStatus::Failed;
      end_reason_ = "wall-time limit max_wall_time = " + fmt(opt_.max_wall_time) + " s reached at t = " + fmt(t) + " s";
      return true;
    }
    return false;
  }

  // After an event or a switching time; false (and the run ends) when the restart fails.
  bool restart_after_event(const VectorXd& q, const VectorXd& v) {
    try {
      ida_.restart(t_, q, v, 0.0, opt_.max_order, schedule_.next_stop());  // a restart also restores the order
      retry_.cap_lifted(t_, true);
      return true;
    } catch (const std::exception& e) {
      end_status_ = SolveStatus::Failed;
      end_reason_ = "restart at t = " + fmt(t_) + " s failed: " + e.what();
      return false;
    }
  }

  void write_statistics(DynamicResult& result) const {
    auto& st = result.statistics;
    const Counters& counters = ida_.counters;
    st["steps"] = counters.steps;
    st["residual_evaluations"] = counters.residual_evaluations;
    st["jacobian_evaluations"] = counters.jacobian_evaluations;
    st["nonlinear_iterations"] = counters.nonlinear_iterations;
    st["nonlinear_convergence_failures"] = counters.nonlinear_convergence_failures;
    st["error_test_failures"] = counters.error_test_failures;
    st["linear_solver_setups"] = counters.linear_solver_setups;
    st["root_events"] = state_.events.root_events();
    st["ignored_roots"] = state_.events.ignored_roots();
    st["restarts"] = ida_.restarts;
    st["retries"] = retry_.retries_used();
    st["max_constraint_residual"] = max_phi_;
    st["max_velocity_constraint_residual"] = max_phiv_;
    st["settle_time"] =
        result.status == SolveStatus::Settled ? settler_.settle_start() : std::numeric_limits<double>::quiet_NaN();
    st["kinetic_energy"] = kinetic_energy(model_, result.v);
  }

  const Model& model_;
  const DynamicOptions& opt_;
  RunState& state_;
  dynamic::SwitchSchedule& schedule_;
  DynamicResult& result_;
  const int n_, m_;
  const double t0_, t_end_;
  const bool settle_;
  Integrator ida_;
  void* mem_;
  dynamic::RetryPolicy retry_;
  dynamic::SettleMonitor settler_;
  dynamic::HistoryRecorder history_;
  const int nc_;
  double max_phi_ = 0.0, max_phiv_ = 0.0;
  int max_order_used_ = 0;
  double t_;
  long sample_index_ = 1;
  double next_sample_;
  VectorXd q_good_, v_good_;
  double t_good_;
  std::vector<int> roots_found_;
  std::optional<SolveStatus> end_status_;  // set when the run ends
  std::string end_reason_;
};

}  // namespace

DynamicSolver::DynamicSolver(Model model, DynamicOptions options) : model_(std::move(model)), options_(std::move(options)) {
  options_.validate();
}

DynamicResult DynamicSolver::solve(const VecRef& q0, const VecRef& v0) const {
  DynamicResult r = run(q0, v0, options_.t_end, true);
  if (r.q.size() == model_.num_coordinates() && r.q.allFinite())  // the forces of the final state, at its v
    r.grasp = r.v.size() == r.q.size() && r.v.allFinite() ? evaluate_grasp(model_, r.time, r.q, r.v)
                                                          : evaluate_grasp(model_, r.time, r.q);
  return r;
}

DynamicResult DynamicSolver::simulate(const VecRef& q0, const VecRef& v0, double t_end) const {
  if (!(std::isfinite(t_end) && t_end > options_.start_time))
    throw std::invalid_argument("simulate: t_end must be finite and > start_time");
  DynamicResult r = run(q0, v0, t_end, false);
  if (r.q.size() == model_.num_coordinates() && r.q.allFinite())  // the forces of the final state, at its v
    r.grasp = r.v.size() == r.q.size() && r.v.allFinite() ? evaluate_grasp(model_, r.time, r.q, r.v)
                                                          : evaluate_grasp(model_, r.time, r.q);
  return r;
}

DynamicResult DynamicSolver::run(const VecRef& q0_in, const VecRef& v0_in, double t_end, bool settle) const {
  const auto wall_start = std::chrono::steady_clock::now();
  const Model& model = model_;
  const DynamicOptions& opt = options_;
  const int n = model.num_coordinates();
  check_run_arguments(model, opt, q0_in, v0_in, t_end);
  const VectorXd q0 = q0_in;
  const VectorXd v0 = v0_in.size() == 0 ? VectorXd::Zero(n) : VectorXd(v0_in);
  if (!q0.allFinite() || !v0.allFinite()) throw std::invalid_argument("DynamicSolver: q0 or v0 contains NaN or infinity");

  DynamicResult result;
  const double t0 = opt.start_time;
  // Switching times inside the run are stops; settling is tested after the last one.
  dynamic::SwitchSchedule schedule(model, t0, t_end);
  const double settle_from = std::max({t0, opt.settle_earliest, schedule.last_switch()});

  RunState state(model);
  ConsistentState cs;
  try {
    cs = consistent_state(model, t0, q0, v0, state.onset);
  } catch (const std::exception& e) {
    result.status = SolveStatus::Failed;
    result.reason = std::string("no consistent initial state: ") + e.what();
    result.time = t0;
    result.q = q0;
    result.v = v0;
    result.wall_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
    return result;
  }
  state.events.start(cs.q);

  IntegrationRun integration(model, opt, state, schedule, cs, t_end, settle, settle_from, result);
  integration.integrate(wall_start);
  integration.write_result();
  result.wall_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  return result;
}

}  // namespace orthograsp
