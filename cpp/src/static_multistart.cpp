// Multistart over initial positions of one body (the object).
// Exhaustive: all starts advance through the continuation stages in lockstep, so that
// starts that reached the same point are merged after every stage (the rest of their path
// is identical) and starts whose object touches nothing stop early; each stage's starts run
// on a thread pool.
// Fast: the starts run one by one, nearest the placement first, each through its own
// chain, until one ends in a stable grasp; extra threads only run the next starts ahead.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <atomic>
#include <exception>
#include <functional>
#include <map>
#include <mutex>
#include <thread>

#include "orthograsp/assembly.hpp"
#include "static/checks.hpp"
#include "static/continuation.hpp"
#include "static/parallel_for.hpp"
#include "orthograsp/static_solver.hpp"

namespace orthograsp {

namespace {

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

// One multistart: the starts' states through the continuation stages, the distinct end
// states verified at the model as given, and what is counted of them.
class MultistartRun {
 public:
  MultistartRun(const Model& model, const std::vector<Model>& chain, const StaticOptions& options, const VectorXd& q0,
                const MatrixXd& starts, bool fast, std::chrono::steady_clock::time_point t0)
      : model_(model),
        chain_(chain),
        options_(options),
        q0_(q0),
        starts_(starts),
        fast_(fast),
        t0_(t0),
        body_(model.grasp_indices().object),
        num_starts_(static_cast<int>(starts.rows())),
        final_stage_(static_cast<int>(chain.size()) - 1),
        states_(num_starts_),
        assembled_(num_starts_, 0),
        pruned_of_(num_starts_, 0),
        counted_(num_starts_, 0) {
    energy_scale_ = options_.energy_scale > 0.0 ? options_.energy_scale
                                                : reference_energy(model_, q0_, options_.length_scale);
  }

  // Exhaustive: every start through every stage.
  void run_exhaustive() {
    parallel_for(num_starts_, options_.threads, [&](int i) { assemble_start(i); });
    std::vector<int> all(num_starts_);
    for (int i = 0; i < num_starts_; ++i) all[i] = i;
    const std::vector<int> alive = run_chain(all, options_.threads, nullptr);
    collect(alive, finish_all(alive, options_.threads));
    starts_run_ = num_starts_;
    std::fill(counted_.begin(), counted_.end(), 1);
  }

  // Fast: starts in order of distance from the object's position in q0 (the concept's
  // placement), each through its own chain, until one ends at a stable point that holds
  // the object. Later starts are not run (starts_skipped).
  void run_fast() {
    const std::vector<int> order = order_by_distance_from_placement();
    // With threads > 1 the next starts run ahead, speculatively: the first start in order
    // that holds stably decides, a later start still running stops at its next stage, and
    // the later starts' results are dropped. So the answer (and every statistic but the
    // time) is the one-thread answer; only the wall time changes.
    std::vector<std::vector<int>> ends(num_starts_);
    std::vector<std::vector<StaticResult>> verified(num_starts_);
    std::vector<char> ran(num_starts_, 0);
    std::atomic<int> decided{num_starts_};  // position in `order` of the first stable grasp found
    std::atomic<int> next{0};
    auto run_position = [&](int pos) {
      const int i = order[pos];
      assemble_start(i);
      ran[pos] = 1;
      ends[pos] = run_chain(std::vector<int>{i}, 1, [&] { return decided.load() < pos; });
      if (decided.load() < pos) {
        ran[pos] = 2;  // cancelled or overtaken: dropped
        return;
      }
      verified[pos] = finish_all(ends[pos], 1);
      bool holds = false;
      for (const StaticResult& f : verified[pos]) holds = holds || holds_stably(f);
      if (holds)
        for (int seen = decided.load(); pos < seen && !decided.compare_exchange_weak(seen, pos);) {
        }
    };
    // An exception from a start (an EvaluationError at some state) must not leave a worker
    // thread; it is kept, and rethrown below if the one-thread run would have reached it.
    std::vector<std::exception_ptr> failed(num_starts_);
    auto worker = [&]() {
      for (int pos = next++; pos < num_starts_ && pos < decided && !out_of_time_; pos = next++) {
        try {
          run_position(pos);
        } catch (...) {
          failed[pos] = std::current_exception();
          for (int seen = decided.load(); pos < seen && !decided.compare_exchange_weak(seen, pos);) {
          }
        }
      }
    };
    // The nearest start usually decides: it runs alone; the others run ahead only after it.
    if (num_starts_ > 0) run_position(next++);
    const int workers = std::max(1, std::min(options_.threads, num_starts_ - 1));
    std::vector<std::thread> pool;
    if (decided == num_starts_ && !out_of_time_)
      for (int w = 1; w < workers; ++w) pool.emplace_back(worker);
    worker();
    for (auto& t : pool) t.join();
    // In order, up to the deciding start; starts after it ran only speculatively.
    const int last = std::min(decided.load(), num_starts_ - 1);
    for (int pos = 0; pos <= last; ++pos)
      if (failed[pos]) std::rethrow_exception(failed[pos]);
    for (int pos = 0; pos < num_starts_; ++pos) {
      if (!ran[pos]) continue;
      if (pos > last || ran[pos] == 2) {
        ++starts_discarded_;
        continue;
      }
      collect(ends[pos], std::move(verified[pos]));
      counted_[order[pos]] = 1;
      ++starts_run_;
    }
  }

