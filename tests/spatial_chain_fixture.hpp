#pragma once
// Test fixture: a closed-form 3-D serial chain of revolute joints about
// arbitrary fixed axes, kinematics by the product of exponentials, dynamics
// trivial (M = E, C = 0, g = 0, the base class defaults).
//
// Joint j has, at q = 0, a unit axis w_j through a point p_j (world
// coordinates). With G_j = e^{[S_1] q_1} ⋯ e^{[S_{j−1}] q_{j−1}} (a rotation by
// q_l about axis l: R = exp(q_l [w_l]×), translation (E − R) p_l), joint j's
// current axis and point are w′_j = R(G_j) w_j and p′_j = G_j p_j, and a frame
// carried by the first m joints with home pose H (world ← frame at q = 0) is at
// T = G_{m+1} H. In world coordinates, for j ≤ m:
//   J_j = [ w′_j × (o − p′_j) ; w′_j ]                   (o: frame origin)
//   J̇_j = [ ẇ′_j × (o − p′_j) + w′_j × (ȯ − ṗ′_j) ; ẇ′_j ]
//   ẇ′_j = Ω_j × w′_j,  Ω_j = Σ_{l<j} w′_l q̇_l,  ṗ′_j = Σ_{l<j} w′_l × (p′_j − p′_l) q̇_l,
//   ȯ = Σ_{l≤m} w′_l × (o − p′_l) q̇_l
// and columns j > m are zero.
//
// Native frames: "base" (fixed, identity), "link1" … "linkN" (carried by the
// first k joints), "tool" (carried by all joints).

#include <cmath>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "hitrack/model/robot_model.hpp"

namespace hitrack::fixtures {

struct SpatialJoint {
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();  // unit, world, at q = 0
  Eigen::Vector3d point = Eigen::Vector3d::Zero();  // on the axis, world, at q = 0
};

class SpatialChain final : public RobotModel {
 public:
  /// `link_homes`: one home pose per joint (frame "link k"); `tool_home`: "tool".
  SpatialChain(std::vector<SpatialJoint> joints, std::vector<Eigen::Isometry3d> link_homes,
               const Eigen::Isometry3d& tool_home)
      : RobotModel(static_cast<int>(joints.size())),
        joints_(std::move(joints)),
        homes_(std::move(link_homes)) {
    for (SpatialJoint& j : joints_) j.axis.normalize();
    homes_.insert(homes_.begin(), Eigen::Isometry3d::Identity());  // base
    homes_.push_back(tool_home);
    add_native_frame("base");
    for (int k = 1; k <= dof(); ++k) add_native_frame("link" + std::to_string(k));
    add_native_frame("tool");
    w_.resize(3, dof());
    p_.resize(3, dof());
    wd_.resize(3, dof());
    pd_.resize(3, dof());
  }

  /// n joints with random axes and points in [−0.5, 0.5]³, random link and tool poses.
  static std::unique_ptr<SpatialChain> random(int n, std::mt19937& rng) {
    std::uniform_real_distribution<double> u(-0.5, 0.5);
    auto vec = [&] { return Eigen::Vector3d(u(rng), u(rng), u(rng)); };
    auto pose = [&] {
      Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
      T.linear() = Eigen::Quaterniond(Eigen::Vector4d(u(rng), u(rng), u(rng), u(rng)).normalized())
                       .toRotationMatrix();
      T.translation() = vec();
      return T;
    };
    std::vector<SpatialJoint> joints(n);
    std::vector<Eigen::Isometry3d> homes(n);
    for (int j = 0; j < n; ++j) {
      Eigen::Vector3d axis = vec();
      while (axis.norm() < 0.1) axis = vec();
      joints[j].axis = axis.normalized();
      joints[j].point = vec();
      homes[j] = pose();
    }
    return std::make_unique<SpatialChain>(joints, homes, pose());
  }

