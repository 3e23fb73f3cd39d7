#pragma once
// RobotModel backend for a serial chain described in URDF, computed with
// hitrack's own spatial-vector algorithms (see spatial.hpp; notation and the
// composite-rigid-body algorithm after R. Featherstone, Rigid Body Dynamics
// Algorithms, Springer 2008, Ch. 2 and 6).
//
// The model: the links from `base` to `tip`, as in KdlModel (same joints in the
// same order, same names and limits, same frames, same rejected inputs). Each
// moving joint k = 1..n moves one rigid body: its child link together with the
// links fixed to it (the fixed chain links up to the next moving joint and the
// fixed links off the chain); their inertias are lumped into the body. Every
// chain link stays a frame on its body, the fixed links off the chain are
// frames on their chain link. Links fixed to the base carry no dynamics.
//
// Everything is in world (base) coordinates, so the spatial quantities of all
// bodies live in one frame and sum without transforms. One forward pass gives,
// for each body k (λ(k) = k − 1 on a chain):
//
//   pose        R_k, p_k (the body frame is its child link's frame, whose origin
//               lies on the joint axis)
//   S_k         joint motion subspace: revolute [z_k; p_k × z_k], prismatic [0; z_k]
//   V_k         = V_{k−1} + S_k q̇_k   (body twist)
//   Ṡ_k         = V_k × S_k = V_{k−1} × S_k   (S_k is fixed in bodies k and k−1)
//   I_k, İ_k    spatial inertia and its rate (spatial.hpp), μ_k = I_k V_k
//
// then one backward pass sums the composites I^c_k = Σ_{i≥k} I_i, İ^c_k, μ^c_k.
// The frames need only the first four lines (pose, S, V, Ṡ): that is all
// update_kinematics() computes (compute_kinematics), without I, İ, μ, the
// backward pass, M, C and g.
//
// M (CRBA): with the columns of the body Jacobians J_k = [S_1 … S_k 0 …],
//   M = Σ_k J_kᵀ I_k J_k  ⇒  M_ij = S_iᵀ I^c_j S_j  (i ≤ j).
//
// C (direct, Christoffel-consistent): following the factorisation of
// S. Echeandia and P. M. Wensing, "A Numerical Method for Computing the Coriolis
// Matrix and Christoffel Symbols for Rigid-Body Systems", 2021,
//   C = Σ_k J_kᵀ (I_k J̇_k + B_k J_k),
//   B_k = ½ (V_k ×* I_k − I_k V_k× + (I_k V_k) ×̄),   (f ×̄) m := m ×* f.
// B_k + B_kᵀ = İ_k (the last term is skew), hence Ṁ = C + Cᵀ exactly, and
// B_k V_k = V_k ×* I_k V_k, hence C q̇ is Newton–Euler's bias. Summed over the
// bodies at and beyond k the bias matrices collapse to composites:
//   B^c_k = Σ_{i≥k} B_i = ½ İ^c_k + ½ (μ^c_k) ×̄,
// and J̇_k's columns Ṡ_j do not depend on k, so with F_j = I^c_j S_j,
//   a_j = I^c_j Ṡ_j + ½ İ^c_j S_j + ½ S_j ×* μ^c_j,
//   d_j = ½ İ^c_j S_j − ½ S_j ×* μ^c_j   (= B^c_jᵀ S_j),
//   C_ij = S_iᵀ a_j                (i ≤ j),
//   C_ij = F_iᵀ Ṡ_j + d_iᵀ S_j     (i > j).
// O(n) 6-vector work plus n² six-term dot products; no inverse dynamics passes.
//
// g: the base accelerating against gravity, a_0 = [0; −g_world]:
//   g_j = S_jᵀ I^c_j a_0 = S_jᵀ [h^c_j × (−g_world); −m^c_j g_world].
//
// Frames: for a frame at world pose (R, p) on body b, columns j ≤ b,
//   J_j = [S_j,lin + S_j,ang × p;  S_j,ang]          (linear rows first)
//   J̇_j = [Ṡ_j,lin + Ṡ_j,ang × p + S_j,ang × ṗ;  Ṡ_j,ang],  ṗ = V_b,lin + V_b,ang × p.
//
// Two ways to build one. From URDF (a file or text): the constructor from a
// path and from_string() read the chain with urdfdom; they are defined in the
// URDF library hitrack_urdf (src/model/native_model_urdf.cpp). From a
// Description (bodies, link frames, fixed frames, joints, gravity) built by any
// other means: that constructor and all the computation need Eigen only and
// belong to the real-time core hitrack_core (src/model/native_model.cpp).
//
// Payload (RobotModel::set_payload()): the body that carries the payload's
// frame uses its lumped inertia ⊕ the payload (combine_rigid_bodies(): one
// mass, com and inertia about the com, in the body frame) instead of its own;
// bodies() keeps the nominal values, so clearing restores them exactly.
//
// Setup (construction) throws std::invalid_argument (bad content) or
// std::runtime_error (unreadable file) with a message that starts with the
// file name (the description's `source`) and says what is wrong. update()
// allocates nothing and never throws.

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "hitrack/model/robot_model.hpp"
#include "hitrack/model/spatial.hpp"

