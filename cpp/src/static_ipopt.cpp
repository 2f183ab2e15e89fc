// Ipopt backend of the static problem: exact gradient, exact Hessian of the Lagrangian
// (or Ipopt's L-BFGS) with the sparsity of the body couplings, MUMPS, no output.
#include <IpIpoptApplication.hpp>
#include <IpSolveStatistics.hpp>
#include <IpTNLP.hpp>

#include <cmath>
#include <mutex>

#include "orthograsp/static_problem.hpp"

namespace orthograsp {

namespace {

using Ipopt::Index;
using Ipopt::Number;

// MUMPS 4 (Debian's Ipopt 3.11) is not thread-safe, and Ipopt 3.11 does not guard it:
// one Ipopt call at a time in this process.
std::mutex& ipopt_mutex() {
  static std::mutex m;
  return m;
}

constexpr double kIpoptInf = 1e20;  // Ipopt treats |bound| >= 1e19 as none

class StaticTnlp : public Ipopt::TNLP {
 public:
  StaticTnlp(const StaticProblem& problem, const VectorXd& x0, BackendOutcome& out)
      : problem_(problem), x0_(x0), out_(out) {}

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac_g, Index& nnz_h_lag, IndexStyleEnum& style) override {
    n = problem_.num_variables();
    m = problem_.num_equalities() + problem_.num_inequalities();
    nnz_jac_g = static_cast<Index>(problem_.jacobian_structure().size());
    nnz_h_lag = static_cast<Index>(problem_.hessian_structure().size());
    style = C_STYLE;
    return true;
  }

  bool get_bounds_info(Index n, Number* x_l, Number* x_u, Index m, Number* g_l, Number* g_u) override {
    for (Index i = 0; i < n; ++i) {
      x_l[i] = -kIpoptInf;
      x_u[i] = kIpoptInf;
    }
    const int me = problem_.num_equalities();
    for (int i = 0; i < me; ++i) g_l[i] = g_u[i] = 0.0;
    for (int k = 0; k < problem_.num_inequalities(); ++k) {
      const double lo = problem_.inequality_lower()[k], up = problem_.inequality_upper()[k];
      g_l[me + k] = std::isfinite(lo) ? lo : -kIpoptInf;
      g_u[me + k] = std::isfinite(up) ? up : kIpoptInf;
    }
    return true;
  }

  bool get_starting_point(Index n, bool init_x, Number* x, bool init_z, Number*, Number*, Index, bool init_lambda,
                          Number*) override {
    if (init_z || init_lambda) return false;  // no warm start of multipliers
    for (Index i = 0; i < n; ++i) x[i] = x0_[i];
    return true;
  }

  bool eval_f(Index n, const Number* x, bool, Number& f) override {
    f = problem_.objective(map(x, n));
    return std::isfinite(f);
  }

  bool eval_grad_f(Index n, const Number* x, bool, Number* g) override {
    Eigen::Map<VectorXd>(g, n) = problem_.objective_gradient(map(x, n));
    return true;
  }

  bool eval_g(Index n, const Number* x, bool, Index m, Number* g) override {
    const VectorXd xv = map(x, n);
    const int me = problem_.num_equalities();
    if (me > 0) Eigen::Map<VectorXd>(g, me) = problem_.equalities(xv);
    if (m > me) Eigen::Map<VectorXd>(g + me, m - me) = problem_.inequalities(xv);
    return true;
  }

  bool eval_jac_g(Index n, const Number* x, bool, Index, Index nele, Index* row, Index* col, Number* values) override {
    const auto& s = problem_.jacobian_structure();
    if (values == nullptr) {
      for (Index e = 0; e < nele; ++e) {
        row[e] = s[e].first;
        col[e] = s[e].second;
      }
      return true;
    }
    const VectorXd xv = map(x, n);
    const int me = problem_.num_equalities();
    const MatrixXd Je = me > 0 ? problem_.equality_jacobian(xv) : MatrixXd();
    const MatrixXd Ji = problem_.num_inequalities() > 0 ? problem_.inequality_jacobian(xv) : MatrixXd();
    for (Index e = 0; e < nele; ++e)
      values[e] = s[e].first < me ? Je(s[e].first, s[e].second) : Ji(s[e].first - me, s[e].second);
    return true;
  }

  bool eval_h(Index n, const Number* x, bool, Number sigma, Index m, const Number* lambda, bool, Index nele,
              Index* row, Index* col, Number* values) override {
    const auto& s = problem_.hessian_structure();
    if (values == nullptr) {
      for (Index e = 0; e < nele; ++e) {
        row[e] = s[e].first;
        col[e] = s[e].second;
      }
      return true;
    }
    const int me = problem_.num_equalities();
    const VectorXd lam = Eigen::Map<const VectorXd>(lambda, me);
    const VectorXd mu = Eigen::Map<const VectorXd>(lambda + me, m - me);
    const MatrixXd H = problem_.lagrangian_hessian(map(x, n), sigma, lam, mu);
    for (Index e = 0; e < nele; ++e) values[e] = H(s[e].first, s[e].second);
    ++hessian_evaluations;
    return true;
  }

