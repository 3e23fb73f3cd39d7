// Euler/Tait–Bryan charts: round trips, the rate map E(φ) and its derivative
// against finite differences of R(φ), the regularised inverse, wrap-around and
// the exact singularities, for all twelve sequences. Also the quaternion
// orientation error used for reporting.

#include <cmath>
#include <random>
#include <set>
#include <string>

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include "hitrack/math/euler_angles.hpp"
#include "hitrack/math/orientation_error.hpp"

namespace hitrack {
namespace {

constexpr double kPi = 3.14159265358979323846;

Eigen::Matrix3d random_rotation(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  return Eigen::Quaterniond(Eigen::Vector4d(n(rng), n(rng), n(rng), n(rng)).normalized())
      .toRotationMatrix();
}

// a = vee(S) for a skew-symmetric S.
Eigen::Vector3d vee(const Eigen::Matrix3d& S) {
  return 0.5 * Eigen::Vector3d(S(2, 1) - S(1, 2), S(0, 2) - S(2, 0), S(1, 0) - S(0, 1));
}

Eigen::Vector3d wrapped(const Eigen::Vector3d& v) {
  return Eigen::Vector3d(wrap_angle(v(0)), wrap_angle(v(1)), wrap_angle(v(2)));
}

// A random φ on the principal branch whose second angle is at least `clearance`
// away from the chart's singular values.
Eigen::Vector3d random_principal_angles(EulerSequence s, double clearance, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-kPi, kPi);
  const double lo = is_proper_euler(s) ? clearance : -0.5 * kPi + clearance;
  const double hi = is_proper_euler(s) ? kPi - clearance : 0.5 * kPi - clearance;
  std::uniform_real_distribution<double> ub(lo, hi);
  return Eigen::Vector3d(u(rng), ub(rng), u(rng));
}

Eigen::Matrix3d elementary(int axis, double angle) {
  return Eigen::AngleAxisd(angle, Eigen::Vector3d::Unit(axis)).toRotationMatrix();
}

class EulerAllSequences : public ::testing::TestWithParam<EulerSequence> {};

TEST_P(EulerAllSequences, RotationIsTheIntrinsicProduct) {
  const EulerSequence s = GetParam();
  const Eigen::Vector3i ax = euler_axes(s);
  const Eigen::Vector3d phi(0.3, -1.1, 2.4);
  const Eigen::Matrix3d expected =
      elementary(ax(0), phi(0)) * elementary(ax(1), phi(1)) * elementary(ax(2), phi(2));
  EXPECT_LT((rotation_from_euler(s, phi) - expected).norm(), 1e-14);
  EXPECT_EQ(is_proper_euler(s), ax(0) == ax(2));
}

TEST_P(EulerAllSequences, RotationToAnglesToRotationOnRandomRotations) {
  const EulerSequence s = GetParam();
  std::mt19937 rng(11 + static_cast<int>(s));
  for (int trial = 0; trial < 500; ++trial) {
    const Eigen::Matrix3d R = random_rotation(rng);
    const Eigen::Vector3d phi = euler_from_rotation(s, R);
    EXPECT_LT((rotation_from_euler(s, phi) - R).norm(), 1e-13) << to_string(s);
    // principal branch
    EXPECT_GT(phi(0), -kPi);
    EXPECT_LE(phi(0), kPi);
    EXPECT_GT(phi(2), -kPi);
    EXPECT_LE(phi(2), kPi);
    if (is_proper_euler(s)) {
      EXPECT_GE(phi(1), 0.0);
      EXPECT_LE(phi(1), kPi);
    } else {
      EXPECT_GE(phi(1), -0.5 * kPi);
      EXPECT_LE(phi(1), 0.5 * kPi);
    }
  }
}

TEST_P(EulerAllSequences, AnglesToRotationToAnglesOnThePrincipalBranch) {
  const EulerSequence s = GetParam();
  std::mt19937 rng(23 + static_cast<int>(s));
  for (int trial = 0; trial < 500; ++trial) {
    const Eigen::Vector3d phi = random_principal_angles(s, 0.01, rng);
    const Eigen::Vector3d back = euler_from_rotation(s, rotation_from_euler(s, phi));
    // near the singularity a and c are conditioned like 1/σ
    EXPECT_LT(wrapped(back - phi).norm(), 1e-12 / std::abs(euler_singularity_measure(s, phi)))
        << to_string(s) << " φ = " << phi.transpose();
  }
}

TEST_P(EulerAllSequences, TheOtherBranchMapsBackToThePrincipalOne) {
  const EulerSequence s = GetParam();
  const Eigen::Vector3d phi(0.4, is_proper_euler(s) ? 1.0 : 0.6, -2.0);
  const Eigen::Vector3d other = is_proper_euler(s)
                                    ? Eigen::Vector3d(phi(0) + kPi, -phi(1), phi(2) + kPi)
                                    : Eigen::Vector3d(phi(0) + kPi, kPi - phi(1), phi(2) + kPi);
  EXPECT_LT((rotation_from_euler(s, other) - rotation_from_euler(s, phi)).norm(), 1e-14);
  EXPECT_LT(wrapped(euler_principal(s, other) - phi).norm(), 1e-12);
}

TEST_P(EulerAllSequences, RateMatrixMatchesFiniteDifferencesOfTheRotation) {
  const EulerSequence s = GetParam();
  std::mt19937 rng(37 + static_cast<int>(s));
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  const double h = 1e-5;
  for (int trial = 0; trial < 100; ++trial) {
    const Eigen::Vector3d phi = random_principal_angles(s, 0.0, rng);
    const Eigen::Vector3d phi_dot(u(rng), u(rng), u(rng));
    // world-frame ω: [ω]× = Ṙ Rᵀ
    const Eigen::Matrix3d R_dot =
        (rotation_from_euler(s, phi + h * phi_dot) - rotation_from_euler(s, phi - h * phi_dot)) /
        (2 * h);
    const Eigen::Vector3d omega = vee(R_dot * rotation_from_euler(s, phi).transpose());
    EXPECT_LT((euler_rate_matrix(s, phi) * phi_dot - omega).norm(), 1e-8) << to_string(s);
  }
}

TEST_P(EulerAllSequences, RateMatrixDerivativeMatchesFiniteDifferences) {
  const EulerSequence s = GetParam();
  std::mt19937 rng(41 + static_cast<int>(s));
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  const double h = 1e-5;
  for (int trial = 0; trial < 100; ++trial) {
    const Eigen::Vector3d phi = random_principal_angles(s, 0.0, rng);
    const Eigen::Vector3d phi_dot(u(rng), u(rng), u(rng));
    const Eigen::Matrix3d fd =
        (euler_rate_matrix(s, phi + h * phi_dot) - euler_rate_matrix(s, phi - h * phi_dot)) /
        (2 * h);
    EXPECT_LT((euler_rate_matrix_dot(s, phi, phi_dot) - fd).norm(), 1e-8) << to_string(s);
  }
}

TEST_P(EulerAllSequences, DeterminantIsTheSingularityMeasure) {
  const EulerSequence s = GetParam();
  std::mt19937 rng(43 + static_cast<int>(s));
  for (int trial = 0; trial < 50; ++trial) {
    const Eigen::Vector3d phi = random_principal_angles(s, 0.0, rng);
    EXPECT_NEAR(std::abs(euler_rate_matrix(s, phi).determinant()),
                std::abs(euler_singularity_measure(s, phi)), 1e-14);
  }
}

TEST_P(EulerAllSequences, InverseIsExactOutsideTheBand) {
  const EulerSequence s = GetParam();
  std::mt19937 rng(47 + static_cast<int>(s));
  for (int trial = 0; trial < 100; ++trial) {
    const Eigen::Vector3d phi = random_principal_angles(s, 0.02, rng);  // |σ| > 0.01
    const Eigen::Matrix3d Einv = euler_rate_matrix_inverse(s, phi);
    const Eigen::Matrix3d E = euler_rate_matrix(s, phi);
    EXPECT_LT((Einv * E - Eigen::Matrix3d::Identity()).norm(),
              1e-14 / std::abs(euler_singularity_measure(s, phi)));
    // the exact inverse (band 0) agrees there
    EXPECT_LT((euler_rate_matrix_inverse(s, phi, 0.0) - Einv).norm(), 1e-14);
  }
}

TEST_P(EulerAllSequences, InverseDerivativeMatchesFiniteDifferencesInAndOutOfTheBand) {
  const EulerSequence s = GetParam();
  std::mt19937 rng(53 + static_cast<int>(s));
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  const double band = 0.05, h = 1e-6;
  const double singular = is_proper_euler(s) ? 0.0 : 0.5 * kPi;
  int inside = 0;
  for (int trial = 0; trial < 200; ++trial) {
    Eigen::Vector3d phi = random_principal_angles(s, 0.0, rng);
    // half of the samples inside the band, clear of its edge (h_δ is C¹, not C², there)
    if (trial % 2 == 0) phi(1) = singular + 0.045 * (u(rng) / 2.0);
    const double sigma = std::abs(euler_singularity_measure(s, phi));
    if (std::abs(sigma - band) < 1e-3) continue;
    if (sigma < band) ++inside;
    const Eigen::Vector3d phi_dot(u(rng), u(rng), u(rng));
    const Eigen::Matrix3d fd = (euler_rate_matrix_inverse(s, phi + h * phi_dot, band) -
                                euler_rate_matrix_inverse(s, phi - h * phi_dot, band)) /
                               (2 * h);
    const Eigen::Matrix3d exact = euler_rate_matrix_inverse_dot(s, phi, phi_dot, band);
    EXPECT_LT((exact - fd).norm(), 1e-6 * (1.0 + fd.norm())) << to_string(s) << " σ = " << sigma;
    // the combined form: the same three quantities, with φ̇ from an angular velocity
    const Eigen::Vector3d omega = euler_rate_matrix(s, phi) * phi_dot;
    const EulerRateInverse r = euler_rate_inverse_along(s, phi, omega, band);
    const Eigen::Matrix3d Einv = euler_rate_matrix_inverse(s, phi, band);
    EXPECT_EQ(r.inverse, Einv);
    EXPECT_EQ(r.phi_dot, Einv * omega);
    EXPECT_LT((r.inverse_dot - euler_rate_matrix_inverse_dot(s, phi, r.phi_dot, band)).norm(),
              1e-14 * (1.0 + exact.norm()));
  }
  EXPECT_GT(inside, 50);
}

TEST_P(EulerAllSequences, FiniteAndRoundTrippingAtTheExactSingularities) {
  const EulerSequence s = GetParam();
  const double band = kDefaultEulerSingularBand;
  const double singular_values[2] = {is_proper_euler(s) ? 0.0 : 0.5 * kPi,
                                     is_proper_euler(s) ? kPi : -0.5 * kPi};
  for (double b : singular_values) {
    const Eigen::Vector3d phi(0.7, b, -0.4);
    const Eigen::Matrix3d R = rotation_from_euler(s, phi);
    const Eigen::Vector3d back = euler_from_rotation(s, R);
    ASSERT_TRUE(back.allFinite());
    EXPECT_LT((rotation_from_euler(s, back) - R).norm(), 1e-13) << to_string(s) << " b = " << b;
    EXPECT_NEAR(back(2), 0.0, 1e-12) << "the convention c = 0 at the singularity";
    EXPECT_NEAR(euler_singularity_distance(s, back), 0.0, 1e-12);
    const Eigen::Matrix3d Einv = euler_rate_matrix_inverse(s, back, band);
    const Eigen::Matrix3d Einv_dot =
        euler_rate_matrix_inverse_dot(s, back, Eigen::Vector3d(0.3, -0.5, 0.8), band);
    ASSERT_TRUE(Einv.allFinite());
    ASSERT_TRUE(Einv_dot.allFinite());
    // at σ = 0 the unresolvable row vanishes, the inverse has rank 2, and the
    // resolvable rates are still exact: E E⁻¹ E = E on the two retained columns
    // (in floating point σ(b) is ~1e−16, not 0, and h_δ ≈ 2σ/δ² ~ 1e−12)
    Eigen::JacobiSVD<Eigen::Matrix3d> svd(Einv);
    EXPECT_NEAR(svd.singularValues()(2), 0.0, 1e-10);
    EXPECT_GT(svd.singularValues()(1), 0.5);
    const Eigen::Matrix3d E = euler_rate_matrix(s, back);
    EXPECT_LT((E * Einv * E - E).norm(), 1e-12);
  }
  // bounded everywhere inside the band: |h_δ| ≤ 1.09/δ
  for (double off = -band; off <= band; off += band / 50) {
    const Eigen::Vector3d phi(0.7, singular_values[0] + off, -0.4);
    EXPECT_LT(euler_rate_matrix_inverse(s, phi, band).norm(), 2.0 * (1.09 / band + 2.0));
  }
}

TEST_P(EulerAllSequences, RatesFromAngularVelocityInvertTheRateMap) {
  const EulerSequence s = GetParam();
  std::mt19937 rng(59 + static_cast<int>(s));
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  for (int trial = 0; trial < 50; ++trial) {
    const Eigen::Vector3d phi = random_principal_angles(s, 0.1, rng);
    const Eigen::Vector3d phi_dot(u(rng), u(rng), u(rng)), phi_ddot(u(rng), u(rng), u(rng));
    // ω = E φ̇, ω̇ = Ė φ̇ + E φ̈
    const Eigen::Vector3d omega = euler_rate_matrix(s, phi) * phi_dot;
    const Eigen::Vector3d omega_dot =
        euler_rate_matrix_dot(s, phi, phi_dot) * phi_dot + euler_rate_matrix(s, phi) * phi_ddot;
    Eigen::Vector3d rate, acceleration;
    euler_rates_from_angular(s, phi, omega, omega_dot, rate, acceleration);
    EXPECT_LT((rate - phi_dot).norm(), 1e-12);
    EXPECT_LT((acceleration - phi_ddot).norm(), 1e-11);
  }
}

TEST_P(EulerAllSequences, WrapAroundNearPlusMinusPi) {
  const EulerSequence s = GetParam();
  const double b = is_proper_euler(s) ? 1.0 : 0.4;
  // two rotations that differ by 2e−9 in the first angle, on either side of ±π
  const Eigen::Vector3d lo = euler_from_rotation(s, rotation_from_euler(s, {kPi - 1e-9, b, 0.2}));
  const Eigen::Vector3d hi = euler_from_rotation(s, rotation_from_euler(s, {-kPi + 1e-9, b, 0.2}));
  EXPECT_NEAR(lo(0), kPi - 1e-9, 1e-12);
  EXPECT_NEAR(hi(0), -kPi + 1e-9, 1e-12);
  EXPECT_NEAR(wrap_angle(lo(0) - hi(0)), -2e-9, 1e-12);
  EXPECT_NEAR(wrap_angle(hi(0) - lo(0)), 2e-9, 1e-12);
  // the same for the third angle
  const Eigen::Vector3d c_lo = euler_from_rotation(s, rotation_from_euler(s, {0.2, b, kPi - 1e-9}));
  const Eigen::Vector3d c_hi =
      euler_from_rotation(s, rotation_from_euler(s, {0.2, b, -kPi + 1e-9}));
  EXPECT_NEAR(wrap_angle(c_lo(2) - c_hi(2)), -2e-9, 1e-12);
}

INSTANTIATE_TEST_SUITE_P(AllTwelve, EulerAllSequences, ::testing::ValuesIn(kAllEulerSequences),
                         [](const ::testing::TestParamInfo<EulerSequence>& info) {
                           return std::string(to_string(info.param));
                         });

TEST(EulerAngles, PaperChartsAreSingularWhereSectionVIISays) {
  // φ_ZYZ: second angle 0; φ_XYZ: second angle ±π/2
  EXPECT_TRUE(is_proper_euler(EulerSequence::ZYZ));
  EXPECT_FALSE(is_proper_euler(EulerSequence::XYZ));
  EXPECT_NEAR(euler_singularity_measure(EulerSequence::ZYZ, {0.3, 0.0, 0.1}), 0.0, 1e-15);
  EXPECT_NEAR(euler_singularity_measure(EulerSequence::XYZ, {0.3, 0.5 * kPi, 0.1}), 0.0, 1e-15);
  EXPECT_NEAR(std::abs(euler_singularity_measure(EulerSequence::XYZ, {0.3, 0.0, 0.1})), 1.0, 1e-15);
  EXPECT_NEAR(std::abs(euler_singularity_measure(EulerSequence::ZYZ, {0.3, 0.5 * kPi, 0.1})), 1.0,
              1e-15);
  // for a rotation about y alone both charts give the angle as their second one
  const Eigen::Matrix3d Ry = elementary(1, 0.8);
  EXPECT_NEAR(euler_from_rotation(EulerSequence::ZYZ, Ry)(1), 0.8, 1e-14);
  EXPECT_NEAR(euler_from_rotation(EulerSequence::XYZ, Ry)(1), 0.8, 1e-14);
}

TEST(EulerAngles, SingularityDistance) {
  const EulerSequence zyz = EulerSequence::ZYZ, xyz = EulerSequence::XYZ;
  EXPECT_NEAR(euler_singularity_distance(zyz, {1.0, 0.1, 2.0}), 0.1, 1e-15);
  EXPECT_NEAR(euler_singularity_distance(zyz, {1.0, -0.1, 2.0}), 0.1, 1e-15);
  EXPECT_NEAR(euler_singularity_distance(zyz, {1.0, kPi - 0.2, 2.0}), 0.2, 1e-15);
  EXPECT_NEAR(euler_singularity_distance(zyz, {1.0, 0.5 * kPi, 2.0}), 0.5 * kPi, 1e-15);
  EXPECT_NEAR(euler_singularity_distance(xyz, {1.0, 1.5, 2.0}), 0.5 * kPi - 1.5, 1e-15);
  EXPECT_NEAR(euler_singularity_distance(xyz, {1.0, -1.5, 2.0}), 0.5 * kPi - 1.5, 1e-15);
  EXPECT_NEAR(euler_singularity_distance(xyz, {1.0, 0.0, 2.0}), 0.5 * kPi, 1e-15);
}

TEST(EulerAngles, WrapAngleRange) {
  EXPECT_DOUBLE_EQ(wrap_angle(kPi), kPi);
  EXPECT_DOUBLE_EQ(wrap_angle(-kPi), kPi);
  EXPECT_NEAR(wrap_angle(3 * kPi), kPi, 1e-15);
  EXPECT_NEAR(wrap_angle(-kPi + 1e-12), -kPi + 1e-12, 1e-15);
  EXPECT_DOUBLE_EQ(wrap_angle(0.0), 0.0);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-50.0, 50.0);
  for (int trial = 0; trial < 1000; ++trial) {
    const double x = u(rng);
    const double w = wrap_angle(x);
    EXPECT_GT(w, -kPi);
    EXPECT_LE(w, kPi);
    EXPECT_NEAR(std::remainder(x - w, 2 * kPi), 0.0, 1e-12);
  }
  EXPECT_TRUE(std::isnan(wrap_angle(std::nan(""))));
}