namespace hitrack {

class NativeModel final : public RobotModel {
 public:
  struct Description;

  /// Reads `urdf_path` and builds the chain from link `base` to link `tip`.
  /// Defined in the URDF library hitrack_urdf.
  /// @param urdf_path  the URDF file.
  /// @param base, tip  link names: the chain runs from `base` to `tip`.
  /// @param gravity    gravitational acceleration in the base frame, m/s².
  /// @throws std::runtime_error if the file cannot be read; std::invalid_argument
  ///         naming the file for content that is not a serial chain with
  ///         valid joints and inertias (the same checks and messages as KdlModel).
  /// @setup
  NativeModel(const std::string& urdf_path, const std::string& base, const std::string& tip,
              const Eigen::Vector3d& gravity = Eigen::Vector3d(0, 0, -9.81));
  /// The same from URDF text; `source_name` stands for the file in messages.
  /// Defined in the URDF library hitrack_urdf.
  static NativeModel from_string(const std::string& urdf_xml, const std::string& base,
                                 const std::string& tip,
                                 const Eigen::Vector3d& gravity = Eigen::Vector3d(0, 0, -9.81),
                                 const std::string& source_name = "<urdf string>");
  /// The chain of `description`, without URDF (real-time core). Throws
  /// std::invalid_argument naming `description.source` if it is inconsistent
  /// (see Description).
  explicit NativeModel(Description description);

  std::string backend() const override { return "native"; }
  std::unique_ptr<RobotModel> clone() const override;
  /// True: set_payload() adds the payload to the body carrying the frame.
  bool supports_payload() const override { return true; }

  const std::string& source() const { return source_; }
  const std::string& base_link() const { return base_; }
  const std::string& tip_link() const { return tip_; }
  const Eigen::Vector3d& gravity_vector() const { return gravity_world_; }
  /// The chain's links from base to tip (base first; fixed links included).
  const std::vector<std::string>& chain_links() const { return links_; }

  /// One moving body: the description, constant after construction (the
  /// nominal inertia: without a payload).
  struct Body {
    std::string link;  // the joint's child link, whose frame is the body frame
    /// parent body frame (or the base) ← this joint's frame at q = 0: the
    /// fixed joints between them composed with this joint's `<origin>`.
    Eigen::Isometry3d tree = Eigen::Isometry3d::Identity();
    Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();  // unit, joint (= body) frame
    bool prismatic = false;
    // lumped inertia, body frame
    double mass = 0.0;
    Eigen::Vector3d com = Eigen::Vector3d::Zero();
    Eigen::Matrix3d inertia_com = Eigen::Matrix3d::Zero();  // about com, body axes
  };
  const std::vector<Body>& bodies() const { return bodies_; }

