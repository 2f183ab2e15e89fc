#include "dynamic/settle.hpp"

#include <cmath>
#include <limits>

#include "dynamic/text.hpp"

namespace orthograsp::dynamic {

SettleMonitor::SettleMonitor(const DynamicOptions& o, VectorXd mass, double settle_from)
    : kinetic_energy_(o.settle_kinetic_energy),
      speed_(o.settle_speed),
      acceleration_(o.settle_acceleration),
      window_(o.settle_window),
      mass_(std::move(mass)),
      settle_from_(settle_from),
      settle_start_(std::numeric_limits<double>::quiet_NaN()) {}

bool SettleMonitor::quiet(double t, const VecRef& v, const VecRef& vdot) const {
  const double ke = 0.5 * mass_.dot(v.cwiseAbs2());
  const bool empty = v.size() == 0;
  return t >= settle_from_ && ke < kinetic_energy_ && (empty || v.cwiseAbs().maxCoeff() < speed_) &&
         (empty || vdot.cwiseAbs().maxCoeff() < acceleration_);
}

bool SettleMonitor::update(double t, const VecRef& v, const VecRef& vdot) {
  if (!quiet(t, v, vdot)) {
    settle_start_ = std::numeric_limits<double>::quiet_NaN();
    return false;
  }
  if (std::isnan(settle_start_)) settle_start_ = t;
  return t - settle_start_ >= window_;
}

std::string SettleMonitor::reason(double t) const {
  return "kinetic energy < " + fmt(kinetic_energy_) + " J and speeds < " + fmt(speed_) + " from t = " +
         fmt(settle_start_) + " s to " + fmt(t) + " s";
}

}  // namespace orthograsp::dynamic
