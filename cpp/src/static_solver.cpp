// StaticSolver: options, the continuation chain, and the single-start solve.
#include "orthograsp/static_solver.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

#include "orthograsp/assembly.hpp"
#include "static/backends.hpp"
#include "static/checks.hpp"
#include "static/continuation.hpp"

namespace orthograsp {

namespace {

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("StaticOptions: " + what);
}

void validate(const Model& model, const StaticOptions& o) {
  require(o.tolerance > 0.0 && std::isfinite(o.tolerance), "tolerance must be > 0");
  require(o.max_iterations > 0, "max_iterations must be > 0");
  require(o.max_wall_time > 0.0, "max_wall_time must be > 0");
  require(o.constraint_tolerance > 0.0, "constraint_tolerance must be > 0");
  require(o.kkt_tolerance > 0.0, "kkt_tolerance must be > 0");
  require(o.active_tolerance >= 0.0, "active_tolerance must be >= 0");
  require(o.length_scale > 0.0 && std::isfinite(o.length_scale), "length_scale must be > 0");
  require(std::isfinite(o.energy_scale), "energy_scale must be finite (<= 0: automatic)");
  require(o.stability_tolerance >= 0.0, "stability_tolerance must be >= 0");
  require(o.threads >= 1, "threads must be >= 1");
  require(o.max_starts >= 1, "max_starts must be >= 1");
  require(o.max_total_wall_time > 0.0 && !std::isnan(o.max_total_wall_time), "max_total_wall_time must be > 0");
  require(o.merge_tolerance >= 0.0, "merge_tolerance must be >= 0");
  for (double k : o.stiffness_stages) require(k > 0.0 && std::isfinite(k), "stiffness stages must be > 0");
  std::vector<int> fixed = o.fixed_coordinates;
  std::sort(fixed.begin(), fixed.end());
  require(std::adjacent_find(fixed.begin(), fixed.end()) == fixed.end(), "fixed_coordinates repeat an index");
  for (int c : fixed)
    require(c >= 0 && c < model.num_coordinates(),
            "fixed coordinate " + std::to_string(c) + " out of range [0, " + std::to_string(model.num_coordinates()) +
                ")");
}

// Assembly prescriptions that keep the fixed coordinates at their value in q.
std::vector<Prescription> fixed_prescriptions(const Model& model, const VectorXd& q, const std::vector<int>& fixed) {
  std::vector<Prescription> p;
  for (int c : fixed) p.push_back(Prescription::body(c / 3 + 1, c % 3, q[c]));
  return p;
}

}  // namespace

Eigen::MatrixXd grid_starts(double x_min, double x_max, double y_min, double y_max, double spacing) {
  if (!(spacing > 0.0) || !(x_max >= x_min) || !(y_max >= y_min))
    throw std::invalid_argument("grid_starts: need spacing > 0, x_max >= x_min, y_max >= y_min");
  // Counted in double first: a huge range must not overflow the int conversion.
  const double nxd = std::floor((x_max - x_min) / spacing + 1e-9) + 1, nyd = std::floor((y_max - y_min) / spacing + 1e-9) + 1;
  if (!(nxd * nyd <= 1e6)) throw std::invalid_argument("grid_starts: more than 1e6 points");
  const int nx = static_cast<int>(nxd), ny = static_cast<int>(nyd);
  Eigen::MatrixXd g(nx * ny, 2);
  for (int i = 0; i < nx; ++i)
    for (int j = 0; j < ny; ++j) g.row(i * ny + j) << x_min + i * spacing, y_min + j * spacing;
  return g;
}

StaticSolver::StaticSolver(Model model, StaticOptions options) : model_(std::move(model)), options_(std::move(options)) {
  validate(model_, options_);
  for (const Force& f : model_.forces())
    if (f.type == ForceType::Load && f.spec.load_axes != LoadAxes::World)
      throw std::invalid_argument("load '" + f.name +
                                  "': a load in body axes turns with its body and has no potential; the static "
                                  "model takes loads in world axes only");
  for (double k : options_.stiffness_stages) {
    ModelSpec spec = model_.spec();
    for (ContactSpec& c : spec.contacts) c.law.stiffness = k;
    chain_.emplace_back(std::move(spec));
  }
  // The last stage may be the model itself: then it is not solved twice.
  if (!chain_.empty()) {
    bool same = true;
    for (const ContactPair& c : model_.contacts()) same = same && c.law.stiffness == options_.stiffness_stages.back();
    if (same) chain_.pop_back();
  }
  chain_.push_back(model_);
}

StaticResult StaticSolver::solve(const Eigen::VectorXd& q0) const {
  const auto t0 = std::chrono::steady_clock::now();
  if (q0.size() != model_.num_coordinates())
    throw std::invalid_argument("StaticSolver.solve: expected " + std::to_string(model_.num_coordinates()) +
                                " coordinates, got " + std::to_string(q0.size()));
  if (!q0.allFinite()) throw std::invalid_argument("StaticSolver.solve: q0 is not finite");
  StaticResult r;
  StageState s;
  try {
    s.q = assemble(model_, q0, fixed_prescriptions(model_, q0, options_.fixed_coordinates)).q;
  } catch (const AssemblyError& e) {
    r.status = SolveStatus::Failed;
    r.reason = std::string("assembly of the start failed: ") + e.what();
    r.q = q0;
    r.stability.not_evaluated_because = "failed";
    r.wall_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    r.statistics["wall_time"] = r.wall_time;
    return r;
  }
  const double energy_scale = options_.energy_scale > 0.0 ? options_.energy_scale
                                                          : reference_energy(model_, s.q, options_.length_scale);
  const int final_stage = static_cast<int>(chain_.size()) - 1;
  for (int k = 0; k <= final_stage; ++k) {
    if (s.settled) break;
    run_stage(chain_, k, s, options_, energy_scale);
  }
  r = finish_static_result(model_, s, options_, energy_scale, final_stage);
  if (r.q.allFinite()) r.grasp = evaluate_grasp(model_, kInf, r.q);
  r.statistics["stages"] = static_cast<double>(chain_.size());
  r.wall_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.statistics["wall_time"] = r.wall_time;
  return r;
}

}  // namespace orthograsp