  /// A chain link: a native frame fixed on a body (−1: on the base).
  struct LinkFrame {
    int body = -1;
    Eigen::Isometry3d offset = Eigen::Isometry3d::Identity();  // body ← link
  };
  /// A frame fixed on a native frame (a link off the chain).
  struct FixedFrame {
    std::string name, parent;  // parent: one of the links
    Eigen::Isometry3d offset;  // parent ← frame
  };
  /// Everything the model needs, constant after construction; what the URDF
  /// constructors read (and what any other source of a serial chain provides).
  /// Requirements, checked by the constructor: at least one body; `links` and
  /// `link_frames` of equal size, the base first, each frame's body in
  /// [−1, n); names and limits of the n joints; lower ≤ upper; finite gravity
  /// and body parameters, a positive mass and a unit axis (to 1e-9) for every
  /// body.
  struct Description {
    std::string source = "<description>";                    // stands for the file in messages
    std::string base, tip;                                   // the first and last of `links`
    Eigen::Vector3d gravity = Eigen::Vector3d(0, 0, -9.81);  // base frame, m/s²
    std::vector<std::string> links;                          // native frames: base, then the chain
    std::vector<LinkFrame> link_frames;                      // same size as links
    std::vector<FixedFrame> fixed_frames;      // further frames; parents precede children
    std::vector<Body> bodies;                  // n, base to tip
    std::vector<std::string> joint_names;      // n
    std::vector<double> lower, upper, effort;  // n: limits (±inf: none), effort (+inf: none)
  };

 protected:
  void compute_dynamics(const Eigen::Ref<const Eigen::VectorXd>& q,
                        const Eigen::Ref<const Eigen::VectorXd>& qd) override;
  void compute_kinematics(const Eigen::Ref<const Eigen::VectorXd>& q,
                          const Eigen::Ref<const Eigen::VectorXd>& qd) override;
  void compute_native_frame(int native_index, FrameKinematics& out) override;
  PayloadStatus attach_payload(int native_index, const Payload& payload) override;
  void detach_payload() override;

 private:
  // Per-body workspace, world coordinates.
  struct BodyState {
    Eigen::Matrix3d rotation;
    Eigen::Vector3d position;
    spatial::Vector6d motion_subspace;       // S_k
    spatial::Vector6d motion_subspace_rate;  // Ṡ_k
    spatial::Vector6d twist;                 // V_k
    spatial::Vector6d composite_momentum;    // μ^c_k
    spatial::SpatialInertia composite;       // I^c_k
    spatial::SpatialInertia composite_rate;  // İ^c_k
    spatial::Vector6d force;                 // F_k = I^c_k S_k
    spatial::Vector6d coriolis_upper;        // a_k
    spatial::Vector6d coriolis_lower;        // d_k
  };

  NativeModel(const NativeModel&) = default;
  // The forward-pass kinematics of body k (pose, S_k, Ṡ_k, V_k) from its
  // parent's, which must be current (state_[k − 1], or the base for k = 0).
  void propagate_kinematics(int k, double q, double qd);

  // description
  std::string source_, base_, tip_;
  Eigen::Vector3d gravity_world_;
  std::vector<std::string> links_;        // native frames: base, then the chain
  std::vector<LinkFrame> link_frames_;    // same size as links_
  std::vector<FixedFrame> fixed_frames_;  // off-chain links
  std::vector<Body> bodies_;              // n
  std::vector<int> axis_index_;  // n: a where a body's axis is ±e_a, −1 for another axis

  // the inertias compute_dynamics() uses: bodies_' own, except body
  // payload_body_ (if ≥ 0), which carries the payload; body frames
  std::vector<Payload> effective_;  // n
  int payload_body_ = -1;

  // workspace
  std::vector<BodyState> state_;  // n
};

}  // namespace hitrack
