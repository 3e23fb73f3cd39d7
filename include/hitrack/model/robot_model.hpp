#pragma once
// The robot model seen by the controller: joint-space dynamics (3) and the
// kinematics of frames attached to the links.
//
//   M(q) q̈ + C(q, q̇) q̇ + g(q) = τ                                        (3)
//
// with C chosen so that Ṁ = C + Cᵀ (the passivity property the paper relies on,
// also the identity from which the hierarchy obtains Ṁ without differencing).
//
// A backend (closed-form planar arm, KDL from URDF, native spatial algebra, ...)
// derives from RobotModel, registers its own "native" frames (typically one per
// link) in its constructor and fills the buffers in compute(). Frames fixed on a
// native frame with a constant offset ("ee" beyond a flange, a point on a link)
// are handled here, once, for every backend.
//
// Description/workspace: everything is sized at construction; update() performs
// no heap allocation and never throws.
//
// Two evaluations. update() is the full one the controller needs: M, C, g and
// the requested frames. update_kinematics() refreshes the requested frames only,
// for users that map joint motions to task motions and never read the dynamics
// (references mapped from a joint trajectory, TaskMappedReference): a backend
// overrides compute_kinematics() with its forward pass alone and skips the cost
// of M, C and g. The default compute_kinematics() runs compute_dynamics(), so a
// backend that does not override it stays correct, only not cheaper.
//
// Payload. set_payload() attaches one rigid body (payload.hpp) to a frame,
// between control steps: the backend adds it to the inertia of the body that
// frame is fixed on, and every later update() includes it, until it is
// replaced or cleared. RobotModel resolves an added frame to its native frame
// (composing the offsets) and checks the arguments; a backend that can change
// its inertias at run time overrides supports_payload(), attach_payload() and
// detach_payload(). The default is a backend that cannot (set_payload()
// returns PayloadStatus::unsupported).

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "hitrack/model/payload.hpp"

namespace hitrack {

using Matrix6Xd = Eigen::Matrix<double, 6, Eigen::Dynamic>;

/// Kinematics of one frame at the current (q, q̇), world coordinates.
struct FrameKinematics {
  /// world ← frame.
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  /// 6×n: rows 0–2 map q̇ to the linear velocity of the frame origin, rows 3–5
  /// to the angular velocity of the frame, both in world coordinates.
  Matrix6Xd jacobian;
  /// 6×n: the time derivative of `jacobian` along the current motion, so that
  /// the frame's spatial acceleration is jacobian·q̈ + jacobian_dot·q̇.
  Matrix6Xd jacobian_dot;
};

/// The dynamics (3) and frame kinematics of an n-joint robot (see the header
/// comment). The accessors are real-time safe, except frame_name() and
/// frame_requested(), which throw std::out_of_range for an unknown index.
class RobotModel {
 public:
  virtual ~RobotModel();

  /// Number of joints n (the size of q).
  int dof() const { return dof_; }
  /// Short backend name, e.g. "planar", "kdl", "native".
  virtual std::string backend() const = 0;
  /// Deep copy with its own workspace (frame table and requests included).
  /// @setup
  virtual std::unique_ptr<RobotModel> clone() const = 0;

  // ------------------------------------------------------------ joints
  /// The joints' names, size n, in the order of q.
  const std::vector<std::string>& joint_names() const { return joint_names_; }
  /// Lower joint position limits (−inf where none), size n.
  const Eigen::VectorXd& position_lower() const { return position_lower_; }
  /// Upper joint position limits (+inf where none), size n.
  const Eigen::VectorXd& position_upper() const { return position_upper_; }
  /// Joint torque limits (+inf where none), size n.
  const Eigen::VectorXd& effort_limit() const { return effort_limit_; }

  // ------------------------------------------------------------ frames (setup)
  /// Number of frames, native and added.
  int frame_count() const { return static_cast<int>(frames_.size()); }
  /// @param index  0 … frame_count() − 1.
  /// @throws std::out_of_range for another index.
  const std::string& frame_name(int index) const { return frames_.at(index).name; }
  /// Index of a frame by name.
  /// @param name  the frame's name, e.g. a link's.
  /// @throws std::invalid_argument naming the known frames if there is none.
  /// @setup
  int find_frame(const std::string& name) const;
  /// True if a frame of this name exists (a search by name: for setup code).
  bool has_frame(const std::string& name) const;
  /// Adds a frame rigidly attached to `parent` with `offset` (parent ← new).
  /// @param name    the new frame's name (unique).
  /// @param parent  an existing frame's name.
  /// @param offset  pose of the new frame in the parent frame (m).
  /// @return the new frame's index (frames are only ever appended).
  /// @throws std::invalid_argument if the name exists or the parent does not.
  /// @setup
  int add_frame(const std::string& name, const std::string& parent,
                const Eigen::Isometry3d& offset);
  /// Asks update() and update_kinematics() to compute this frame (and what it
  /// hangs on).
  /// @param index  0 … frame_count() − 1.
  /// @throws std::out_of_range for another index.
  /// @setup
  void request_frame(int index);
  /// True if the frame is computed by update() (requested, or a parent of one).
  /// @param index  0 … frame_count() − 1.
  /// @throws std::out_of_range for another index.
  bool frame_requested(int index) const { return frames_.at(index).requested; }

