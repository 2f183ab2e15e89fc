#include "dynamic/history.hpp"

namespace orthograsp::dynamic {

HistoryRecorder::HistoryRecorder(const DynamicOptions& o, VectorXd mass)
    : enabled_(o.record_history), max_samples_(o.max_history_samples), mass_(std::move(mass)) {}

void HistoryRecorder::add(long index, double t, const VecRef& q, const VecRef& v) {
  if (!enabled_) return;
  if (!t_.empty() && t <= t_.back()) return;
  if (static_cast<long>(t_.size()) >= max_samples_) decimate();
  if (index >= 0 && !wanted(index)) return;
  index_.push_back(index);
  t_.push_back(t);
  q_.push_back(q);
  v_.push_back(v);
  ke_.push_back(0.5 * mass_.dot(v.cwiseAbs2()));
}

void HistoryRecorder::decimate() {
  stride_ *= 2;
  size_t kept = 0;
  for (size_t i = 0; i < t_.size(); ++i) {
    if (index_[i] >= 0 && index_[i] % stride_ != 0) continue;
    index_[kept] = index_[i];
    t_[kept] = t_[i];
    ke_[kept] = ke_[i];
    q_[kept] = std::move(q_[i]);
    v_[kept] = std::move(v_[i]);
    ++kept;
  }
  index_.resize(kept);
  t_.resize(kept);
  ke_.resize(kept);
  q_.resize(kept);
  v_.resize(kept);
}

History HistoryRecorder::take(int n) const {
  History h;
  const int ns = size();
  h.t = Eigen::Map<const VectorXd>(t_.data(), ns);
  h.kinetic_energy = Eigen::Map<const VectorXd>(ke_.data(), ns);
  h.q.resize(ns, n);
  h.v.resize(ns, n);
  for (int i = 0; i < ns; ++i) {
    h.q.row(i) = q_[i].transpose();
    h.v.row(i) = v_[i].transpose();
  }
  h.decimation = decimation();
  return h;
}

}  // namespace orthograsp::dynamic
