// An outside project using the installed library: one proposed-controller step
// on a planar arm, printed.
#include <iostream>
#include <memory>

#include <hitrack/control/controller.hpp>
#include <hitrack/model/planar_arm.hpp>
#include <hitrack/reference/reference.hpp>
#include <hitrack/tasks/joint_task.hpp>

int main() {
  hitrack::PlanarArmParameters p;
  p.links.resize(2);
  auto model = std::make_shared<hitrack::PlanarArm>(p);
  std::vector<hitrack::StackEntry> stack;
  auto joints = std::make_shared<hitrack::JointTask>("posture", *model);
  stack.push_back({joints, std::make_shared<hitrack::ConstantReference>(Eigen::Vector2d(0.1, 0.2)),
                   hitrack::TaskGains::defaults(2)});
  auto controller = hitrack::make_hierarchical_tracker(model, std::move(stack));
  Eigen::VectorXd tau(2);
  const auto status = controller->step(0.0, Eigen::Vector2d(0, 0), Eigen::Vector2d(0, 0), tau);
  std::cout << hitrack::to_string(status) << " " << tau.transpose() << "\n";
  return hitrack::usable(status) && tau.allFinite() ? 0 : 1;
}