  // ------------------------------------------------------------ evaluation (real time)
  /// Evaluates M, C, g and every requested frame at (q, q̇).
  /// @param q, qd  joint positions (rad, or m for a prismatic joint) and
  ///               velocities, size n each.
  /// @return false, with nothing evaluated or changed, if q or q̇ is not of
  ///         size n; true otherwise. Non-finite input gives non-finite output:
  ///         callers check finiteness.
  /// @realtime For the backends of this library (a new backend must keep
  ///           compute_dynamics() and compute_native_frame() so).
  bool update(const Eigen::Ref<const Eigen::VectorXd>& q,
              const Eigen::Ref<const Eigen::VectorXd>& qd);
  /// Evaluates every requested frame (and q(), qd()) at (q, q̇), the same values
  /// update() gives them, but NOT M, C and g: afterwards inertia(), coriolis()
  /// and gravity() are stale (they may still belong to an earlier update(), or,
  /// for a backend without a kinematics-only pass, to this state) and must not
  /// be read as those of (q, q̇). For models whose users read frames only.
  /// @param q, qd  joint positions and velocities, size n each.
  /// @return false, with nothing evaluated or changed, if q or q̇ is not of
  ///         size n; true otherwise.
  /// @realtime For the backends of this library.
  bool update_kinematics(const Eigen::Ref<const Eigen::VectorXd>& q,
                         const Eigen::Ref<const Eigen::VectorXd>& qd);

  /// M(q), n×n, symmetric positive definite, at the last update() (stale after
  /// update_kinematics()).
  const Eigen::MatrixXd& inertia() const { return inertia_; }
  /// C(q, q̇), n×n, with Ṁ = C + Cᵀ, at the last update() (stale after
  /// update_kinematics()).
  const Eigen::MatrixXd& coriolis() const { return coriolis_; }
  /// g(q), size n, at the last update() (stale after update_kinematics()).
  const Eigen::VectorXd& gravity() const { return gravity_; }
  /// A requested frame's kinematics after update() or update_kinematics().
  /// @param index  a frame index (from find_frame() or add_frame()).
  /// @pre 0 ≤ index < frame_count() (not checked); the frame is requested
  ///      (otherwise its values are stale).
  /// @realtime
  const FrameKinematics& frame(int index) const { return frames_[index].kinematics; }
  /// The q of the last update() or update_kinematics(), size n.
  const Eigen::VectorXd& q() const { return q_; }
  /// The q̇ of the last update() or update_kinematics(), size n.
  const Eigen::VectorXd& qd() const { return qd_; }

  // ------------------------------------------------------------ payload (between steps)
  /// True if this backend implements set_payload() (the native and KDL
  /// backends do; the planar arm does not).
  virtual bool supports_payload() const { return false; }
  /// Attaches `payload` rigidly to frame `frame_index` (typically the tool
  /// frame), replacing any earlier payload (payloads do not accumulate); the
  /// next update() includes it in M, C and g. The frame may be an added one
  /// (add_frame()): the payload is carried by the body its native frame is
  /// fixed on, with the offsets of the frames in between. A zero mass clears
  /// the payload (clear_payload()).
  /// @param frame_index  a frame index (from find_frame() or add_frame()).
  /// @param payload      mass, com and inertia about the com, all in the
  ///                     frame `frame_index` (see payload.hpp).
  /// @return PayloadStatus::ok when set or cleared. Otherwise nothing changed
  ///         (the earlier payload, if any, stays): unsupported (this backend
  ///         cannot; checked first), unknown_frame (index out of range),
  ///         invalid_mass / invalid_com / invalid_inertia (check_payload()),
  ///         frame_not_on_moving_body (the base or a link fixed to it: no
  ///         joint carries it).
  /// @realtime No allocation, no exception. Call it from the control thread
  ///           between two steps: it changes what update() reads, so it must
  ///           not run concurrently with update() or update_kinematics() (nor
  ///           with readers of inertia(), coriolis(), gravity()). M, C, g keep
  ///           their values until the next update().
  PayloadStatus set_payload(int frame_index, const Payload& payload);
  /// Removes the payload: the next update() gives the nominal M, C, g again,
  /// bit for bit. Nothing happens if there is none (or the backend does not
  /// support payloads).
  /// @realtime Same conditions as set_payload().
  void clear_payload();
  /// The payload set last, as it was given (in frame payload_frame()); a zero
  /// mass if there is none.
  const Payload& payload() const { return payload_; }
  /// The frame the payload is attached to, −1 if there is none.
  int payload_frame() const { return payload_frame_; }

