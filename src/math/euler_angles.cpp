#include "hitrack/math/euler_angles.hpp"

#include <cctype>
#include <cmath>
#include <stdexcept>

namespace hitrack {

namespace {

constexpr double kPi = 3.14159265358979323846;
// Below this |σ(b)| the first angle is not computed from the (then vanishing)
// entries that carry it but set by the convention c = 0 (see the header).
constexpr double kSingularExtraction = 1e-12;

// The constant geometry of a sequence: axis indices, the unit vector n of the
// header's E′ = [e_i, e_j, γ e_i + σ n] and the handedness ε.
struct Chart {
  int i, j, k;
  bool proper;
  int l;       // proper Euler: the axis that is neither i nor j
  double eps;  // proper: e_i·(e_j × e_l); Tait–Bryan: e_i·(e_j × e_k)
  Eigen::Vector3d n;
};

Eigen::Vector3d unit(int axis) { return Eigen::Vector3d::Unit(axis); }

// [e_axis]×
Eigen::Matrix3d axis_cross_matrix(int axis) {
  Eigen::Matrix3d s = Eigen::Matrix3d::Zero();
  const int p = (axis + 1) % 3, r = (axis + 2) % 3;
  s(r, p) = 1.0;
  s(p, r) = -1.0;
  return s;
}

Chart make_chart(int i, int j, int k) {
  Chart c{};
  c.i = i;
  c.j = j;
  c.k = k;
  c.proper = (i == k);
  if (c.proper) {
    c.l = 3 - i - j;
    c.eps = unit(i).dot(unit(j).cross(unit(c.l)));
    c.n = unit(j).cross(unit(i));
  } else {
    c.l = k;
    c.eps = unit(i).dot(unit(j).cross(unit(k)));
    c.n = unit(k);
  }
  return c;
}

const Chart& chart(EulerSequence s) {
  static const Chart charts[12] = {make_chart(0, 1, 2), make_chart(0, 2, 1), make_chart(1, 0, 2),
                                   make_chart(1, 2, 0), make_chart(2, 0, 1), make_chart(2, 1, 0),
                                   make_chart(0, 1, 0), make_chart(0, 2, 0), make_chart(1, 0, 1),
                                   make_chart(1, 2, 1), make_chart(2, 0, 2), make_chart(2, 1, 2)};
  return charts[static_cast<int>(s)];
}

// R_axis(angle), written out to avoid AngleAxis' general formula.
Eigen::Matrix3d elementary(int axis, double angle) {
  const double c = std::cos(angle), s = std::sin(angle);
  const int p = (axis + 1) % 3, r = (axis + 2) % 3;
  Eigen::Matrix3d R = Eigen::Matrix3d::Zero();
  R(axis, axis) = 1.0;
  R(p, p) = c;
  R(r, r) = c;
  R(r, p) = s;
  R(p, r) = -s;
  return R;
}

// The angle of N about `axis`, assuming N is (close to) such a rotation:
// N(r,p) = sin, N(p,p) = cos; both off-diagonal pairs are used to average noise.
double angle_about(int axis, const Eigen::Matrix3d& N) {
  const int p = (axis + 1) % 3, r = (axis + 2) % 3;
  return std::atan2(N(r, p) - N(p, r), N(p, p) + N(r, r));
}

// σ(b), γ(b) and their derivatives with respect to b.
struct SecondAngleTerms {
  double sigma, gamma, dsigma, dgamma;
};

SecondAngleTerms second_angle_terms(const Chart& c, double b) {
  const double sb = std::sin(b), cb = std::cos(b);
  if (c.proper) return {sb, cb, cb, -sb};
  return {cb, c.eps * sb, -sb, c.eps * cb};
}

// h_δ(σ) ≈ 1/σ and dh_δ/dσ (header: exact outside the band, odd cubic inside).
void regularised_reciprocal(double sigma, double band, double& h, double& dh) {
  if (band <= 0.0 || std::abs(sigma) >= band) {
    h = 1.0 / sigma;
    dh = -h * h;
    return;
  }
  const double d2 = band * band;
  h = (2.0 - sigma * sigma / d2) * sigma / d2;
  dh = (2.0 - 3.0 * sigma * sigma / d2) / d2;
}

// E′(b)⁻¹ (rows e_iᵀ − γ h nᵀ, e_jᵀ, h nᵀ) and its derivative with respect to b.
void inverse_local(const Chart& c, double b, double band, Eigen::Matrix3d& A,
                   Eigen::Matrix3d* dA_db) {
  const SecondAngleTerms t = second_angle_terms(c, b);
  double h, dh;
  regularised_reciprocal(t.sigma, band, h, dh);
  A.row(0) = unit(c.i).transpose() - t.gamma * h * c.n.transpose();
  A.row(1) = unit(c.j).transpose();
  A.row(2) = h * c.n.transpose();
  if (dA_db) {
    const double dh_db = dh * t.dsigma;
    dA_db->row(0) = -(t.dgamma * h + t.gamma * dh_db) * c.n.transpose();
    dA_db->row(1).setZero();
    dA_db->row(2) = dh_db * c.n.transpose();
  }
}

}  // namespace

const char* to_string(EulerSequence sequence) {
  static const char* const names[12] = {"XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX",
                                        "XYX", "XZX", "YXY", "YZY", "ZXZ", "ZYZ"};
  return names[static_cast<int>(sequence)];
}

EulerSequence euler_sequence_from_string(const std::string& name) {
  std::string upper = name;
  for (char& ch : upper) ch = static_cast<char>(std::toupper(static_cast<unsigned char>(ch)));
  for (EulerSequence s : kAllEulerSequences)
    if (upper == to_string(s)) return s;
  std::string valid;
  for (EulerSequence s : kAllEulerSequences)
    valid += (valid.empty() ? "" : ", ") + std::string(to_string(s));
  throw std::invalid_argument("unknown Euler sequence '" + name + "' (expected one of " + valid +
                              ")");
}

bool is_proper_euler(EulerSequence sequence) { return chart(sequence).proper; }

Eigen::Vector3i euler_axes(EulerSequence sequence) {
  const Chart& c = chart(sequence);
  return Eigen::Vector3i(c.i, c.j, c.k);
}

double wrap_angle(double angle) {
  // already in (−π, π]: std::remainder would return it unchanged, at a cost
  if (angle > -kPi && angle <= kPi) return angle;
  if (!std::isfinite(angle)) return angle;
  double r = std::remainder(angle, 2.0 * kPi);  // [−π, π]
  if (r <= -kPi) r += 2.0 * kPi;
  return r;
}

Eigen::Matrix3d rotation_from_euler(EulerSequence sequence, const Eigen::Vector3d& phi) {
  const Chart& c = chart(sequence);
  return elementary(c.i, phi(0)) * elementary(c.j, phi(1)) * elementary(c.k, phi(2));
}

Eigen::Vector3d euler_from_rotation(EulerSequence sequence, const Eigen::Matrix3d& R) {
  const Chart& c = chart(sequence);
  const int i = c.i, j = c.j, k = c.k, l = c.l;
  double a = 0.0, b = 0.0, sigma = 0.0;
  // b from row i, e_iᵀR = e_iᵀ R_j(b) R_k(c) (R_i(a) leaves e_i alone): its
  // entries give σ(b) ≥ 0 as a 2-norm, which keeps b accurate near the
  // singularity (an asin/acos of one entry would not).
  if (c.proper) {
    sigma = std::hypot(R(i, j), R(i, l));  // sin b
    b = std::atan2(sigma, R(i, i));        // [0, π]
    // column i: R e_i = cos b e_i + sin b (sin a e_j − ε cos a e_l)
    if (sigma > kSingularExtraction) a = std::atan2(R(j, i), -c.eps * R(l, i));
  } else {
    sigma = std::hypot(R(i, i), R(i, j));    // cos b
    b = std::atan2(c.eps * R(i, k), sigma);  // [−π/2, π/2]
    // column k: R e_k = cos b (cos a e_k − ε sin a e_j) + ε sin b e_i
    if (sigma > kSingularExtraction) a = std::atan2(-c.eps * R(j, k), R(k, k));
  }
  if (sigma <= kSingularExtraction) {
    // convention c = 0: R = R_i(a) R_j(b)
    a = angle_about(i, R * elementary(j, b).transpose());
  }
  // c from what is left, so that R(φ) reproduces R even where a is ill-conditioned
  const Eigen::Matrix3d N = elementary(j, b).transpose() * elementary(i, a).transpose() * R;
  const double cc = angle_about(k, N);
  return Eigen::Vector3d(wrap_angle(a), b, wrap_angle(cc));
}

Eigen::Vector3d euler_principal(EulerSequence sequence, const Eigen::Vector3d& phi) {
  return euler_from_rotation(sequence, rotation_from_euler(sequence, phi));
}

Eigen::Matrix3d euler_rate_matrix(EulerSequence sequence, const Eigen::Vector3d& phi) {
  const Chart& c = chart(sequence);
  const Eigen::Matrix3d Ra = elementary(c.i, phi(0));
  Eigen::Matrix3d E;
  E.col(0) = unit(c.i);
  E.col(1) = Ra.col(c.j);
  E.col(2) = Ra * elementary(c.j, phi(1)).col(c.k);
  return E;
}

Eigen::Matrix3d euler_rate_matrix_dot(EulerSequence sequence, const Eigen::Vector3d& phi,
                                      const Eigen::Vector3d& phi_dot) {
  const Chart& c = chart(sequence);
  const Eigen::Matrix3d E = euler_rate_matrix(sequence, phi);
  // column 2 turns with ȧ e_i, column 3 with ȧ e_i + ḃ E₂ (the angular velocity
  // of the intermediate frame R_i(a) R_j(b))
  const Eigen::Vector3d w1 = phi_dot(0) * unit(c.i);
  const Eigen::Vector3d w2 = w1 + phi_dot(1) * E.col(1);
  Eigen::Matrix3d Ed;
  Ed.col(0).setZero();
  Ed.col(1) = w1.cross(E.col(1));
  Ed.col(2) = w2.cross(E.col(2));
  return Ed;
}

Eigen::Matrix3d euler_rate_matrix_inverse(EulerSequence sequence, const Eigen::Vector3d& phi,
                                          double band) {
  const Chart& c = chart(sequence);
  Eigen::Matrix3d A;
  inverse_local(c, phi(1), band, A, nullptr);
  return A * elementary(c.i, phi(0)).transpose();
}

namespace {
// E⁻¹ = A(b) R_i(a)ᵀ and d/dt R_i(a)ᵀ = −ȧ [e_i]× R_i(a)ᵀ
Eigen::Matrix3d inverse_dot_from(const Chart& c, const Eigen::Matrix3d& A,
                                 const Eigen::Matrix3d& dA_db, const Eigen::Matrix3d& RaT,
                                 const Eigen::Vector3d& phi_dot) {
  return phi_dot(1) * dA_db * RaT - phi_dot(0) * A * axis_cross_matrix(c.i) * RaT;
}
}  // namespace

Eigen::Matrix3d euler_rate_matrix_inverse_dot(EulerSequence sequence, const Eigen::Vector3d& phi,
                                              const Eigen::Vector3d& phi_dot, double band) {
  const Chart& c = chart(sequence);
  Eigen::Matrix3d A, dA;
  inverse_local(c, phi(1), band, A, &dA);
  return inverse_dot_from(c, A, dA, elementary(c.i, phi(0)).transpose(), phi_dot);
}

EulerRateInverse euler_rate_inverse_along(EulerSequence sequence, const Eigen::Vector3d& phi,
                                          const Eigen::Vector3d& omega, double band) {
  const Chart& c = chart(sequence);
  Eigen::Matrix3d A, dA;
  inverse_local(c, phi(1), band, A, &dA);
  const Eigen::Matrix3d RaT = elementary(c.i, phi(0)).transpose();
  EulerRateInverse r;
  r.inverse = A * RaT;
  r.phi_dot = r.inverse * omega;
  r.inverse_dot = inverse_dot_from(c, A, dA, RaT, r.phi_dot);
  return r;
}

void euler_rates_from_angular(EulerSequence sequence, const Eigen::Vector3d& phi,
                              const Eigen::Vector3d& omega, const Eigen::Vector3d& omega_dot,
                              Eigen::Vector3d& phi_dot, Eigen::Vector3d& phi_ddot, double band) {
  const Eigen::Matrix3d Einv = euler_rate_matrix_inverse(sequence, phi, band);
  phi_dot = Einv * omega;
  phi_ddot = Einv * (omega_dot - euler_rate_matrix_dot(sequence, phi, phi_dot) * phi_dot);
}

double euler_singularity_measure(EulerSequence sequence, const Eigen::Vector3d& phi) {
  return second_angle_terms(chart(sequence), phi(1)).sigma;
}

double euler_singularity_distance(EulerSequence sequence, const Eigen::Vector3d& phi) {
  const double b = phi(1);
  if (chart(sequence).proper) return std::abs(std::remainder(b, kPi));
  return std::abs(std::remainder(b - 0.5 * kPi, kPi));
}

}  // namespace hitrack
