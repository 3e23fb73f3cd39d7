// Hierarchy kernels compiled for the joint counts of common arms (6: UR-type
// arms; 7: KUKA iiwa, Franka Panda), and the choice between them and the
// run-time-size kernel. Each instantiation costs compile time and code size,
// so the list is short; any other n runs the run-time-size kernel.
#include "hierarchy_kernel.hpp"

namespace hitrack::detail {

extern template class HierarchyKernel<Eigen::Dynamic>;
template class HierarchyKernel<6>;
template class HierarchyKernel<7>;

std::unique_ptr<HierarchyKernelBase> make_hierarchy_kernel(int dof, const StackLayout& layout,
                                                           double threshold, bool allow_fixed) {
  if (allow_fixed) {
    if (dof == 6) return std::make_unique<HierarchyKernel<6>>(dof, layout, threshold);
    if (dof == 7) return std::make_unique<HierarchyKernel<7>>(dof, layout, threshold);
  }
  return std::make_unique<HierarchyKernel<Eigen::Dynamic>>(dof, layout, threshold);
}

}  // namespace hitrack::detail