  /// A 7-joint arm with the axis layout of a KUKA LBR iiwa (z y z y z y z along
  /// the vertical at q = 0, the tool upright above the last joint): the tool
  /// orientation at q = 0 is the identity.
  static std::unique_ptr<SpatialChain> iiwa_like() {
    const double heights[7] = {0.1575, 0.36, 0.5645, 0.78, 0.9645, 1.18, 1.261};
    std::vector<SpatialJoint> joints(7);
    std::vector<Eigen::Isometry3d> homes(7, Eigen::Isometry3d::Identity());
    for (int j = 0; j < 7; ++j) {
      joints[j].axis = (j % 2 == 0) ? Eigen::Vector3d::UnitZ() : Eigen::Vector3d::UnitY();
      joints[j].point = Eigen::Vector3d(0, 0, heights[j]);
      homes[j].translation() = joints[j].point;
    }
    Eigen::Isometry3d tool = Eigen::Isometry3d::Identity();
    tool.translation() = Eigen::Vector3d(0, 0, 1.306);
    return std::make_unique<SpatialChain>(joints, homes, tool);
  }

  std::string backend() const override { return "spatial_chain"; }
  std::unique_ptr<RobotModel> clone() const override {
    return std::unique_ptr<RobotModel>(new SpatialChain(*this));
  }

 protected:
  void compute_dynamics(const Eigen::Ref<const Eigen::VectorXd>&,
                        const Eigen::Ref<const Eigen::VectorXd>&) override {}

  void compute_native_frame(int native_index, FrameKinematics& out) override {
    const int m = native_index <= dof() ? native_index : dof();  // joints carrying it
    const Eigen::VectorXd& qv = q();
    const Eigen::VectorXd& qdv = qd();
    Eigen::Isometry3d G = Eigen::Isometry3d::Identity();
    for (int j = 0; j < m; ++j) {
      w_.col(j) = G.linear() * joints_[j].axis;
      p_.col(j) = G * joints_[j].point;
      Eigen::Isometry3d e = Eigen::Isometry3d::Identity();
      e.linear() = Eigen::AngleAxisd(qv(j), joints_[j].axis).toRotationMatrix();
      e.translation() = (Eigen::Matrix3d::Identity() - e.linear()) * joints_[j].point;
      G = G * e;
    }
    out.pose = G * homes_[native_index];
    const Eigen::Vector3d o = out.pose.translation();
    Eigen::Vector3d o_dot = Eigen::Vector3d::Zero();
    for (int l = 0; l < m; ++l) o_dot += w_.col(l).cross(o - p_.col(l)) * qdv(l);
    for (int j = 0; j < m; ++j) {
      Eigen::Vector3d omega = Eigen::Vector3d::Zero(), p_dot = Eigen::Vector3d::Zero();
      for (int l = 0; l < j; ++l) {
        omega += w_.col(l) * qdv(l);
        p_dot += w_.col(l).cross(p_.col(j) - p_.col(l)) * qdv(l);
      }
      wd_.col(j) = omega.cross(w_.col(j));
      pd_.col(j) = p_dot;
    }
    out.jacobian.setZero();
    out.jacobian_dot.setZero();
    for (int j = 0; j < m; ++j) {
      out.jacobian.col(j).head<3>() = w_.col(j).cross(o - p_.col(j));
      out.jacobian.col(j).tail<3>() = w_.col(j);
      out.jacobian_dot.col(j).head<3>() =
          wd_.col(j).cross(o - p_.col(j)) + w_.col(j).cross(o_dot - pd_.col(j));
      out.jacobian_dot.col(j).tail<3>() = wd_.col(j);
    }
  }

 private:
  SpatialChain(const SpatialChain&) = default;
  std::vector<SpatialJoint> joints_;
  std::vector<Eigen::Isometry3d> homes_;  // base, link1 … linkN, tool
  Eigen::Matrix3Xd w_, p_, wd_, pd_;      // current joint axes, points and their rates
};

}  // namespace hitrack::fixtures