  // The paper's rule among the distinct minima: holding first, then stable, then the
  // lowest projected gradient. The result is the first end state at that minimum, or a
  // failure saying why there is none.
  StaticResult select_grasp() const {
    int best = -1;
    auto better = [&](int a, int b) {
      const Minimum &A = minima_[a], &B = minima_[b];
      if (A.grasp.holds != B.grasp.holds) return A.grasp.holds;
      if (A.stability.stable != B.stability.stable) return A.stability.stable;
      return A.kkt_residual < B.kkt_residual;
    };
    for (int j = 0; j < static_cast<int>(minima_.size()); ++j)
      if (best < 0 || better(j, best)) best = j;

    StaticResult r;
    if (best >= 0) {
      size_t t = 0;
      while (minimum_of_[t] != best) ++t;  // the first end state at the selected minimum
      r = finals_[t];
      r.minima = minima_;
      r.grasp = r.minima[best].grasp;
      if (!r.minima[best].grasp.holds) {
        r.status = SolveStatus::NoGrasp;
        r.success = false;
        r.reason = "no converged point holds the object (selected point: " + r.grasp.explanation +
                   "); the lowest KKT residual is reported: " + r.reason;
      } else {
        r.reason = "grasp selected from " + std::to_string(r.minima.size()) + " distinct point(s): " + r.reason;
      }
    } else {
      r.minima = minima_;
      r.status = SolveStatus::Failed;
      r.success = false;
      r.q = q0_;
      r.reason = "no start converged (" + std::to_string(assembly_failures()) + " of " + std::to_string(num_starts_) +
                 " starts could not be assembled)";
      if (!finals_.empty()) r.reason += "; first failure: " + finals_.front().reason;
      r.stability.not_evaluated_because = "failed";
    }
    return r;
  }

  // What stopped the run short: the fast mode's first stable grasp, the wall-time limit.
  void explain_limits(StaticResult& r) const {
    if (fast_ && starts_run_ < num_starts_)
      r.reason += "; fast multistart: " + std::to_string(starts_run_) + " of " + std::to_string(num_starts_) +
                  " starts run (nearest the placement first), stopped at the first stable grasp";
    if (out_of_time_) {
      r.status = SolveStatus::TimeLimit;
      r.success = false;
      r.reason = "StaticOptions.max_total_wall_time (" + std::to_string(options_.max_total_wall_time) +
                 " s) reached before every start finished its stages; partial result: " + r.reason;
    }
  }

  // The counted starts' stage statistics summed, and the multistart's own counts.
  void add_statistics(StaticResult& r, const std::map<std::string, double>& totals) const {
    int kept_starts = 0;
    for (const Minimum& mn : minima_)
      if (mn.grasp.holds) kept_starts += mn.starts;
    for (const auto& [key, value] : totals) r.statistics[key] = value;
    r.statistics["starts_tried"] = starts_run_;
    r.statistics["starts_given"] = num_starts_;
    r.statistics["starts_skipped"] = num_starts_ - starts_run_;
    r.statistics["starts_speculative"] = starts_discarded_;  // run ahead on another thread, then dropped
    r.statistics["starts_assembled"] = starts_run_ - assembly_failures();
    r.statistics["fast"] = fast_ ? 1.0 : 0.0;
    r.statistics["starts_converged"] = converged_starts_;
    r.statistics["starts_kept"] = kept_starts;
    r.statistics["starts_pruned"] = pruned();
    r.statistics["distinct_minima"] = static_cast<double>(minima_.size());
    r.statistics["stages"] = static_cast<double>(chain_.size());
  }

  std::map<std::string, double> stage_totals() const {
    std::map<std::string, double> totals;
    for (int i = 0; i < num_starts_; ++i)
      if (counted_[i])
        for (const auto& [key, value] : states_[i].statistics) totals[key] += value;
    return totals;
  }

