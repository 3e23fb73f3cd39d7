#include "hitrack/reference/reference.hpp"

#include <stdexcept>

namespace hitrack {

Reference::Reference(int dim) : dim_(dim) {
  if (dim < 1) throw std::invalid_argument("Reference: dimension must be >= 1");
}
Reference::~Reference() = default;

ConstantReference::ConstantReference(Eigen::VectorXd value)
    : Reference(static_cast<int>(value.size())), value_(std::move(value)) {
  if (!value_.allFinite()) throw std::invalid_argument("ConstantReference: value is not finite");
}

void ConstantReference::evaluate(double, Eigen::Ref<Eigen::VectorXd> x,
                                 Eigen::Ref<Eigen::VectorXd> xd, Eigen::Ref<Eigen::VectorXd> xdd) {
  x = value_;
  xd.setZero();
  xdd.setZero();
}

}  // namespace hitrack
