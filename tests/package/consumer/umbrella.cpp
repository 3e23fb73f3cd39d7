// A program written against hitrack 0.1: the umbrella target, the control
// headers at their old (deprecated, forwarding) paths, a URDF model.
#define HITRACK_NO_DEPRECATED_HEADER_WARNINGS
#include <iostream>
#include <memory>

#include <hitrack/controller.hpp>
#include <hitrack/model/native_model.hpp>
#include <hitrack/reference/reference.hpp>
#include <hitrack/tasks/joint_task.hpp>

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: consumer_umbrella ROBOT.urdf\n";
    return 2;
  }
  auto model = std::make_shared<hitrack::NativeModel>(argv[1], "base", "ee");
  const int n = model->dof();
  std::vector<hitrack::StackEntry> stack;
  stack.push_back({std::make_shared<hitrack::JointTask>("posture", *model),
                   std::make_shared<hitrack::ConstantReference>(Eigen::VectorXd::Constant(n, 0.1)),
                   hitrack::TaskGains::defaults(n)});
  auto controller = hitrack::make_hierarchical_tracker(model, std::move(stack));
  Eigen::VectorXd tau(n);
  const auto status =
      controller->step(0.0, Eigen::VectorXd::Zero(n), Eigen::VectorXd::Zero(n), tau);
  std::cout << hitrack::to_string(status) << " " << tau.transpose() << "\n";
  return hitrack::usable(status) && tau.allFinite() ? 0 : 1;
}