 private:
  double elapsed() const { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count(); }

  // Assembly of one start: the object's centre of mass prescribed, fixed coordinates kept.
  void assemble_start(int i) {
    std::vector<Prescription> p = {Prescription::body(body_, 0, starts_(i, 0)), Prescription::body(body_, 1, starts_(i, 1))};
    bool angle_fixed = false;
    for (int c : options_.fixed_coordinates)
      if (c / 3 + 1 != body_ || c % 3 == 2) {
        p.push_back(Prescription::body(c / 3 + 1, c % 3, q0_[c]));
        angle_fixed = angle_fixed || c / 3 + 1 == body_;
      }
    // A third column is the object's angle (a non-circular object tried at several turns).
    if (starts_.cols() > 2 && !angle_fixed) p.push_back(Prescription::body(body_, 2, starts_(i, 2)));
    try {
      states_[i].q = assemble(model_, q0_, p).q;
      assembled_[i] = 1;
    } catch (const std::exception&) {
      states_[i].q.resize(0);
    }
  }

  std::vector<int> order_by_distance_from_placement() const {
    const Eigen::Vector2d placed(q0_[model_.bodies()[body_].coordinate], q0_[model_.bodies()[body_].coordinate + 1]);
    std::vector<int> order(num_starts_);
    for (int i = 0; i < num_starts_; ++i) order[i] = i;
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
      return (starts_.row(a).head<2>().transpose() - placed).squaredNorm() <
             (starts_.row(b).head<2>().transpose() - placed).squaredNorm();
    });
    return order;
  }

  // One stage for the running states of a batch, on `threads` threads.
  void run_stage_for(int k, const std::vector<int>& running, int threads) {
    parallel_for(static_cast<int>(running.size()), threads, [&](int t) {
      StageState& s = states_[running[t]];
      if (elapsed() > options_.max_total_wall_time) {
        out_of_time_ = true;
        return;
      }
      try {
        run_stage(chain_, k, s, options_, energy_scale_, fast_);
      } catch (const std::exception& e) {
        s.notes += std::string("stage failed with an exception: ") + e.what() + "; ";
      }
    });
  }

  // A start whose object touches nothing cannot come to hold it by stiffening contacts.
  void prune_untouched(int k, const std::vector<int>& running) {
    if (options_.prune_starts && k < final_stage_)
      for (int i : running)
        if (!states_[i].settled && states_[i].last.backend_success && !object_touched(chain_[k], states_[i].q, body_)) {
          states_[i].settled = true;
          states_[i].notes += "pruned after stage " + std::to_string(k) + ": the object touches nothing; ";
          pruned_of_[i] += states_[i].starts;
        }
  }

  // Runs a batch of starts through the chain in lockstep (merging after every stage) on
  // `threads` threads; returns the distinct states left at the end. `cancelled` is asked
  // between stages: when it says so the batch stops and nothing is returned.
  std::vector<int> run_chain(const std::vector<int>& batch, int threads, const std::function<bool()>& cancelled) {
    std::vector<int> alive;
    for (int i : batch)
      if (assembled_[i]) alive.push_back(i);
    for (int k = 0; k <= final_stage_ && !out_of_time_; ++k) {
      if (cancelled && cancelled()) return std::vector<int>{};
      std::vector<int> running;
      for (int i : alive)
        if (!states_[i].settled) running.push_back(i);
      run_stage_for(k, running, threads);
      prune_untouched(k, running);
      alive = merge_states(states_, alive, options_.merge_tolerance);
    }
    return alive;
  }

  // The end states verified at the model as given (independent of each other: may run in parallel).
  std::vector<StaticResult> finish_all(const std::vector<int>& alive, int threads) {
    std::vector<StaticResult> batch(alive.size());
    parallel_for(static_cast<int>(alive.size()), threads, [&](int t) {
      batch[t] = finish_static_result(model_, states_[alive[t]], options_, energy_scale_, final_stage_);
    });
    return batch;
  }

  bool holds_stably(const StaticResult& f) const {
    return f.success && f.stability.stable && evaluate_grasp(model_, kStaticTime, f.q).holds;
  }

