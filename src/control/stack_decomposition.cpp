#include "hitrack/stack_decomposition.hpp"

#include <limits>
#include <stdexcept>

namespace hitrack {

void StackDecomposition::resize(int m, int n, int tasks) {
  jbar.setZero(m, n);
  jbar_pinv.setZero(n, m);
  jbar_pinv_dot.setZero(n, m);
  T.setIdentity(m, m);
  T_dot.setZero(m, m);
  Pi.setZero(m, m);
  Pi_dot.setZero(m, m);
  ranks.assign(tasks, 0);
  smallest_retained.assign(tasks, std::numeric_limits<double>::infinity());
  largest_discarded.assign(tasks, 0.0);
  total_rank = 0;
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

TaskSpaceDecomposition::TaskSpaceDecomposition(int dof, StackLayout layout)
    : dof_(dof), layout_(std::move(layout)) {
  if (dof < 1) throw std::invalid_argument("the model must have at least one joint");
  result_.resize(layout_.total, dof, layout_.count());
}

TaskSpaceDecomposition::~TaskSpaceDecomposition() = default;

}  // namespace hitrack
