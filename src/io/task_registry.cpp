#include "task_registry.hpp"

#include <stdexcept>

#include "hitrack/tasks/joint_task.hpp"
#include "hitrack/tasks/position_task.hpp"

namespace hitrack::detail {

namespace {

// Reports a constructor's std::invalid_argument at the task's key path.
template <typename Build>
std::unique_ptr<Task> reporting(const YamlValue& params, Build&& build) {
  try {
    return build();
  } catch (const std::invalid_argument& e) {
    params.fail(e.what());
  }
}

// `components`: world axes as names (x, y, z) or indices (0, 1, 2).
std::vector<int> read_components(const YamlValue& list) {
  list.require_sequence(-1, "a list of axes (x, y, z)");
  std::vector<int> axes;
  for (int i = 0; i < list.size(); ++i) {
    const YamlValue item = list.element(i);
    const std::string s = item.text();
    if (s == "x" || s == "0")
      axes.push_back(0);
    else if (s == "y" || s == "1")
      axes.push_back(1);
    else if (s == "z" || s == "2")
      axes.push_back(2);
    else
      item.fail("expected an axis x, y or z (or 0, 1, 2), got " + item.describe());
  }
  return axes;
}

std::unique_ptr<Task> build_position(const std::string& name, const YamlValue& params,
                                     RobotModel& model) {
  const std::string frame = params.get("frame").text();
  if (!model.has_frame(frame)) {
    std::vector<std::string> known;
    for (int i = 0; i < model.frame_count(); ++i) known.push_back(model.frame_name(i));
    params.get("frame").fail("unknown frame '" + frame + "' (the model has " + quoted_list(known) +
                             ")");
  }
  std::vector<int> components{0, 1, 2};
  if (auto c = params.find("components")) components = read_components(*c);
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();
  if (auto o = params.find("offset")) offset = o->vector(3);
  return reporting(params, [&] {
    return std::make_unique<PositionTask>(name, model, frame, components, offset);
  });
}

std::unique_ptr<Task> build_joint(const std::string& name, const YamlValue& params,
                                  RobotModel& model) {
  if (auto j = params.find("joints")) {
    std::vector<int> joints = read_joint_list(*j, model);
    return reporting(params, [&] { return std::make_unique<JointTask>(name, model, joints); });
  }
  return reporting(params, [&] { return std::make_unique<JointTask>(name, model); });
}

}  // namespace

std::vector<int> read_joint_list(const YamlValue& list, const RobotModel& model) {
  list.require_sequence(-1, "a list of joint indices (0-based) or joint names");
  std::vector<int> joints;
  for (int i = 0; i < list.size(); ++i) {
    const YamlValue item = list.element(i);
    const std::string s = item.text();
    int index = -1;
    for (int j = 0; j < model.dof(); ++j)
      if (model.joint_names()[j] == s) index = j;
    if (index < 0) {
      try {
        index = item.integer();
      } catch (const std::exception&) {
        item.fail("expected a joint index 0.." + std::to_string(model.dof() - 1) +
                  " or a joint name (" + quoted_list(model.joint_names()) + "), got " +
                  item.describe());
      }
      if (index < 0 || index >= model.dof())
        item.fail("expected a joint index 0.." + std::to_string(model.dof() - 1) + ", got " +
                  item.describe());
    }
    for (int previous : joints)
      if (previous == index) item.fail("joint " + item.describe() + " is listed twice");
    joints.push_back(index);
  }
  return joints;
}

const std::vector<std::string>& common_task_keys() {
  static const std::vector<std::string> keys{"name", "type", "reference", "gains"};
  return keys;
}

const std::map<std::string, TaskType>& task_types() {
  static const std::map<std::string, TaskType> types{
      {"position", {{"frame", "components", "offset"}, &build_position}},
      {"joint", {{"joints"}, &build_joint}},
  };
  return types;
}

}  // namespace hitrack::detail
