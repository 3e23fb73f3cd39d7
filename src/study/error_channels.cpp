#include "hitrack/study/error_channels.hpp"

#include "hitrack/io/scenario_run.hpp"

namespace hitrack {

ErrorChannels::ErrorChannels(const Scenario& scenario, const TrackingController& controller,
                             bool true_state)
    : scenario_(scenario) {
  if (scenario.metrics.enabled) {
    names_ = {"e_O", "e_p"};
    if (scenario.metrics.posture_task >= 0) names_.push_back("e_q");
    deciding_.assign(names_.size(), true);
  }
  first_task_ = static_cast<int>(names_.size());
  int largest = 0;
  for (const StackEntry& e : controller.stack()) {
    names_.push_back(e.task->name());
    deciding_.push_back(!scenario.metrics.enabled);
    largest = std::max(largest, e.task->dim());
  }
  if (true_state) {
    model_ = controller.model().clone();
    for (const StackEntry& e : controller.stack()) tasks_.push_back(e.task->clone());
  }
  values_.setZero(static_cast<Eigen::Index>(names_.size()));
  error_.setZero(largest);
}

void ErrorChannels::evaluate(double t, const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                             const TrackingController& controller) {
  const ControllerDiagnostics& d = controller.diagnostics();
  const StackLayout& layout = controller.layout();
  if (model_) model_->update_kinematics(q, qd);
  const RobotModel& model = model_ ? *model_ : controller.model();
  int c = 0;
  if (scenario_.metrics.enabled) {
    const Eigen::Vector3d e =
        chart_free_errors(scenario_.metrics, model, t, q, controller, desired_);
    values_(c++) = e(0);
    values_(c++) = e(1);
    if (scenario_.metrics.posture_task >= 0) values_(c++) = e(2);
  }
  for (std::size_t i = 0; i < controller.stack().size(); ++i, ++c) {
    const int offset = layout.offsets[i], dim = controller.stack()[i].task->dim();
    if (!model_) {
      values_(c) = d.error.segment(offset, dim).norm();
      continue;
    }
    Task& task = *tasks_[i];
    task.update(model, t);
    auto e = error_.head(dim);
    task.difference(task.value(), d.x_desired.segment(offset, dim), e);
    values_(c) = e.norm();
  }
}

}  // namespace hitrack