  // Adds each verified end state to the minima (in the order given: the order decides
  // nothing but the minima's numbering).
  void collect(const std::vector<int>& alive, std::vector<StaticResult> batch) {
    for (size_t t = 0; t < alive.size(); ++t) {
      finals_.push_back(std::move(batch[t]));
      final_state_.push_back(alive[t]);
      minimum_of_.push_back(-1);
      const StaticResult& f = finals_.back();
      if (!f.success) continue;
      converged_starts_ += states_[alive[t]].starts;
      // Starts that merged only now (e.g. pruned vs continued) are one minimum.
      int same = -1;
      for (size_t j = 0; j < minima_.size(); ++j)
        if (same_point(minima_[j].q, f.q, options_.merge_tolerance)) same = static_cast<int>(j);
      if (same >= 0) {
        minima_[same].starts += states_[alive[t]].starts;
        minimum_of_.back() = same;
        continue;
      }
      Minimum mn;
      mn.q = f.q;
      mn.energy = f.statistics.at("energy");
      mn.kkt_residual = f.statistics.at("kkt_residual");
      mn.stability = f.stability;
      mn.starts = states_[alive[t]].starts;
      mn.grasp = evaluate_grasp(model_, kStaticTime, mn.q);
      minimum_of_.back() = static_cast<int>(minima_.size());
      minima_.push_back(mn);
    }
  }

  int pruned() const {
    int n = 0;
    for (int i = 0; i < num_starts_; ++i)
      if (counted_[i]) n += pruned_of_[i];
    return n;
  }
  int assembly_failures() const {
    int n = 0;
    for (int i = 0; i < num_starts_; ++i)
      if (counted_[i]) n += assembled_[i] ? 0 : 1;
    return n;
  }

  const Model& model_;
  const std::vector<Model>& chain_;
  const StaticOptions& options_;
  const VectorXd& q0_;
  const MatrixXd& starts_;
  const bool fast_;
  const std::chrono::steady_clock::time_point t0_;
  const int body_, num_starts_, final_stage_;
  double energy_scale_ = 0.0;
  std::atomic<bool> out_of_time_{false};
  std::vector<StageState> states_;
  std::vector<char> assembled_;
  std::vector<int> pruned_of_;  // starts pruned, counted at the state that stopped
  std::vector<char> counted_;   // the starts whose work is this result's
  int converged_starts_ = 0, starts_run_ = 0, starts_discarded_ = 0;
  std::vector<Minimum> minima_;
  std::vector<StaticResult> finals_;     // one per distinct end state
  std::vector<int> minimum_of_;    // finals -> minima index (-1: did not converge)
  std::vector<int> final_state_;   // finals -> state index
};

void check_multistart_arguments(const Model& model, const StaticOptions& options, const VectorXd& q0,
                                const MatrixXd& starts) {
  if (q0.size() != model.num_coordinates())
    throw std::invalid_argument("StaticSolver.solve_multistart: expected " + std::to_string(model.num_coordinates()) +
                                " coordinates, got " + std::to_string(q0.size()));
  if (starts.cols() != 2 && starts.cols() != 3)
    throw std::invalid_argument("StaticSolver.solve_multistart: starts must be (k, 2), or (k, 3) with the object's angle");
  if (!q0.allFinite() || !starts.allFinite())
    throw std::invalid_argument("StaticSolver.solve_multistart: non-finite q0 or starts");
  const int num_starts = static_cast<int>(starts.rows());
  if (num_starts > options.max_starts)
    throw std::invalid_argument("StaticSolver.solve_multistart: " + std::to_string(num_starts) +
                                " starts exceed StaticOptions.max_starts = " + std::to_string(options.max_starts));
}

}  // namespace

StaticResult StaticSolver::solve_multistart(const Eigen::VectorXd& q0, const Eigen::MatrixXd& starts) const {
  if (model_.grasp_indices().object < 0)
    throw ModelError("StaticSolver.solve_multistart: the model declares no object body (set its grasp rule)");
  return multistart(q0, starts);
}

StaticResult StaticSolver::multistart(const Eigen::VectorXd& q0, const Eigen::MatrixXd& starts) const {
  const auto t0 = std::chrono::steady_clock::now();
  check_multistart_arguments(model_, options_, q0, starts);
  const bool fast = options_.multistart == MultistartMode::Fast && options_.backend == StaticBackend::Ipopt &&
                    options_.hessian == StaticHessian::Exact;
  MultistartRun run(model_, chain_, options_, q0, starts, fast, t0);
  if (fast)
    run.run_fast();
  else
    run.run_exhaustive();
  const std::map<std::string, double> totals = run.stage_totals();
  StaticResult r = run.select_grasp();
  run.explain_limits(r);
  run.add_statistics(r, totals);
  r.multistart_q0 = q0;
  r.multistart_starts = starts;
  r.wall_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.statistics["wall_time"] = r.wall_time;
  return r;
}

}  // namespace orthograsp
