#include "hitrack/study/start_sampler.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>

namespace hitrack {

std::vector<InitialState> sample_starts(const Eigen::VectorXd& q_ref, const Eigen::VectorXd& lower,
                                        const Eigen::VectorXd& upper, const StartBox& box,
                                        int count, std::uint64_t seed) {
  const Eigen::Index n = q_ref.size();
  if (lower.size() != n || upper.size() != n)
    throw std::invalid_argument("sample_starts: q_ref and the joint limits differ in size");
  if (!(box.amplitude >= 0) || !(box.velocity >= 0) || !(box.limit_margin >= 0) || count < 0)
    throw std::invalid_argument(
        "sample_starts: the amplitude, velocity, margin and count must be >= 0");
  const double amplitude = std::min(box.amplitude, M_PI);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> offset(-amplitude, amplitude);
  std::uniform_real_distribution<double> velocity(-box.velocity, box.velocity);
  std::vector<InitialState> starts(static_cast<std::size_t>(count));
  for (InitialState& s : starts) {
    s.q.resize(n);
    s.qd.resize(n);
    // q first, then q̇, joint by joint: the draws of one start do not depend
    // on the box's velocity being zero or not
    for (Eigen::Index j = 0; j < n; ++j) s.q(j) = q_ref(j) + offset(rng);
    for (Eigen::Index j = 0; j < n; ++j) s.qd(j) = box.velocity > 0 ? velocity(rng) : 0.0;
    for (Eigen::Index j = 0; j < n; ++j) {
      const double lo = lower(j) + box.limit_margin, hi = upper(j) - box.limit_margin;
      if (std::isfinite(lower(j)) && s.q(j) < lo) s.q(j) = lo;
      if (std::isfinite(upper(j)) && s.q(j) > hi) s.q(j) = hi;
    }
  }
  return starts;
}

}  // namespace hitrack
