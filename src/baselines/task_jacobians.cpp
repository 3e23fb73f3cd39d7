#include "hitrack/baselines/task_jacobians.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace hitrack {

TaskJacobians::TaskJacobians(int dof, StackLayout layout, double band)
    : TaskSpaceDecomposition(dof, std::move(layout)), band_(band), llt_(dof), stacked_(dof) {
  int largest = 1;
  for (int d : layout_.dims) {
    gram_.emplace_back(d);
    largest = std::max(largest, d);
  }
  K_.setZero(largest, largest);
  W_.setZero(dof, dof);
  JW_.setZero(largest, dof);
  H_.setZero(dof, dof);
  result_.Pi.setIdentity();
}

bool TaskJacobians::compute(const Eigen::Ref<const Eigen::MatrixXd>& M,
                            const Eigen::Ref<const Eigen::MatrixXd>& /*Mdot*/,
                            const Eigen::Ref<const Eigen::MatrixXd>& J,
                            const Eigen::Ref<const Eigen::MatrixXd>& /*Jdot*/) {
  StackDecomposition& out = result_;
  out.jbar = J;
  llt_.compute(M);
  if (llt_.info() != Eigen::Success || !M.allFinite()) return false;
  W_.setIdentity();
  llt_.solveInPlace(W_);  // M⁻¹
  for (int i = 0; i < layout_.count(); ++i) {
    const int o = layout_.offsets[i], mi = layout_.dims[i];
    auto K = K_.topLeftCorner(mi, mi);
    auto JW = JW_.topRows(mi);
    JW.noalias() = J.middleRows(o, mi) * W_;
    K.noalias() = JW * J.middleRows(o, mi).transpose();  // (J_i R⁻¹)(J_i R⁻¹)ᵀ
    TruncatedGramPinv& gram = gram_[i];
    gram.decompose(K);
    const Eigen::VectorXd& mu = gram.eigenvalues();
    const double floor = 1e-12 * std::max(mu.size() ? mu(0) : 0.0, 0.0);
    int rank = 0;
    double retained = std::numeric_limits<double>::infinity(), discarded = 0.0;
    for (int a = 0; a < mi; ++a) {
      if (!(mu(a) > floor)) continue;
      ++rank;
      const double sigma = std::sqrt(mu(a));
      if (sigma > band_)
        retained = std::min(retained, sigma);
      else
        discarded = std::max(discarded, sigma);
    }
    out.ranks[i] = rank;
    out.smallest_retained[i] = retained;
    out.largest_discarded[i] = discarded;
  }
  H_.noalias() = J.transpose() * J;
  stacked_.compute(H_, Eigen::EigenvaluesOnly);
  const auto& mu = stacked_.eigenvalues();  // ascending
  const double floor = 1e-12 * std::max(mu(dof_ - 1), 0.0);
  out.total_rank = 0;
  for (int a = 0; a < dof_; ++a) out.total_rank += mu(a) > floor ? 1 : 0;
  return true;
}

}  // namespace hitrack
