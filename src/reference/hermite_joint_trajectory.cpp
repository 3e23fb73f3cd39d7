#include "hitrack/reference/hermite_joint_trajectory.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace hitrack {

namespace {
int checked_dim(const std::vector<double>& t, const std::vector<Eigen::VectorXd>& q,
                const std::vector<Eigen::VectorXd>& v, const std::vector<Eigen::VectorXd>& a) {
  if (t.size() < 2)
    throw std::invalid_argument("HermiteJointTrajectory: expected at least 2 samples, got " +
                                std::to_string(t.size()));
  if (q.size() != t.size() || v.size() != t.size() || a.size() != t.size())
    throw std::invalid_argument("HermiteJointTrajectory: " + std::to_string(t.size()) +
                                " times but " + std::to_string(q.size()) + " positions, " +
                                std::to_string(v.size()) + " velocities and " +
                                std::to_string(a.size()) + " accelerations");
  const auto n = q.front().size();
  for (std::size_t k = 0; k < t.size(); ++k) {
    if (q[k].size() != n || v[k].size() != n || a[k].size() != n)
      throw std::invalid_argument("HermiteJointTrajectory: sample " + std::to_string(k) +
                                  " does not have " + std::to_string(n) + " entries");
    if (!std::isfinite(t[k]) || !q[k].allFinite() || !v[k].allFinite() || !a[k].allFinite())
      throw std::invalid_argument("HermiteJointTrajectory: sample " + std::to_string(k) +
                                  " is not finite");
    if (k > 0 && !(t[k] > t[k - 1]))
      throw std::invalid_argument("HermiteJointTrajectory: times must strictly increase (sample " +
                                  std::to_string(k) + ")");
  }
  return static_cast<int>(n);
}
}  // namespace

HermiteJointTrajectory::HermiteJointTrajectory(std::vector<double> times,
                                               std::vector<Eigen::VectorXd> positions,
                                               std::vector<Eigen::VectorXd> velocities,
                                               std::vector<Eigen::VectorXd> accelerations)
    : Reference(checked_dim(times, positions, velocities, accelerations)),
      times_(std::move(times)),
      positions_(std::move(positions)),
      velocities_(std::move(velocities)),
      accelerations_(std::move(accelerations)) {}

void HermiteJointTrajectory::evaluate(double t, Eigen::Ref<Eigen::VectorXd> x,
                                      Eigen::Ref<Eigen::VectorXd> xd,
                                      Eigen::Ref<Eigen::VectorXd> xdd) {
  if (!(t > times_.front()) || t >= times_.back()) {
    x = t >= times_.back() ? positions_.back() : positions_.front();
    xd.setZero();
    xdd.setZero();
    return;
  }
  const std::size_t k =
      static_cast<std::size_t>(std::upper_bound(times_.begin(), times_.end(), t) - times_.begin()) -
      1;
  const double h = times_[k + 1] - times_[k], tau = t - times_[k];
  const double h2 = h * h, h3 = h2 * h, h4 = h3 * h, h5 = h4 * h;
  const Eigen::VectorXd &q0 = positions_[k], &q1 = positions_[k + 1];
  const Eigen::VectorXd &v0 = velocities_[k], &v1 = velocities_[k + 1];
  const Eigen::VectorXd &a0 = accelerations_[k], &a1 = accelerations_[k + 1];
  for (int j = 0; j < dim(); ++j) {
    const double d = q1[j] - q0[j];
    const double c0 = q0[j], c1 = v0[j], c2 = 0.5 * a0[j];
    const double c3 = (20 * d - (8 * v1[j] + 12 * v0[j]) * h - (3 * a0[j] - a1[j]) * h2) / (2 * h3);
    const double c4 =
        (-30 * d + (14 * v1[j] + 16 * v0[j]) * h + (3 * a0[j] - 2 * a1[j]) * h2) / (2 * h4);
    const double c5 = (12 * d - 6 * (v1[j] + v0[j]) * h + (a1[j] - a0[j]) * h2) / (2 * h5);
    x[j] = c0 + tau * (c1 + tau * (c2 + tau * (c3 + tau * (c4 + tau * c5))));
    xd[j] = c1 + tau * (2 * c2 + tau * (3 * c3 + tau * (4 * c4 + tau * 5 * c5)));
    xdd[j] = 2 * c2 + tau * (6 * c3 + tau * (12 * c4 + tau * 20 * c5));
  }
}

}  // namespace hitrack
