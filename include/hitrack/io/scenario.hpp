#pragma once
// A scenario file (YAML) loaded into everything a run needs: the robot model,
// the task stack with references and gains, the controller settings, the
// initial state and the simulation settings. docs/scenarios.md describes the
// format; scenarios/fig4*.yaml are the paper's first experiment.
//
// Loading validates the whole file before anything runs or is written: every
// key is checked (unknown keys are errors, so typos do not pass silently), and
// the controller and plant are built once as a trial. Every problem is reported
// as a ScenarioError naming the file, the key path (e.g.
// `stack[1].reference.waypoints[2]`) and what was expected versus given.

#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "hitrack/controller.hpp"
#include "hitrack/model/planar_arm.hpp"
#include "hitrack/model/robot_model.hpp"
#include "hitrack/reference/waypoint_trajectory.hpp"
#include "hitrack/sim/mujoco_model.hpp"
#include "hitrack/sim/plant.hpp"
#include "hitrack/sim/simulator.hpp"

namespace hitrack {

/// A scenario that cannot be loaded. what() = "<file>: <key path>: <message>".
class ScenarioError : public std::runtime_error {
 public:
  ScenarioError(std::string file, std::string key_path, std::string message);
  const std::string& file() const { return file_; }
  /// e.g. "stack[1].reference.waypoints[2]"; empty for the whole document.
  const std::string& key_path() const { return key_path_; }
  /// The message without file and key path.
  const std::string& message() const { return message_; }

 private:
  std::string file_, key_path_, message_;
};

enum class PlantKind { Model /* ModelPlant: the controller's model */, Mujoco };
const char* to_string(PlantKind plant);

/// What the robot model was built from (kept for summaries and plots).
struct RobotDescription {
  enum class Kind { Planar, Urdf };
  Kind kind = Kind::Planar;
  PlanarArmParameters planar;                // Kind::Planar
  std::string urdf_path;                     // Kind::Urdf, absolute
  std::string base, tip;                     // Kind::Urdf
  Eigen::Vector3d gravity{0.0, 0.0, -9.81};  // Kind::Urdf (world frame)
};

struct Scenario {
  /// The file name without extension, unless the file sets `name`.
  std::string name;
  std::string description;
  /// The file it was loaded from ("<string>" for parse_scenario without a name).
  std::string source;

  RobotDescription robot;
  /// The model the tasks were built on (frames requested). make_controller()
  /// clones it, so one Scenario can be run any number of times.
  std::shared_ptr<RobotModel> model;
  /// Tasks in priority order, each with its reference and gains.
  std::vector<StackEntry> stack;
  /// Per task, how its reference was declared, e.g. "mapped from trajectory 'qd'".
  std::vector<std::string> reference_descriptions;
  /// Joint trajectories declared under `trajectories`, by name.
  std::map<std::string, std::shared_ptr<WaypointTrajectory>> trajectories;

  /// "hierarchical" (the proposed controller) or "dietrich_ott" (the baseline of [13]).
  std::string controller = "hierarchical";
  ControllerSettings controller_settings;

  Eigen::VectorXd q0, qd0;  // n
  Integrator integrator = Integrator::Euler;
  PlantKind plant = PlantKind::Model;
  /// For plant: mujoco (contacts, joint limits, joint damping/friction; all off by default).
  MujocoOptions mujoco_options;
  SimulationSettings simulation;

  /// Setup remarks that are not errors (e.g. m < n: some DoF are not controlled).
  std::vector<std::string> warnings;

  int dof() const { return model ? model->dof() : 0; }
  /// m = Σ m_i.
  int task_dimension() const;
};

/// The controller names make_controller() accepts.
const std::vector<std::string>& controller_names();

/// Loads and validates a scenario file. Relative paths inside it (URDF files)
/// are resolved against the file's directory. Throws ScenarioError.
Scenario load_scenario(const std::string& path);

/// The same from YAML text; `source_name` is used in messages and as the
/// default scenario name, `base_directory` to resolve relative paths.
Scenario parse_scenario(const std::string& yaml_text, const std::string& source_name = "<string>",
                        const std::string& base_directory = ".");

/// A fresh controller for the scenario, on a clone of its model and tasks
/// (references are shared: controllers of one Scenario run in one thread).
/// `controller_override` replaces the scenario's controller name if non-empty.
/// Throws ScenarioError (key path "controller") if it cannot be built, e.g. the
/// [13] baseline for a stack with m ≠ n.
std::unique_ptr<TrackingController> make_controller(const Scenario& scenario,
                                                    const std::string& controller_override = "");

/// A plant reset to (q0, q̇0). Throws ScenarioError if it cannot be built.
std::unique_ptr<Plant> make_plant(const Scenario& scenario);

}  // namespace hitrack
