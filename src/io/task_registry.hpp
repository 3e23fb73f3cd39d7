#pragma once
// Task types a scenario file can name in `stack[i].type`, each with the keys it
// reads and the function that builds it. Adding a type = one builder function
// and one entry in task_types() (src/io/task_registry.cpp).
//
// A builder reads only its own parameters from `params` (the task's map); the
// keys every task has (name, type, reference, gains) are handled by the loader,
// which also rejects keys that are neither common nor listed for the type.

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "hitrack/model/robot_model.hpp"
#include "hitrack/reference/reference.hpp"
#include "hitrack/tasks/task.hpp"
#include "yaml_value.hpp"

namespace hitrack::detail {

/// What a builder may need besides its own parameters: tasks that contain
/// other tasks (a gated chart, its signal task) and tasks whose gate reads a
/// desired signal (a reference declared like a stack entry's `reference`).
struct TaskBuildContext {
  /// Builds a task from a nested entry (a map with `type` and its parameters).
  std::function<std::unique_ptr<Task>(const std::string& name, const YamlValue& entry)> task;
  /// Reads a reference for `task` from a node such as `{mapped: qd}`.
  std::function<std::shared_ptr<Reference>(const YamlValue& node, const Task& task)> reference;
};

using TaskBuilder =
    std::function<std::unique_ptr<Task>(const std::string& name, const YamlValue& params,
                                        RobotModel& model, const TaskBuildContext& context)>;

struct TaskType {
  /// Keys of the task's map this type reads, besides the common ones.
  std::vector<std::string> parameter_keys;
  TaskBuilder build;
};

/// The registry, by type name (sorted, so messages list types alphabetically).
const std::map<std::string, TaskType>& task_types();

/// Keys every task entry may have.
const std::vector<std::string>& common_task_keys();

/// Builds the task of `entry` (its `type` looked up in task_types()), after
/// checking that its keys are `type`, the type's parameter keys or
/// `other_keys` (read by the caller). Throws ScenarioError.
std::unique_ptr<Task> build_task(const std::string& name, const YamlValue& entry, RobotModel& model,
                                 const TaskBuildContext& context,
                                 const std::vector<std::string>& other_keys);

/// Joint indices from a list of 0-based indices or joint names (shared by
/// builders that take a joint subset).
std::vector<int> read_joint_list(const YamlValue& list, const RobotModel& model);

}  // namespace hitrack::detail
