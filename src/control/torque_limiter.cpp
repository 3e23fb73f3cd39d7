#include "hitrack/control/torque_limiter.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "hitrack/common/assert.hpp"
#include "hitrack/common/enum_names.hpp"

namespace hitrack {

namespace {
constexpr EnumName<TorqueLimitMode> kModeNames[] = {{TorqueLimitMode::off, "off"},
                                                    {TorqueLimitMode::clip, "clip"},
                                                    {TorqueLimitMode::scale, "scale"}};
}  // namespace

const char* to_string(TorqueLimitMode mode) { return enum_name(mode, kModeNames); }

TorqueLimitMode torque_limit_mode_from_string(const std::string& name) {
  if (auto mode = enum_from_name(name, kModeNames)) return *mode;
  throw std::invalid_argument("unknown torque limit mode '" + name + "' (expected " +
                              enum_name_list(kModeNames) + ")");
}

TorqueLimiter::TorqueLimiter(Eigen::VectorXd limits, TorqueLimitMode mode, StackLayout layout)
    : limits_(std::move(limits)), mode_(mode), layout_(std::move(layout)) {
  for (int j = 0; j < limits_.size(); ++j)
    if (!(limits_(j) > 0.0))
      throw std::invalid_argument("torque limit of joint " + std::to_string(j) +
                                  " must be > 0 (+inf for none), got " +
                                  std::to_string(limits_(j)));
  scales_.setOnes(layout_.count());
  base_.setZero(limits_.size());
  share_.setZero(limits_.size());
}

const TorqueLimitReport& TorqueLimiter::apply(const Eigen::VectorXd& g, const Eigen::MatrixXd& jbar,
                                              const Eigen::VectorXd& f,
                                              Eigen::Ref<Eigen::VectorXd> tau) {
  return limit(g, tau, [&](int i, Eigen::VectorXd& share) {
    const int o = layout_.offsets[i], mi = layout_.dims[i];
    share.noalias() = jbar.middleRows(o, mi).transpose() * f.segment(o, mi);
  });
}

const TorqueLimitReport& TorqueLimiter::apply_shares(const Eigen::VectorXd& base,
                                                     const Eigen::MatrixXd& shares,
                                                     Eigen::Ref<Eigen::VectorXd> tau) {
  return limit(base, tau, [&](int i, Eigen::VectorXd& share) { share = shares.col(i); });
}

const TorqueLimitReport& TorqueLimiter::apply_clip(Eigen::Ref<Eigen::VectorXd> tau) {
  HITRACK_ASSERT(mode_ != TorqueLimitMode::scale);
  return limit(base_, tau, [](int, Eigen::VectorXd&) {});
}

template <class ShareOf>
const TorqueLimitReport& TorqueLimiter::limit(const Eigen::VectorXd& base,
                                              Eigen::Ref<Eigen::VectorXd> tau, ShareOf&& share_of) {
  report_ = TorqueLimitReport{};
  scales_.setOnes();
  if (mode_ == TorqueLimitMode::off) return report_;
  const int n = static_cast<int>(limits_.size());
  for (int j = 0; j < n; ++j)
    report_.excess = std::max(report_.excess, std::abs(tau(j)) - limits_(j));
  report_.exceeded = report_.excess > 0.0;
  if (!report_.exceeded) {
    report_.excess = 0.0;
    return report_;
  }
  if (mode_ == TorqueLimitMode::scale) {
    // top down: each share as large as the limits left by the shares above
    // allow; a joint already beyond its limit (the base alone) may only come back
    base_ = base;
    for (int i = 0; i < layout_.count(); ++i) {
      share_of(i, share_);
      double s = 1.0;
      for (int j = 0; j < n; ++j) {
        const double c = share_(j);
        if (c == 0.0) continue;
        // the edges the share may reach: the limits, or where base already
        // is if it is beyond one (it may only come back from there)
        const double upper = std::max(limits_(j), base_(j)),
                     lower = std::min(-limits_(j), base_(j));
        const double edge = c > 0.0 ? upper - base_(j) : lower - base_(j);  // base + s c = edge
        s = std::min(s, std::max(0.0, edge / c));
      }
      scales_(i) = s;
      if (s < 1.0 && report_.first_scaled_level < 0) {
        report_.first_scaled_level = i;
        report_.first_scale = s;
      }
      base_ += s * share_;
    }
    tau = base_;
  }
  for (int j = 0; j < n; ++j) {
    if (std::abs(tau(j)) > limits_(j)) {
      tau(j) = std::copysign(limits_(j), tau(j));
      ++report_.clipped_joints;
    }
  }
  return report_;
}

}  // namespace hitrack