TEST(EulerAngles, SequenceNames) {
  for (EulerSequence s : kAllEulerSequences) {
    EXPECT_EQ(euler_sequence_from_string(to_string(s)), s);
  }
  EXPECT_EQ(euler_sequence_from_string("zyz"), EulerSequence::ZYZ);
  try {
    euler_sequence_from_string("ZZY");
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'ZZY'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("XYZ"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("ZYZ"), std::string::npos) << e.what();
  }
}

// ------------------------------------------------------------------ orientation error

TEST(OrientationError, IsTheVectorPartOfTheErrorQuaternion) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0.0, kPi);
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::Matrix3d Rd = random_rotation(rng);
    Eigen::Vector3d axis = random_rotation(rng).col(0);
    const double angle = u(rng);
    const Eigen::Matrix3d R = Eigen::AngleAxisd(angle, axis).toRotationMatrix() * Rd;
    const Eigen::Vector3d e = orientation_error(R, Rd);
    EXPECT_LT((e - std::sin(angle / 2) * axis).norm(), 1e-12);
    EXPECT_NEAR(orientation_error_angle(R, Rd), angle, 1e-9);
    // quaternion form, with either sign of the inputs
    const Eigen::Quaterniond q(R), qd(Rd);
    const Eigen::Quaterniond minus_q(-q.w(), -q.x(), -q.y(), -q.z());
    EXPECT_LT((orientation_error(minus_q, qd) - e).norm(), 1e-12);
    // body-frame error has the same norm
    const Eigen::Quaterniond body(Eigen::Matrix3d(Rd.transpose() * R));
    EXPECT_NEAR(body.vec().norm(), e.norm(), 1e-12);
  }
  EXPECT_LT(orientation_error(Eigen::Matrix3d::Identity(), Eigen::Matrix3d::Identity()).norm(),
            1e-16);
  // half a turn: |e_O| = 1
  const Eigen::Matrix3d half = elementary(2, kPi);
  EXPECT_NEAR(orientation_error(half, Eigen::Matrix3d::Identity()).norm(), 1.0, 1e-12);
  EXPECT_NEAR(orientation_error_angle(half, Eigen::Matrix3d::Identity()), kPi, 1e-12);
}

