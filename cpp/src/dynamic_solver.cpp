// DynamicSolver: the IDA driver. Callbacks, event handling (contact onsets and
// separations, joint stops, hold releases), restarts, settling and the Result.
#include "orthograsp/dynamic_solver.hpp"

#include <ida/ida.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunlinsol/sunlinsol_klu.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunmatrix/sunmatrix_sparse.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <sstream>
#include <stdexcept>

#include "orthograsp/assembly.hpp"
#include "orthograsp/detail/force_laws.hpp"

namespace orthograsp {

namespace {

using MapVec = Eigen::Map<VectorXd>;

// ---- RAII for the SUNDIALS objects of one run ---------------------------------------
struct Context {
  SUNContext ctx = nullptr;
  Context() {
    if (SUNContext_Create(nullptr, &ctx) != 0) throw std::runtime_error("SUNContext_Create failed");
  }
  ~Context() { SUNContext_Free(&ctx); }
};
struct Vector {
  N_Vector v = nullptr;
  Vector(long n, SUNContext ctx) : v(N_VNew_Serial(n, ctx)) {
    if (!v) throw std::runtime_error("N_VNew_Serial failed");
  }
  ~Vector() { N_VDestroy(v); }
  MapVec map() { return MapVec(N_VGetArrayPointer(v), N_VGetLength(v)); }
};
struct IdaMemory {
  void* mem = nullptr;
  explicit IdaMemory(SUNContext ctx) : mem(IDACreate(ctx)) {
    if (!mem) throw std::runtime_error("IDACreate failed");
  }
  ~IdaMemory() { IDAFree(&mem); }
};
struct LinearSystem {
  SUNMatrix A = nullptr;
  SUNLinearSolver LS = nullptr;
  ~LinearSystem() {
    if (LS) SUNLinSolFree(LS);
    if (A) SUNMatDestroy(A);
  }
};

// A finite joint limit as a root function: side -1 gives coordinate - lower, +1 upper - coordinate.
struct LimitRoot {
  int joint;
  int side;
};

// Everything that changes during one run; IDA's user data.
struct RunState {
  const Model& model;
  const DynamicOptions& options;
  GglSystem system;
  VectorXd onset;                 // approach velocity per contact pair (0 = law's floor)
  std::vector<LimitRoot> limits;  // root components after the contact gaps
  MatrixXd jacobian_work;         // dense Jacobian before the CSC gather (KLU)
  std::string callback_error;     // an exception caught inside a callback
  std::string ida_message;        // IDA's last error message

