#pragma once
// Internal: the MuJoCo side shared by MujocoPlant and MujocoModelEvaluator.

#include <memory>
#include <string>
#include <vector>

#include <mujoco/mujoco.h>

#include "hitrack/sim/mujoco_model.hpp"

namespace hitrack::detail {

struct MjModelDeleter {
  void operator()(mjModel* m) const { mj_deleteModel(m); }
};
struct MjDataDeleter {
  void operator()(mjData* d) const { mj_deleteData(d); }
};
using MjModelPtr = std::unique_ptr<mjModel, MjModelDeleter>;
using MjDataPtr = std::unique_ptr<mjData, MjDataDeleter>;

struct PreparedUrdf {
  std::string xml;
  /// Compiler attributes the URDF's own <mujoco> block sets (names only).
  std::vector<std::string> user_compiler_attributes;
};
PreparedUrdf prepare_urdf(const std::string& urdf_xml, const MujocoOptions& options,
                          const std::string& source);

struct LoadedMujoco {
  MjModelPtr model;
  std::vector<std::string> user_compiler_attributes;
};
/// Reads, adjusts and compiles the URDF at `urdf_path`, then applies `options`.
/// Throws std::runtime_error (unreadable file) or std::invalid_argument (MuJoCo's
/// compiler error, with hints), both naming the file.
LoadedMujoco load_urdf(const std::string& urdf_path, const MujocoOptions& options);
/// The same from the URDF's text; `urdf_path` names it in messages, and its
/// folder serves relative mesh paths.
LoadedMujoco load_urdf_text(const std::string& urdf_xml, const std::string& urdf_path,
                            const MujocoOptions& options);

/// Where MuJoCo keeps each of the model's joints.
struct JointAddress {
  int joint = -1;  // MuJoCo joint id
  int qpos = -1;   // m->jnt_qposadr
  int dof = -1;    // m->jnt_dofadr
};
/// Maps `joint_names` (the model's order) to MuJoCo; throws std::invalid_argument,
/// naming `source`, if a joint is missing, is not a hinge or slide, or MuJoCo has
/// degrees of freedom that the list lacks.
std::vector<JointAddress> map_joints(const mjModel* m, const std::vector<std::string>& joint_names,
                                     const std::string& source);

}  // namespace hitrack::detail