TEST(OrientationError, SmallErrorsHaveTheSignOfActualMinusDesired) {
  const Eigen::Vector3d delta(1e-4, -2e-4, 3e-4);
  const Eigen::Matrix3d Rd = elementary(0, 0.4) * elementary(1, -0.2);
  const Eigen::Matrix3d R = Eigen::AngleAxisd(delta.norm(), delta.normalized()) * Rd;
  EXPECT_LT((orientation_error(R, Rd) - 0.5 * delta).norm(), 1e-11);
}

// The name of each sequence is its table of axes: "XZY" means R_x(a) R_z(b) R_y(c).
// Read from the letters of the name, independently of the library's axis
// table, for all twelve (not only the paper's ZYZ and XYZ), and the lower-case
// names parse too.
TEST(EulerAngles, EveryNameIsItsAxisSequence) {
  const Eigen::Vector3d phi(0.7, 0.4, -1.3);
  int checked = 0;
  for (EulerSequence s : kAllEulerSequences) {
    const std::string name = to_string(s);
    ASSERT_EQ(name.size(), 3u);
    Eigen::Matrix3d expected = Eigen::Matrix3d::Identity();
    std::string lower;
    for (int k = 0; k < 3; ++k) {
      const int axis = name[k] - 'X';
      ASSERT_TRUE(axis >= 0 && axis <= 2) << name;
      EXPECT_EQ(euler_axes(s)(k), axis) << name;
      expected =
          expected * Eigen::AngleAxisd(phi(k), Eigen::Vector3d::Unit(axis)).toRotationMatrix();
      lower += static_cast<char>(name[k] - 'X' + 'x');
    }
    EXPECT_LT((rotation_from_euler(s, phi) - expected).norm(), 1e-14) << name;
    EXPECT_EQ(is_proper_euler(s), name[0] == name[2]) << name;
    EXPECT_EQ(euler_sequence_from_string(lower), s) << lower;
    // the singular second angle the name implies: 0 (proper Euler), π/2 (Tait–Bryan)
    const double b_singular = name[0] == name[2] ? 0.0 : 0.5 * kPi;
    EXPECT_NEAR(euler_singularity_measure(s, {0.2, b_singular, -0.4}), 0.0, 1e-15) << name;
    ++checked;
  }
  EXPECT_EQ(checked, 12);
  // the twelve names are distinct and cover every valid sequence
  std::set<std::string> names;
  for (EulerSequence s : kAllEulerSequences) names.insert(to_string(s));
  EXPECT_EQ(names.size(), 12u);
}

}  // namespace
}  // namespace hitrack