  RunState(const Model& m, const DynamicOptions& o) : model(m), options(o), system(m) {
    onset = VectorXd::Zero(m.contacts().size());
    for (int j = 0; j < static_cast<int>(m.joints().size()); ++j) {
      const Joint& joint = m.joints()[j];
      if (joint.type == JointType::Weld) continue;
      if (std::isfinite(joint.lower)) limits.push_back({j, -1});
      if (std::isfinite(joint.upper)) limits.push_back({j, +1});
    }
  }
  int num_roots() const { return static_cast<int>(model.contacts().size() + limits.size()); }
};

// Slot array (pose of body a, pose of body b) read from q; ground is the zero pose.
void gather_slots(const Model& m, int body_a, int body_b, const double* q, double* x) {
  const int bodies[2] = {body_a, body_b};
  for (int k = 0; k < 2; ++k) {
    const int c = m.bodies()[bodies[k]].coordinate;
    for (int i = 0; i < 3; ++i) x[3 * k + i] = c >= 0 ? q[c + i] : 0.0;
  }
}

void root_values(const RunState& s, const double* q, double* g) {
  const Model& m = s.model;
  const int nc = static_cast<int>(m.contacts().size());
  double x[6];
  for (int k = 0; k < nc; ++k) {
    const ContactPair& c = m.contacts()[k];
    gather_slots(m, c.body_circle, c.body_segment, q, x);
    g[k] = detail::contact_geometry(m.shapes()[c.circle], m.shapes()[c.segment], x).gap;
  }
  for (size_t i = 0; i < s.limits.size(); ++i) {
    const Joint& j = m.joints()[s.limits[i].joint];
    gather_slots(m, j.body_a, j.body_b, q, x);
    const double coordinate = detail::joint_coordinate(j, x);
    g[nc + i] = s.limits[i].side < 0 ? coordinate - j.lower : j.upper - coordinate;
  }
}

// The gap root function only sees sign changes at step ends, and the gap of a circle
// that passed right through a segment is positive again. So a step may not carry an
// approaching circle further than its gap plus half its radius (at the current approach
// speed); in contact or receding there is no limit. Returns +inf when nothing limits.
double contact_step_limit(const RunState& s, const double* q, const double* v) {
  const Model& m = s.model;
  double limit = kInf;
  double x[6], xd[6];
  for (int k = 0; k < static_cast<int>(m.contacts().size()); ++k) {
    const ContactPair& c = m.contacts()[k];
    gather_slots(m, c.body_circle, c.body_segment, q, x);
    gather_slots(m, c.body_circle, c.body_segment, v, xd);
    const Shape& circle = m.shapes()[c.circle];
    const auto r = detail::contact_force(c, circle, m.shapes()[c.segment], 0.0, x, xd);
    const double approach = r.indentation_rate;  // -d(gap)/dt
    if (r.geometry.gap > 0.0 && approach > 0.0)
      limit = std::min(limit, (r.geometry.gap + 0.5 * circle.radius) / approach);
  }
  return limit;
}

// ---- IDA callbacks: exceptions must not cross the C boundary -------------------------
int residual_callback(realtype t, N_Vector yy, N_Vector yp, N_Vector rr, void* user) {
  auto& s = *static_cast<RunState*>(user);
  try {
    const long N = N_VGetLength(yy);
    MapVec F(N_VGetArrayPointer(rr), N);
    s.system.residual(t, MapVec(N_VGetArrayPointer(yy), N), MapVec(N_VGetArrayPointer(yp), N), s.onset, F);
    return F.allFinite() ? 0 : 1;  // recoverable: IDA retries with a smaller step
  } catch (const std::exception& e) {
    s.callback_error = std::string("residual: ") + e.what();
    return -1;
  }
}

int dense_jacobian_callback(realtype t, realtype cj, N_Vector yy, N_Vector, N_Vector, SUNMatrix J, void* user,
                            N_Vector, N_Vector, N_Vector) {
  auto& s = *static_cast<RunState*>(user);
  try {
    const long N = N_VGetLength(yy);
    Eigen::Map<MatrixXd> Jm(SUNDenseMatrix_Data(J), N, N);  // column-major, leading dimension N
    s.system.jacobian(t, MapVec(N_VGetArrayPointer(yy), N), cj, s.onset, Jm);
    return Jm.allFinite() ? 0 : 1;
  } catch (const std::exception& e) {
    s.callback_error = std::string("jacobian: ") + e.what();
    return -1;
  }
}

int sparse_jacobian_callback(realtype t, realtype cj, N_Vector yy, N_Vector, N_Vector, SUNMatrix J, void* user,
                             N_Vector, N_Vector, N_Vector) {
  auto& s = *static_cast<RunState*>(user);
  try {
    const long N = N_VGetLength(yy);
    s.system.jacobian(t, MapVec(N_VGetArrayPointer(yy), N), cj, s.onset, s.jacobian_work);
    if (!s.jacobian_work.allFinite()) return 1;
    // IDA zeroes the matrix (structure included) before each call: refill the pattern.
    sunindextype* colptr = SUNSparseMatrix_IndexPointers(J);
    sunindextype* rowval = SUNSparseMatrix_IndexValues(J);
    realtype* data = SUNSparseMatrix_Data(J);
    const auto& cp = s.system.column_pointers();
    const auto& ri = s.system.row_indices();
    for (long c = 0; c <= N; ++c) colptr[c] = cp[c];
    for (long c = 0; c < N; ++c)
      for (long k = cp[c]; k < cp[c + 1]; ++k) {
        rowval[k] = ri[k];
        data[k] = s.jacobian_work(ri[k], c);
      }
    return 0;
  } catch (const std::exception& e) {
    s.callback_error = std::string("jacobian: ") + e.what();
    return -1;
  }
}

int root_callback(realtype, N_Vector yy, N_Vector, realtype* g, void* user) {
  auto& s = *static_cast<RunState*>(user);
  try {
    root_values(s, N_VGetArrayPointer(yy), g);
    return 0;
  } catch (const std::exception& e) {
    s.callback_error = std::string("root function: ") + e.what();
    return -1;
  }
}

void error_handler(int code, const char* module, const char* function, char* msg, void* user) {
  if (code >= 0) return;  // warnings (e.g. t + h == t) are not failures
  auto& s = *static_cast<RunState*>(user);
  s.ida_message = std::string(function) + ": " + msg;
}

void check_flag(int flag, const char* call) {
  if (flag < 0)
    throw std::runtime_error(std::string(call) + " failed: " + IDAGetReturnFlagName(flag));
}

std::string fmt(double x) {
  std::ostringstream o;
  o.precision(6);
  o << x;
  return o.str();
}

// IDA's counters restart at IDAReInit: add them to the run's totals before each restart.
struct Counters {
  double steps = 0, residual_evaluations = 0, jacobian_evaluations = 0, nonlinear_iterations = 0,
         nonlinear_convergence_failures = 0, error_test_failures = 0, linear_solver_setups = 0;
  void add(void* mem) {
    long v = 0;
    IDAGetNumSteps(mem, &v), steps += v;
    IDAGetNumResEvals(mem, &v), residual_evaluations += v;
    IDAGetNumJacEvals(mem, &v), jacobian_evaluations += v;
    IDAGetNumNonlinSolvIters(mem, &v), nonlinear_iterations += v;
    IDAGetNumNonlinSolvConvFails(mem, &v), nonlinear_convergence_failures += v;
    IDAGetNumErrTestFails(mem, &v), error_test_failures += v;
    IDAGetNumLinSolvSetups(mem, &v), linear_solver_setups += v;
  }
};

}  // namespace

DynamicSolver::DynamicSolver(Model model, DynamicOptions options) : model_(std::move(model)), options_(std::move(options)) {
  options_.validate();
}

Result DynamicSolver::solve(const VecRef& q0, const VecRef& v0) const {
  Result r = run(q0, v0, options_.t_end, true);
  if (r.q.size() == model_.num_coordinates() && r.q.allFinite())  // the forces of the final state, at its v
    r.grasp = r.v.size() == r.q.size() && r.v.allFinite() ? evaluate_grasp(model_, r.time, r.q, r.v)
                                                          : evaluate_grasp(model_, r.time, r.q);
  return r;
}

Result DynamicSolver::simulate(const VecRef& q0, const VecRef& v0, double t_end) const {
  if (!(std::isfinite(t_end) && t_end > options_.start_time))
    throw std::invalid_argument("simulate: t_end must be finite and > start_time");
  Result r = run(q0, v0, t_end, false);
  if (r.q.size() == model_.num_coordinates() && r.q.allFinite())  // the forces of the final state, at its v
    r.grasp = r.v.size() == r.q.size() && r.v.allFinite() ? evaluate_grasp(model_, r.time, r.q, r.v)
                                                          : evaluate_grasp(model_, r.time, r.q);
  return r;
}

Result DynamicSolver::run(const VecRef& q0_in, const VecRef& v0_in, double t_end, bool settle) const {
  const auto wall_start = std::chrono::steady_clock::now();
  const Model& model = model_;
  const DynamicOptions& opt = options_;
  const int n = model.num_coordinates(), m = model.num_constraints();
  const int nc = static_cast<int>(model.contacts().size());
  if (q0_in.size() != n)
    throw std::invalid_argument("DynamicSolver: q0 has " + std::to_string(q0_in.size()) + " entries, the model has " +
                                std::to_string(n) + " coordinates");
  if (v0_in.size() != 0 && v0_in.size() != n)
    throw std::invalid_argument("DynamicSolver: v0 has " + std::to_string(v0_in.size()) + " entries, expected " +
                                std::to_string(n) + " (or none for rest)");
  const VectorXd q0 = q0_in;
  const VectorXd v0 = v0_in.size() == 0 ? VectorXd::Zero(n) : VectorXd(v0_in);
  if (!q0.allFinite() || !v0.allFinite()) throw std::invalid_argument("DynamicSolver: q0 or v0 contains NaN or infinity");

  Result result;
  const double t0 = opt.start_time;
  auto finish = [&](Result& r) {
    r.wall_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
    return r;
  };

  // Switching times inside the run are stops; settling is tested after the last one.
  std::vector<double> stops;
  double last_switch = -kInf;
  for (double ts : model.switching_times()) {
    last_switch = std::max(last_switch, ts);
    if (ts > t0 && ts < t_end) stops.push_back(ts);
  }
  std::sort(stops.begin(), stops.end());
  stops.erase(std::unique(stops.begin(), stops.end()), stops.end());
  stops.push_back(t_end);
  size_t next_stop = 0;
  const double settle_from = std::max({t0, opt.settle_earliest, last_switch});

  RunState state(model, opt);
  const int N = state.system.size();
  const int nroots = state.num_roots();

  ConsistentState cs;
  try {
    cs = consistent_state(model, t0, q0, v0, state.onset);
  } catch (const std::exception& e) {
    result.status = "failed";
    result.reason = std::string("no consistent initial state: ") + e.what();
    result.time = t0;
    result.q = q0;
    result.v = v0;
    return finish(result);
  }

  // Event bookkeeping: which contacts touch, which stops are engaged.
  std::vector<char> in_contact(nc), in_stop(state.limits.size());
  {
    std::vector<double> g(nroots);
    root_values(state, cs.q.data(), g.data());
    for (int k = 0; k < nc; ++k) in_contact[k] = g[k] < 0.0;
    for (size_t i = 0; i < state.limits.size(); ++i) in_stop[i] = g[nc + i] < 0.0;
  }

  Context context;
  SUNContext ctx = context.ctx;
  Vector yy(N, ctx), yp(N, ctx), ids(N, ctx), atol(N, ctx), work(N, ctx);
  auto load = [&](const ConsistentState& c) {
    MapVec y = yy.map(), d = yp.map();
    y.setZero();
    d.setZero();
    y.segment(0, n) = c.q;
    y.segment(n, n) = c.v;
    y.segment(2 * n, m) = c.lambda;
    d.segment(0, n) = c.v;
    d.segment(n, n) = c.vdot;
  };
  load(cs);
  {
    MapVec id = ids.map(), tol = atol.map();
    id.setZero();
    id.segment(0, 2 * n).setOnes();  // q, v differential; lambda, mu algebraic
    tol.segment(0, n).setConstant(opt.atol_q);
    tol.segment(n, n).setConstant(opt.atol_v);
    tol.segment(2 * n, 2 * m).setConstant(opt.atol_algebraic);
  }

  IdaMemory ida(ctx);
  void* mem = ida.mem;
  LinearSystem lin;
  check_flag(IDAInit(mem, residual_callback, t0, yy.v, yp.v), "IDAInit");
  check_flag(IDASetUserData(mem, &state), "IDASetUserData");
  check_flag(IDASetErrHandlerFn(mem, error_handler, &state), "IDASetErrHandlerFn");
  check_flag(IDASVtolerances(mem, opt.rtol, atol.v), "IDASVtolerances");
  check_flag(IDASetId(mem, ids.v), "IDASetId");
  check_flag(IDASetSuppressAlg(mem, SUNTRUE), "IDASetSuppressAlg");
  check_flag(IDASetMaxOrd(mem, opt.max_order), "IDASetMaxOrd");
  if (opt.max_step > 0.0 && std::isfinite(opt.max_step)) check_flag(IDASetMaxStep(mem, opt.max_step), "IDASetMaxStep");
  if (opt.initial_step > 0.0) check_flag(IDASetInitStep(mem, opt.initial_step), "IDASetInitStep");
  check_flag(IDASetMaxNumSteps(mem, opt.max_steps), "IDASetMaxNumSteps");
  if (nroots > 0) {
    check_flag(IDARootInit(mem, nroots, root_callback), "IDARootInit");
    check_flag(IDASetNoInactiveRootWarn(mem), "IDASetNoInactiveRootWarn");
  }
  if (opt.linear_solver == "klu") {
    state.jacobian_work = MatrixXd::Zero(N, N);
    const long nnz = state.system.column_pointers().back();
    lin.A = SUNSparseMatrix(N, N, std::max(nnz, 1L), CSC_MAT, ctx);
    lin.LS = lin.A ? SUNLinSol_KLU(yy.v, lin.A, ctx) : nullptr;
    if (!lin.LS) throw std::runtime_error("could not create the KLU linear solver");
    // KLU's default threshold pivoting (tol 1e-3) loses too many digits on the badly
    // scaled GGL matrix with stiff contacts (corrector failures at K_c = 1e9 where dense
    // LU copes): ask for strict partial pivoting, as dense LU does.
    SUNLinSol_KLUGetCommon(lin.LS)->tol = 1.0;
    check_flag(IDASetLinearSolver(mem, lin.LS, lin.A), "IDASetLinearSolver");
    check_flag(IDASetJacFn(mem, sparse_jacobian_callback), "IDASetJacFn");
  } else {
    lin.A = SUNDenseMatrix(N, N, ctx);
    lin.LS = lin.A ? SUNLinSol_Dense(yy.v, lin.A, ctx) : nullptr;
    if (!lin.LS) throw std::runtime_error("could not create the dense linear solver");
    check_flag(IDASetLinearSolver(mem, lin.LS, lin.A), "IDASetLinearSolver");
    check_flag(IDASetJacFn(mem, dense_jacobian_callback), "IDASetJacFn");
  }
  check_flag(IDASetStopTime(mem, stops[next_stop]), "IDASetStopTime");

  // ---- run bookkeeping ----------------------------------------------------------------
  Counters counters;
  double restarts = 0, root_events = 0, ignored_roots = 0, retries_used = 0;
  double max_phi = 0.0, max_phiv = 0.0;
  double t = t0, settle_start = std::numeric_limits<double>::quiet_NaN();
  std::vector<double> h_t, h_ke;
  std::vector<VectorXd> h_q, h_v;
  const VectorXd mass = mass_diagonal(model);
  auto record = [&](double time, const VecRef& q, const VecRef& v) {
    if (!opt.record_history) return;
    if (!h_t.empty() && time <= h_t.back()) return;
    h_t.push_back(time);
    h_q.push_back(q);
    h_v.push_back(v);
    h_ke.push_back(0.5 * mass.dot(v.cwiseAbs2()));
  };
  double next_sample = t0 + opt.history_interval;
  long sample_index = 1;
  record(t0, cs.q, cs.v);

  // Restart IDA at time tr from (q, v) with the current onset velocities.
  auto restart = [&](double tr, const VectorXd& q, const VectorXd& v, double init_step, int max_order) {
    counters.add(mem);
    const ConsistentState c = consistent_state(model, tr, q, v, state.onset);
    load(c);
    check_flag(IDAReInit(mem, tr, yy.v, yp.v), "IDAReInit");
    check_flag(IDASVtolerances(mem, opt.rtol, atol.v), "IDASVtolerances");
    check_flag(IDASetMaxOrd(mem, max_order), "IDASetMaxOrd");
    const double h0 = init_step > 0.0 ? init_step : opt.initial_step;
    check_flag(IDASetInitStep(mem, h0), "IDASetInitStep");  // 0 = IDA's estimate
    check_flag(IDASetStopTime(mem, stops[next_stop]), "IDASetStopTime");
    restarts += 1;
  };

  VectorXd q_good = cs.q, v_good = cs.v;
  double t_good = t0;
  std::vector<int> roots_found(std::max(nroots, 1));
  // The stop time of the next step: the next switching time or t_end, or earlier as a
  // guard against tunnelling (contact_step_limit). IDASetMaxStep would only act a step
  // late (IDA picks the next step size when it completes one); a stop time acts at once.
  // Reaching a guard is an ordinary step: no restart.
  auto set_stop = [&](const double* q, const double* v) {
    double stop = stops[next_stop];
    if (nc > 0) {
      realtype tn = t;
      IDAGetCurrentTime(mem, &tn);
      const double limit = contact_step_limit(state, q, v);
      if (tn + limit < stop) stop = tn + limit;
    }
    check_flag(IDASetStopTime(mem, stop), "IDASetStopTime");
    return stop;
  };
  std::string end_status, end_reason;

  while (true) {
    const double active_stop = set_stop(yy.map().data(), yy.map().data() + n);
    realtype tret = t;
    const int flag = IDASolve(mem, stops[next_stop], &tret, yy.v, yp.v, IDA_ONE_STEP);
    MapVec y = yy.map(), ydot = yp.map();
    const bool finite = y.allFinite() && ydot.allFinite();

    if (flag < 0 || !finite) {
      // Failure: re-initialise from the last good state with a small step and low order.
      double hlast = 0.0;
      IDAGetLastStep(mem, &hlast);
      std::string what = flag < 0 ? IDAGetReturnFlagName(flag) : std::string("non-finite state");
      if (!state.callback_error.empty()) what += " (" + state.callback_error + ")";
      else if (flag < 0 && !state.ida_message.empty()) what += " (" + state.ida_message + ")";
      const bool can_retry = static_cast<int>(retries_used) < opt.max_retries && state.callback_error.empty();
      if (can_retry) {
        // Round-off in the multipliers grows like 1/h: a corrector failure at a tiny
        // step is usually an algebraic tolerance below that noise, so loosen it (for the
        // rest of the run: the reported multipliers are recomputed from the final state).
        retries_used += 1;
        state.ida_message.clear();
        atol.map().segment(2 * n, 2 * m).setConstant(opt.atol_algebraic * std::pow(100.0, retries_used));
        const double h0 = std::max(std::abs(hlast) * 1e-3, 1e-12);
        try {
          restart(t_good, q_good, v_good, h0, std::min(opt.max_order, 2));
          t = t_good;
          continue;
        } catch (const std::exception& e) {
          what += "; re-initialisation failed: " + std::string(e.what());
        }
      }
      end_status = "failed";
      end_reason = what + " at t = " + fmt(t_good) + " s (last step " + fmt(hlast) + " s); tried " +
                   std::to_string(static_cast<int>(retries_used)) +
                   " re-initialisation(s) from a re-projected consistent state with a 1e-3 x smaller initial step, "
                   "max order 2 and the algebraic tolerance loosened 100x per retry";
      t = t_good;
      try {
        load(consistent_state(model, t_good, q_good, v_good, state.onset, false));
      } catch (const std::exception&) {
        yy.map().setZero();
        yy.map().segment(0, n) = q_good;
        yy.map().segment(n, n) = v_good;
      }
      break;
    }

    const double t_prev = t;
    t = tret;
    const VectorXd q = y.segment(0, n), v = y.segment(n, n);
    q_good = q;
    v_good = v;
    t_good = t;

    // Closure diagnostics at every returned state.
    if (m > 0) {
      max_phi = std::max(max_phi, constraint_residual(model, q).cwiseAbs().maxCoeff());
      max_phiv = std::max(max_phiv, (constraint_jacobian(model, q) * v).cwiseAbs().maxCoeff());
    }
    // History.
    if (opt.record_history) {
      if (opt.history_interval > 0.0) {
        while (next_sample <= t && next_sample > t_prev) {
          if (IDAGetDky(mem, next_sample, 0, work.v) == IDA_SUCCESS) {
            const MapVec w = work.map();
            record(next_sample, w.segment(0, n), w.segment(n, n));
          }
          next_sample = t0 + opt.history_interval * static_cast<double>(++sample_index);
        }
      } else if (flag == IDA_SUCCESS) {
        long nst = 0;
        IDAGetNumSteps(mem, &nst);
        if ((static_cast<long>(counters.steps) + nst) % opt.history_every == 0) record(t, q, v);
      }
    }

    bool need_restart = false;
    if (flag == IDA_ROOT_RETURN) {
      IDAGetRootInfo(mem, roots_found.data());
      const VectorXd rates = state.limits.empty() ? VectorXd() : joint_rates(model, q, v);
      std::vector<ContactReport> reports;
      for (int r = 0; r < nroots; ++r) {
        if (roots_found[r] == 0) continue;
        const bool falling = roots_found[r] < 0;
        if (r < nc) {
          if (reports.empty()) reports = contact_reports(model, t, q, v, state.onset);
          const double rate = reports[r].indentation_rate;
          if (falling && !in_contact[r]) {
            in_contact[r] = 1;
            state.onset[r] = std::max(rate, 0.0);
            result.events.push_back(Event{t, "onset", model.contacts()[r].name, r, rate});
          } else if (!falling && in_contact[r]) {
            in_contact[r] = 0;
            state.onset[r] = 0.0;
            result.events.push_back(Event{t, "separation", model.contacts()[r].name, r, -rate});
          } else {
            ignored_roots += 1;
            continue;
          }
        } else {
          const int i = r - nc;
          const int j = state.limits[i].joint;
          if (falling && !in_stop[i]) {
            in_stop[i] = 1;
            result.events.push_back(Event{t, "limit", model.joints()[j].name, j, rates[j]});
          } else if (!falling && in_stop[i]) {
            in_stop[i] = 0;
            result.events.push_back(Event{t, "limit_exit", model.joints()[j].name, j, rates[j]});
          } else {
            ignored_roots += 1;
            continue;
          }
        }
        root_events += 1;
        need_restart = true;
      }
    } else if (flag == IDA_TSTOP_RETURN && active_stop == stops[next_stop]) {
      if (stops[next_stop] >= t_end) {
        end_status = settle ? "not_settled" : "completed";
        end_reason = settle ? "time limit t_end = " + fmt(t_end) + " s reached before the settle criteria held for " +
                                  fmt(opt.settle_window) + " s"
                            : "reached t_end = " + fmt(t_end) + " s";
      } else {
        const double ts = stops[next_stop];
        for (int k = 0; k < static_cast<int>(model.forces().size()); ++k) {
          const Force& f = model.forces()[k];
          if ((f.type == ForceType::BodyHold || f.type == ForceType::JointHold) && f.spec.release_time == ts)
            result.events.push_back(Event{ts, "release", f.name, k, 0.0});
        }
        ++next_stop;
        need_restart = true;
      }
    }

    // Settling, at every returned state after the last switch.
    if (settle && end_status.empty()) {
      const VectorXd vdot = ydot.segment(n, n);
      const double ke = 0.5 * mass.dot(v.cwiseAbs2());
      const bool quiet = t >= settle_from && ke < opt.settle_kinetic_energy &&
                         (n == 0 || v.cwiseAbs().maxCoeff() < opt.settle_speed) &&
                         (n == 0 || vdot.cwiseAbs().maxCoeff() < opt.settle_acceleration);
      if (!quiet) {
        settle_start = std::numeric_limits<double>::quiet_NaN();
      } else {
        if (std::isnan(settle_start)) settle_start = t;
        if (t - settle_start >= opt.settle_window) {
          end_status = "settled";
          end_reason = "kinetic energy < " + fmt(opt.settle_kinetic_energy) + " J and speeds < " +
                       fmt(opt.settle_speed) + " from t = " + fmt(settle_start) + " s to " + fmt(t) + " s";
        }
      }
    }
    if (!end_status.empty()) break;

    long nst = 0;
    IDAGetNumSteps(mem, &nst);
    if (counters.steps + nst >= opt.max_steps) {
      end_status = "failed";
      end_reason = "step budget max_steps = " + std::to_string(opt.max_steps) + " exhausted at t = " + fmt(t) + " s";
      break;
    }
    if (static_cast<int>(root_events) >= opt.max_events) {
      end_status = "failed";
      end_reason = "event budget max_events = " + std::to_string(opt.max_events) + " exhausted at t = " + fmt(t) +
                   " s (chattering contact or stop?)";
      break;
    }
    if (need_restart) {
      try {
        restart(t, q, v, 0.0, opt.max_order);  // a restart also restores the order after a retry
      } catch (const std::exception& e) {
        end_status = "failed";
        end_reason = "restart at t = " + fmt(t) + " s failed: " + e.what();
        break;
      }
    }
  }
  counters.add(mem);

  // ---- result -------------------------------------------------------------------------
  const MapVec y = yy.map();
  result.status = end_status;
  result.success = end_status == "settled" || end_status == "completed";
  result.reason = end_reason;
  result.time = t;
  result.q = y.segment(0, n);
  result.v = y.segment(n, n);
  result.lambda = y.segment(2 * n, m);
  // The reported multipliers are those of the final (q, v) itself (Eq 12 solved for
  // lambda), not IDA's algebraic iterate, whose tolerance is loose (atol_algebraic).
  if (result.success) {
    try {
      result.lambda = consistent_state(model, t, result.q, result.v, state.onset, false).lambda;
    } catch (const std::exception&) {
    }
  }
  result.contacts = contact_reports(model, t, result.q, result.v, state.onset);
  result.reactions = joint_reactions(model, result.q, result.lambda);
  record(t, result.q, result.v);
  if (opt.record_history) {
    const int ns = static_cast<int>(h_t.size());
    result.history.t = Eigen::Map<const VectorXd>(h_t.data(), ns);
    result.history.kinetic_energy = Eigen::Map<const VectorXd>(h_ke.data(), ns);
    result.history.q.resize(ns, n);
    result.history.v.resize(ns, n);
    for (int i = 0; i < ns; ++i) {
      result.history.q.row(i) = h_q[i].transpose();
      result.history.v.row(i) = h_v[i].transpose();
    }
  }
  auto& st = result.statistics;
  st["steps"] = counters.steps;
  st["residual_evaluations"] = counters.residual_evaluations;
  st["jacobian_evaluations"] = counters.jacobian_evaluations;
  st["nonlinear_iterations"] = counters.nonlinear_iterations;
  st["nonlinear_convergence_failures"] = counters.nonlinear_convergence_failures;
  st["error_test_failures"] = counters.error_test_failures;
  st["linear_solver_setups"] = counters.linear_solver_setups;
  st["root_events"] = root_events;
  st["ignored_roots"] = ignored_roots;
  st["restarts"] = restarts;
  st["retries"] = retries_used;
  st["max_constraint_residual"] = max_phi;
  st["max_velocity_constraint_residual"] = max_phiv;
  st["settle_time"] = end_status == "settled" ? settle_start : std::numeric_limits<double>::quiet_NaN();
  st["kinetic_energy"] = kinetic_energy(model, result.v);
  return finish(result);
}

}  // namespace orthograsp