  void finalize_solution(Ipopt::SolverReturn, Index n, const Number* x, const Number*, const Number*, Index m,
                         const Number*, const Number* lambda, Number, const Ipopt::IpoptData*,
                         Ipopt::IpoptCalculatedQuantities*) override {
    const int me = problem_.num_equalities();
    out_.x = map(x, n);
    out_.lambda = Eigen::Map<const VectorXd>(lambda, me);
    out_.mu = Eigen::Map<const VectorXd>(lambda + me, m - me);
  }

  int hessian_evaluations = 0;

 private:
  static VectorXd map(const Number* x, Index n) { return Eigen::Map<const VectorXd>(x, n); }
  const StaticProblem& problem_;
  VectorXd x0_;
  BackendOutcome& out_;
};

const char* ipopt_status_name(Ipopt::ApplicationReturnStatus s) {
  switch (s) {
    case Ipopt::Solve_Succeeded: return "Solve_Succeeded";
    case Ipopt::Solved_To_Acceptable_Level: return "Solved_To_Acceptable_Level";
    case Ipopt::Infeasible_Problem_Detected: return "Infeasible_Problem_Detected";
    case Ipopt::Search_Direction_Becomes_Too_Small: return "Search_Direction_Becomes_Too_Small";
    case Ipopt::Diverging_Iterates: return "Diverging_Iterates";
    case Ipopt::User_Requested_Stop: return "User_Requested_Stop";
    case Ipopt::Feasible_Point_Found: return "Feasible_Point_Found";
    case Ipopt::Maximum_Iterations_Exceeded: return "Maximum_Iterations_Exceeded";
    case Ipopt::Restoration_Failed: return "Restoration_Failed";
    case Ipopt::Error_In_Step_Computation: return "Error_In_Step_Computation";
    case Ipopt::Maximum_CpuTime_Exceeded: return "Maximum_CpuTime_Exceeded";
    case Ipopt::Not_Enough_Degrees_Of_Freedom: return "Not_Enough_Degrees_Of_Freedom";
    case Ipopt::Invalid_Problem_Definition: return "Invalid_Problem_Definition";
    case Ipopt::Invalid_Option: return "Invalid_Option";
    case Ipopt::Invalid_Number_Detected: return "Invalid_Number_Detected";
    case Ipopt::Unrecoverable_Exception: return "Unrecoverable_Exception";
    case Ipopt::NonIpopt_Exception_Thrown: return "NonIpopt_Exception_Thrown";
    case Ipopt::Insufficient_Memory: return "Insufficient_Memory";
    case Ipopt::Internal_Error: return "Internal_Error";
  }
  return "unknown";
}

}  // namespace

BackendOutcome solve_with_ipopt(const StaticProblem& problem, const VectorXd& x0, const BackendSettings& settings) {
  BackendOutcome out;
  out.x = x0;
  Ipopt::SmartPtr<StaticTnlp> tnlp = new StaticTnlp(problem, x0, out);
  std::lock_guard<std::mutex> lock(ipopt_mutex());
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  app->Options()->SetIntegerValue("print_level", 0);
  app->Options()->SetStringValue("sb", "yes");  // no banner
  app->Options()->SetStringValue("linear_solver", "mumps");
  app->Options()->SetNumericValue("tol", settings.tolerance);
  app->Options()->SetNumericValue("constr_viol_tol", settings.constraint_tolerance);
  app->Options()->SetNumericValue("acceptable_tol", 1e3 * settings.tolerance);
  app->Options()->SetIntegerValue("max_iter", settings.max_iterations);
  app->Options()->SetNumericValue("max_cpu_time", settings.max_wall_time);
  // Ipopt relaxes bounds by 1e-8 relative by default: more than our 1e-9 acceptance.
  app->Options()->SetNumericValue("bound_relax_factor", 1e-12);
  app->Options()->SetStringValue("mu_strategy", "adaptive");
  app->Options()->SetStringValue("hessian_approximation", settings.exact_hessian ? "exact" : "limited-memory");
  Ipopt::ApplicationReturnStatus status = app->Initialize("");  // no ipopt.opt from the cwd
  if (status != Ipopt::Solve_Succeeded) {
    out.code = static_cast<int>(status);
    out.message = std::string("Ipopt initialisation: ") + ipopt_status_name(status);
    return out;
  }
  status = app->OptimizeTNLP(Ipopt::SmartPtr<Ipopt::TNLP>(GetRawPtr(tnlp)));
  out.code = static_cast<int>(status);
  out.message = ipopt_status_name(status);
  out.backend_success = status == Ipopt::Solve_Succeeded || status == Ipopt::Solved_To_Acceptable_Level;
  Ipopt::SmartPtr<Ipopt::SolveStatistics> stats = app->Statistics();
  if (IsValid(stats)) {
    out.iterations = stats->IterationCount();
    Index f = 0, g = 0, gf = 0, jg = 0, h = 0;
    stats->NumberOfEvaluations(f, g, gf, jg, h);
    out.objective_evaluations = f;
    out.constraint_evaluations = g;
    out.gradient_evaluations = gf;
    out.jacobian_evaluations = jg;
    out.hessian_evaluations = h;
  }
  return out;
}

}  // namespace orthograsp
