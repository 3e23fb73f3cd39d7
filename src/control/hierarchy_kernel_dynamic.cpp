// The run-time-size hierarchy kernel, for any number of joints.
#include "hierarchy_kernel.hpp"

namespace hitrack::detail {

template class HierarchyKernel<Eigen::Dynamic>;

}  // namespace hitrack::detail
