#pragma once
// The data of a run's 3D replay (replay.json, format "hitrack-replay-1",
// docs/replay.md): the URDF the browser renders, q(t) decimated to at most
// a few thousand samples (every step where a rank or a gate changes is kept,
// with the one before it), the desired joint motion q_d(t) where the stack
// has one, the executed and desired end-effector positions, per-task error
// norms, ranks and gate coefficients, τ, the events (rank changes, gate
// switches, an early stop) and forward-kinematics checks: the tip's pose that
// this library's model computes at a few sample times, against which the
// browser's rendering of the URDF is tested. Numbers are written with full
// double precision.
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "hitrack/io/scenario.hpp"
#include "hitrack/io/scenario_run.hpp"

namespace hitrack {

/// The URDF of a planar arm (revolute joints about z, link k from joint k
/// along its x axis, a fixed `ee` link at the tip, cylinder visuals), with the
/// link and frame names of PlanarArm and its masses and inertias about z (the
/// moments about x and y, which planar motion never excites, equal to that
/// about z).
/// @param parameters  the arm.
/// @param name        the robot's name.
/// @setup
std::string planar_arm_urdf(const PlanarArmParameters& parameters, const std::string& name);

/// Collects a run's replay data step by step (a simulator observer) and
/// writes replay.json.
class ReplayRecorder {
 public:
  /// At most this many samples of q(t) (plus the steps around events).
  static constexpr int kMaxSamples = 1000;
  /// @param scenario  the scenario of the run (it must outlive the recorder).
  /// @throws ScenarioError if the robot's URDF cannot be read.
  /// @setup
  explicit ReplayRecorder(const Scenario& scenario);
  ~ReplayRecorder();
  ReplayRecorder(const ReplayRecorder&) = delete;
  ReplayRecorder& operator=(const ReplayRecorder&) = delete;
  /// The step at t (allocates: for the command-line tool's runs, not a control loop).
  void record(double t, const Eigen::VectorXd& q, const TrackingController& controller);
  /// Writes replay.json.
  /// @param file     the file to write.
  /// @param outcome  the run's outcome (for the stop event).
  /// @throws std::runtime_error if it cannot be written.
  void write(const std::filesystem::path& file, const RunOutcome& outcome) const;

 private:
  struct Step {
    double t;
    Eigen::VectorXd q, tau;
    std::vector<double> error, gate;  // per task; gate NaN where not gated
    std::vector<int> rank;
  };
  std::vector<int> sample_indices() const;

  const Scenario& scenario_;
  std::string urdf_, base_, tip_;
  std::unique_ptr<RobotModel> kinematics_;  // for the tip's pose at the samples
  int tip_frame_ = -1;
  std::shared_ptr<Reference> joint_reference_;  // q_d(t), or null
  std::vector<std::string> task_names_, task_types_;
  std::vector<int> task_dims_;
  std::vector<Step> steps_;
};

}  // namespace hitrack
