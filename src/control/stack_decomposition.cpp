#include "hitrack/control/stack_decomposition.hpp"

#include <limits>
#include <stdexcept>

namespace hitrack {

void StackDecomposition::resize(int m, int n, int tasks) {
  jbar.setZero(m, n);
  jbar_pinv.setZero(n, m);
  jbar_pinv_dot.setZero(n, m);
  Pi.setZero(m, m);
  Pi_dot.setZero(m, m);
  ranks.assign(tasks, 0);
  smallest_retained.assign(tasks, std::numeric_limits<double>::infinity());
  largest_discarded.assign(tasks, 0.0);
  total_rank = 0;
  rank_one.assign(tasks, 0);
  rank_one_joint.setZero(n, 2 * tasks);
  rank_one_task.setZero(m, 4);
  joint_space.assign(tasks, 0);
}

StackLayout::StackLayout(std::vector<int> d) : dims(std::move(d)) {
  if (dims.empty()) throw std::invalid_argument("the task stack is empty");
  for (std::size_t i = 0; i < dims.size(); ++i) {
    if (dims[i] < 1)
      throw std::invalid_argument("task " + std::to_string(i + 1) + " has dimension " +
                                  std::to_string(dims[i]) + ", expected >= 1");
    offsets.push_back(total);
    total += dims[i];
  }
}

void form_transformation(const StackLayout& layout, const Eigen::Ref<const Eigen::MatrixXd>& J,
                         const Eigen::Ref<const Eigen::MatrixXd>& Jdot, const StackDecomposition& d,
                         Eigen::MatrixXd& T, Eigen::MatrixXd& T_dot) {
  const int m = layout.total;
  T.noalias() = J * d.jbar_pinv;
  T_dot.noalias() = Jdot * d.jbar_pinv;
  T_dot.noalias() += J * d.jbar_pinv_dot;
  for (int i = 0; i < layout.count(); ++i) {
    const int o = layout.offsets[i], mi = layout.dims[i];
    T.block(o, o, mi, m - o).setZero();
    T.block(o, o, mi, mi).setIdentity();
    T_dot.block(o, o, mi, m - o).setZero();
  }
}

TaskSpaceDecomposition::TaskSpaceDecomposition(int dof, StackLayout layout)
    : dof_(dof), layout_(std::move(layout)) {
  if (dof < 1) throw std::invalid_argument("the model must have at least one joint");
  result_.resize(layout_.total, dof, layout_.count());
}

TaskSpaceDecomposition::~TaskSpaceDecomposition() = default;

}  // namespace hitrack
