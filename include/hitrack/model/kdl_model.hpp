#pragma once
// RobotModel backend for a serial chain described in URDF.
//
// urdfdom parses the file; the links from a `base` link down to a `tip` link
// become an Orocos KDL chain (one segment per link, fixed links included), and
// KDL evaluates the dynamics (3):
//
//   M(q)       composite rigid body algorithm (KDL::ChainDynParam::JntToMass)
//   c(q, v)    = C(q, v) v, recursive Newton–Euler with zero gravity and q̈ = 0
//   g(q)       recursive Newton–Euler with gravity and q̇ = q̈ = 0
//
// C is the Christoffel matrix, C_ik = Σ_j Γ_ijk q̇_j with the Christoffel symbols
// Γ_ijk = ½(∂M_ik/∂q_j + ∂M_ij/∂q_k − ∂M_jk/∂q_i), so Ṁ = C + Cᵀ. Since c(q, v)
// is the quadratic form Σ_jk Γ_ijk v_j v_k, its polarisation gives C column by
// column from Newton–Euler passes alone:
//
//   C(q, q̇) e_k = [c(q, q̇ + s e_k) − c(q, q̇ − s e_k)] / (4 s),   s = ‖q̇‖∞
//
// (2n passes; exact for a quadratic form, s only balances the rounding).
//
// Frames: every link of the chain, by its URDF name, `base` included, is a
// native frame; links fixed to a chain link but off the chain (sensor frames,
// links beyond the tip) are added as fixed frames on it. Their mass is lumped
// into that chain link, so the dynamics equal those of the whole URDF tree.
// Poses, Jacobians (linear rows first) and J̇ are in the base frame ("world"),
// computed in one forward pass per update:
//   revolute joint j with world axis z_j through o_j, frame origin p:
//     J_j = [z_j × (p − o_j); z_j],  J̇_j = [ż_j × (p − o_j) + z_j × (ṗ − ȯ_j); ż_j]
//   prismatic:  J_j = [z_j; 0],  J̇_j = [ż_j; 0],   with ż_j = ω_parent × z_j.
// update_kinematics() runs this forward pass alone (no KDL solver calls).
//
// Payload (RobotModel::set_payload()): the segment of the payload's frame gets
// its own inertia ⊕ the payload (combine_rigid_bodies(), link frame) in place
// of its own, in the chain the KDL solvers read. KDL allows this at run time
// without rebuilding anything: ChainDynParam and ChainIdSolver_RNE keep a
// reference to the chain (not a copy) and read Segment::getInertia() at every
// call, and Segment::setInertia() copies ten doubles. link_inertias() keeps
// the nominal values.
//
// Setup (construction) throws std::invalid_argument (bad content) or
// std::runtime_error (unreadable file) with a message that starts with the file
// name and says what is wrong. update() allocates nothing.
//
// Why not kdl_parser: Debian's kdl_parserConfig.cmake find_package()s `urdf`,
// which pulls pluginlib and ament_cmake_core, whose configure step needs the
// ROS Python package ament_package and fails on a plain Debian machine. The
// part of kdl_parser used here (URDF joint/link → KDL joint/segment, inertia
// rotated into the link frame) is small and is redone in kdl_model.cpp, which
// also lets us reject what kdl_parser silently changes (floating/planar joints
// turned fixed, moving side branches dropped, massless moving links).

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "hitrack/model/robot_model.hpp"

namespace hitrack {

/// The rigid-body inertia of one chain link (its own plus that of the links fixed
/// to it off the chain), in the link frame.
struct LinkInertia {
  std::string link;
  double mass = 0.0;                                      // kg
  Eigen::Vector3d com = Eigen::Vector3d::Zero();          // m, link frame
  Eigen::Matrix3d inertia_com = Eigen::Matrix3d::Zero();  // kg m², about com, link axes
};

class KdlModel final : public RobotModel {
 public:
  /// Reads `urdf_path` and builds the chain from link `base` to link `tip`.
  /// @param urdf_path  the URDF file.
  /// @param base, tip  link names: the chain runs from `base` to `tip`.
  /// @param gravity    gravitational acceleration in the base frame, m/s².
  /// @throws std::runtime_error if the file cannot be read; std::invalid_argument
  ///         naming the file for content that is not a serial chain with
  ///         valid joints and inertias.
  /// @setup
  KdlModel(const std::string& urdf_path, const std::string& base, const std::string& tip,
           const Eigen::Vector3d& gravity = Eigen::Vector3d(0, 0, -9.81));
  /// The same from URDF text; `source_name` stands for the file in messages.
  static KdlModel from_string(const std::string& urdf_xml, const std::string& base,
                              const std::string& tip,
                              const Eigen::Vector3d& gravity = Eigen::Vector3d(0, 0, -9.81),
                              const std::string& source_name = "<urdf string>");
  ~KdlModel() override;

  std::string backend() const override { return "kdl"; }
  std::unique_ptr<RobotModel> clone() const override;
  /// True: set_payload() adds the payload to the segment carrying the frame.
  bool supports_payload() const override { return true; }

  /// The file name (or source name) the model was read from.
  const std::string& source() const;
  const std::string& base_link() const;
  const std::string& tip_link() const;
  /// Gravity in the base frame, m/s².
  const Eigen::Vector3d& gravity_vector() const;
  /// The chain's links from base to tip (base first; fixed links included).
  const std::vector<std::string>& chain_links() const;
  /// Inertia of every chain link after base (size chain_links().size() − 1),
  /// nominal (without a payload).
  const std::vector<LinkInertia>& link_inertias() const;
  /// Throws std::invalid_argument, naming the file, the chain and its joints, if
  /// `size` (the length of, e.g., a scenario's initial state, described by
  /// `what`) differs from dof().
  void check_state_size(Eigen::Index size, const std::string& what) const;

 protected:
  void compute_dynamics(const Eigen::Ref<const Eigen::VectorXd>& q,
                        const Eigen::Ref<const Eigen::VectorXd>& qd) override;
  void compute_kinematics(const Eigen::Ref<const Eigen::VectorXd>& q,
                          const Eigen::Ref<const Eigen::VectorXd>& qd) override;
  void compute_native_frame(int native_index, FrameKinematics& out) override;
  PayloadStatus attach_payload(int native_index, const Payload& payload) override;
  void detach_payload() override;

 private:
  struct Impl;
  explicit KdlModel(std::unique_ptr<Impl> impl);
  KdlModel(const KdlModel& other);
  std::unique_ptr<Impl> impl_;
};

}  // namespace hitrack
