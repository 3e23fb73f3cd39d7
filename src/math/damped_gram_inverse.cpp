#include "hitrack/math/damped_gram_inverse.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace hitrack {

namespace {
// checked before the fixed-capacity solver is sized with it
int small_dimension(int dim) {
  if (dim < 1 || dim > 8)
    throw std::invalid_argument("damped inverse: a task of 1 ... 8 rows, got " +
                                std::to_string(dim));
  return dim;
}
}  // namespace

DampedGramInverse::DampedGramInverse(int dim, double band, double max_damping, bool values_only)
    : dim_(small_dimension(dim)),
      band_(band),
      max_damping_(max_damping),
      values_only_(values_only),
      eig_(dim_) {
  if (!(band > 0.0) || !std::isfinite(band))
    throw std::invalid_argument("damped inverse: the band (svd_threshold) must be finite and > 0");
  if (!(max_damping > 0.0) || !std::isfinite(max_damping))
    throw std::invalid_argument("damped inverse: the damping (lambda_max) must be finite and > 0");
  input_.setZero(dim, dim);
  U_.setZero(dim, dim);
  H_.setZero(dim, dim);
  X_.setZero(dim, dim);
  mu_.setZero(dim);
  f_.setZero(dim);
  g_.setZero(dim);
}

double DampedGramInverse::filter(double mu) const {
  const double e2 = band_ * band_, l2 = max_damping_ * max_damping_;
  mu = std::max(mu, 0.0);  // round-off below zero
  if (mu >= e2) return 1.0 / mu;
  return 1.0 / (mu + l2 * (1.0 - mu / e2));
}

double DampedGramInverse::filter_derivative(double mu) const {
  const double e2 = band_ * band_, l2 = max_damping_ * max_damping_;
  mu = std::max(mu, 0.0);
  if (mu >= e2) return -1.0 / (mu * mu);
  // f = 1/(μ + λ²(μ)), λ²′ = −λ_max²/ε²: f′ = −(1 − λ_max²/ε²) f²
  const double f = 1.0 / (mu + l2 * (1.0 - mu / e2));
  return -(1.0 - l2 / e2) * f * f;
}

void DampedGramInverse::decompose(const Eigen::Ref<const Eigen::MatrixXd>& K,
                                  double reference_trace) {
  rank_ = damped_ = 0;
  input_ = K;
  finite_ = input_.allFinite();
  if (!finite_) {  // no direction at all
    mu_.setZero();
    U_.setIdentity();
    floor_ = 0.0;
    f_.setZero();
    g_.setZero();
    return;
  }
  if (dim_ == 1) {
    mu_(0) = input_(0, 0);
    U_(0, 0) = 1.0;
  } else {
    eig_.compute(input_);  // ascending
    for (int a = 0; a < dim_; ++a) {
      mu_(a) = eig_.eigenvalues()(dim_ - 1 - a);
      U_.col(a) = eig_.eigenvectors().col(dim_ - 1 - a);
    }
  }
  floor_ = 1e-12 * std::max({0.0, input_.trace(), reference_trace});
  const double e2 = band_ * band_;
  for (int a = 0; a < dim_; ++a) {
    f_(a) = values_only_ && !(mu_(a) > floor_) ? 0.0 : filter(mu_(a));
    g_(a) = std::max(mu_(a), 0.0) * f_(a);
    if (mu_(a) > floor_) {
      ++rank_;
      if (mu_(a) < e2) ++damped_;
    }
  }
}

void DampedGramInverse::inverse(Eigen::Ref<Eigen::MatrixXd> out) const {
  out.noalias() = U_ * f_.asDiagonal() * U_.transpose();
}

void DampedGramInverse::projector(Eigen::Ref<Eigen::MatrixXd> out) const {
  out.noalias() = U_ * g_.asDiagonal() * U_.transpose();
}

// Ḟ = U (D ∘ H) Uᵀ with the divided differences D of F (header comment).
template <class F, class FPrime>
void DampedGramInverse::spectral_derivative(F&& f, FPrime&& f_prime,
                                            Eigen::Ref<Eigen::MatrixXd> out) {
  for (int a = 0; a < dim_; ++a) {
    for (int b = 0; b <= a; ++b) {
      const double ma = std::max(mu_(a), 0.0), mb = std::max(mu_(b), 0.0);
      // equal to round-off (the scale of the floor): the limit f′
      const double D = std::abs(ma - mb) <= std::max(floor_, 1e-10 * std::max(ma, mb))
                           ? f_prime(0.5 * (ma + mb))
                           : (f(a) - f(b)) / (ma - mb);
      X_(a, b) = X_(b, a) = D * H_(a, b);
    }
  }
  out.noalias() = U_ * X_ * U_.transpose();
}

void DampedGramInverse::derivatives(const Eigen::Ref<const Eigen::MatrixXd>& Kdot,
                                    Eigen::Ref<Eigen::MatrixXd> inverse_dot,
                                    Eigen::Ref<Eigen::MatrixXd> projector_dot) {
  if (!finite_) {  // K^# = Π = 0 after a non-finite K, and so are their derivatives
    inverse_dot.setZero();
    projector_dot.setZero();
    return;
  }
  X_ = Kdot;  // into fixed capacity first: the products then need no heap temporary
  H_.noalias() = U_.transpose() * X_ * U_;
  spectral_derivative([&](int a) { return f_(a); },
                      [&](double mu) { return filter_derivative(mu); }, inverse_dot);
  // g = μ f, g′ = f + μ f′
  spectral_derivative([&](int a) { return g_(a); },
                      [&](double mu) { return filter(mu) + mu * filter_derivative(mu); },
                      projector_dot);
}

}  // namespace hitrack
