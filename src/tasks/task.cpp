#include "hitrack/tasks/task.hpp"

#include <stdexcept>

namespace hitrack {

Task::Task(std::string name, int dim, int dof)
    : value_(Eigen::VectorXd::Zero(dim)),
      jacobian_(Eigen::MatrixXd::Zero(dim, dof)),
      jacobian_dot_(Eigen::MatrixXd::Zero(dim, dof)),
      name_(std::move(name)) {
  if (dim < 1)
    throw std::invalid_argument("task '" + name_ + "': dimension must be >= 1, got " +
                                std::to_string(dim));
  if (dof < 1) throw std::invalid_argument("task '" + name_ + "': the model has no joints");
}

Task::~Task() = default;

void Task::difference(const Eigen::Ref<const Eigen::VectorXd>& x,
                      const Eigen::Ref<const Eigen::VectorXd>& xd,
                      Eigen::Ref<Eigen::VectorXd> out) const {
  out = x - xd;
}

}  // namespace hitrack
