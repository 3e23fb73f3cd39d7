#include "hitrack/control/hierarchy.hpp"

#include <stdexcept>
#include <string>

#include "hierarchy_kernel.hpp"

namespace hitrack {

Hierarchy::Hierarchy(int dof, StackLayout layout, double threshold, Kernel kernel)
    : TaskSpaceDecomposition(dof, std::move(layout)), threshold_(threshold) {
  if (!(threshold >= 0.0))
    throw std::invalid_argument("the SVD threshold must be >= 0, got " + std::to_string(threshold));
  kernel_ = detail::make_hierarchy_kernel(dof_, layout_, threshold, kernel == Kernel::automatic);
}

Hierarchy::~Hierarchy() = default;

bool Hierarchy::compute(const Eigen::Ref<const Eigen::MatrixXd>& M,
                        const Eigen::Ref<const Eigen::MatrixXd>& Mdot,
                        const Eigen::Ref<const Eigen::MatrixXd>& J,
                        const Eigen::Ref<const Eigen::MatrixXd>& Jdot) {
  return kernel_->compute(M, Mdot, J, Jdot, result_);
}

Eigen::MatrixXd Hierarchy::projector(int i) const { return kernel_->projector(i); }
Eigen::MatrixXd Hierarchy::projector_dot(int i) const { return kernel_->projector_dot(i); }
void Hierarchy::jbar_dot(Eigen::Ref<Eigen::MatrixXd> out) const { kernel_->jbar_dot(result_, out); }
int Hierarchy::decomposed_tasks() const { return kernel_->decomposed; }
int Hierarchy::factored_tasks() const { return kernel_->factored; }
int Hierarchy::spent_tasks() const { return kernel_->spent; }
int Hierarchy::compiled_dof() const { return kernel_->compiled_dof(); }

}  // namespace hitrack
