#pragma once
// A desired trajectory x_d(t) with its first and second derivatives
// (Section III-B). evaluate() is real-time safe: no allocation, no throw.

#include <Eigen/Core>

namespace hitrack {

class Reference {
 public:
  virtual ~Reference();
  /// Dimension of x_d.
  int dim() const { return dim_; }
  /// Writes x_d(t), ẋ_d(t), ẍ_d(t) (each of size dim()).
  virtual void evaluate(double t, Eigen::Ref<Eigen::VectorXd> x, Eigen::Ref<Eigen::VectorXd> xd,
                        Eigen::Ref<Eigen::VectorXd> xdd) = 0;

 protected:
  explicit Reference(int dim);

 private:
  int dim_;
};

/// x_d = constant, ẋ_d = ẍ_d = 0.
class ConstantReference final : public Reference {
 public:
  explicit ConstantReference(Eigen::VectorXd value);
  void evaluate(double t, Eigen::Ref<Eigen::VectorXd> x, Eigen::Ref<Eigen::VectorXd> xd,
                Eigen::Ref<Eigen::VectorXd> xdd) override;

 private:
  Eigen::VectorXd value_;
};

}  // namespace hitrack
