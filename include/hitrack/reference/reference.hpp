#pragma once
// A desired trajectory x_d(t) with its first and second derivatives
// (Section III-B). evaluate() is real-time safe: no allocation, no throw.

#include <Eigen/Core>

namespace hitrack {

/// x_d(t), ẋ_d(t), ẍ_d(t) of one task (m_i rows).
class Reference {
 public:
  virtual ~Reference();
  /// Dimension of x_d (m_i of the task it is for).
  /// @realtime
  int dim() const { return dim_; }
  /// Writes x_d(t), ẋ_d(t), ẍ_d(t).
  /// @param t    time, s.
  /// @param x    output x_d(t), size dim().
  /// @param xd   output ẋ_d(t), size dim().
  /// @param xdd  output ẍ_d(t), size dim().
  /// @pre The outputs have size dim() (not checked).
  /// @realtime For every reference of this library.
  virtual void evaluate(double t, Eigen::Ref<Eigen::VectorXd> x, Eigen::Ref<Eigen::VectorXd> xd,
                        Eigen::Ref<Eigen::VectorXd> xdd) = 0;

 protected:
  /// @param dim  m_i (≥ 1).
  /// @throws std::invalid_argument for dim < 1.
  explicit Reference(int dim);

 private:
  int dim_;
};

/// x_d = constant, ẋ_d = ẍ_d = 0.
class ConstantReference final : public Reference {
 public:
  /// @param value  x_d, size m_i ≥ 1, finite.
  /// @throws std::invalid_argument for an empty or non-finite value.
  /// @setup
  explicit ConstantReference(Eigen::VectorXd value);
  void evaluate(double t, Eigen::Ref<Eigen::VectorXd> x, Eigen::Ref<Eigen::VectorXd> xd,
                Eigen::Ref<Eigen::VectorXd> xdd) override;

 private:
  Eigen::VectorXd value_;
};

}  // namespace hitrack