 protected:
  /// n joints named "joint1" … "jointN", no limits, M = E, C = 0, g = 0.
  /// @param dof  n (≥ 1).
  /// @throws std::invalid_argument for dof < 1.
  explicit RobotModel(int dof);
  RobotModel(const RobotModel&) = default;
  RobotModel& operator=(const RobotModel&) = delete;

  /// Backends call this in their constructor for each frame they compute
  /// themselves.
  /// @param name  the frame's name (unique).
  /// @return its native index, the one compute_native_frame() receives.
  /// @throws std::invalid_argument for a name that exists.
  int add_native_frame(const std::string& name);
  /// Backends set joint names and limits in their constructor.
  /// @param names   n joint names.
  /// @param lower   lower position limits, size n.
  /// @param upper   upper position limits, size n.
  /// @param effort  torque limits, size n.
  /// @throws std::invalid_argument for another size than n.
  void set_joints(std::vector<std::string> names, Eigen::VectorXd lower, Eigen::VectorXd upper,
                  Eigen::VectorXd effort);

  /// Fill inertia_, coriolis_, gravity_ at (q, q̇) (sizes n, checked by the
  /// caller), and prepare what compute_native_frame() needs. Must not allocate
  /// or throw (update() promises it).
  virtual void compute_dynamics(const Eigen::Ref<const Eigen::VectorXd>& q,
                                const Eigen::Ref<const Eigen::VectorXd>& qd) = 0;
  /// Prepare what compute_native_frame() needs at (q, q̇), without M, C, g (for
  /// update_kinematics()). The default runs compute_dynamics(): correct for every
  /// backend; override it with the forward pass alone where that is cheaper.
  virtual void compute_kinematics(const Eigen::Ref<const Eigen::VectorXd>& q,
                                  const Eigen::Ref<const Eigen::VectorXd>& qd);
  /// Fill `out` for native frame `native_index` (the index returned by
  /// add_native_frame) at the (q, q̇) of the current update() or
  /// update_kinematics().
  virtual void compute_native_frame(int native_index, FrameKinematics& out) = 0;

  /// Adds `payload` to the body that native frame `native_index` is fixed on,
  /// replacing the payload attached earlier (if any, on any body), so that
  /// compute_dynamics() uses it from now on. Called by set_payload() only
  /// with a valid index and a checked payload of positive mass with a
  /// symmetric inertia, expressed in the native frame; only if
  /// supports_payload(). Must not allocate or throw; must change nothing
  /// unless it returns ok.
  /// @return ok, or frame_not_on_moving_body. The default: unsupported.
  virtual PayloadStatus attach_payload(int native_index, const Payload& payload);
  /// Restores the nominal inertias (no payload). Must not allocate or throw.
  /// The default does nothing.
  virtual void detach_payload() {}

  Eigen::MatrixXd inertia_;
  Eigen::MatrixXd coriolis_;
  Eigen::VectorXd gravity_;

 private:
  struct Frame {
    std::string name;
    int parent = -1;        // -1: native frame
    int native_index = -1;  // for native frames
    Eigen::Isometry3d offset = Eigen::Isometry3d::Identity();
    bool requested = false;
    FrameKinematics kinematics;
  };
  // q_, qd_ ← (q, q̇) if both are of size n; false, touching nothing, otherwise
  bool accept_state(const Eigen::Ref<const Eigen::VectorXd>& q,
                    const Eigen::Ref<const Eigen::VectorXd>& qd);
  // the requested frames, after compute_dynamics() or compute_kinematics()
  void update_frames();
  void derive_frame(const Frame& parent, const Eigen::Isometry3d& offset,
                    FrameKinematics& out) const;

  int dof_;
  std::vector<std::string> joint_names_;
  Eigen::VectorXd position_lower_, position_upper_, effort_limit_;
  std::vector<Frame> frames_;  // parents always precede children
  Eigen::VectorXd q_, qd_;
  Payload payload_;         // as given to set_payload(), in frame payload_frame_
  int payload_frame_ = -1;  // −1: no payload
};

}  // namespace hitrack
