#pragma once
// Truncated Moore–Penrose inverse B⁺_ε and its exact time derivative.
//
// B = U Σ Vᵀ (full SVD: U m×m, V n×n). Singular values σ_i ≤ ε are treated as
// zero (footnote 7 of the paper uses ε = 0.05), the retained set is
// 𝓡 = {i : σ_i > ε}, the discarded one 𝓓, and
//   B⁺_ε = V_𝓡 Σ_𝓡⁻¹ U_𝓡ᵀ.
//
// Derivative at fixed retained rank, with G = Uᵀ Ḃ V (entries outside m×n are 0):
//   d(B⁺_ε) = − V_𝓡 Σ_𝓡⁻¹ G_𝓡𝓡 Σ_𝓡⁻¹ U_𝓡ᵀ
//             + Σ_{i∈𝓡} Σ_{j∈𝓓, j<m} v_i u_jᵀ (σ_i G_ji + σ_j G_ij) / ((σ_i² − σ_j²) σ_i)
//             + Σ_{i∈𝓡} Σ_{j∈𝓓, j<n} v_j u_iᵀ (σ_j G_ji + σ_i G_ij) / ((σ_i² − σ_j²) σ_i)
// No difference of two retained singular values appears, so repeated retained
// values (e.g. a joint task, B = E) are harmless; the only ill-conditioning is
// at σ ≈ ε, where the truncated inverse itself jumps.
//
// The object is a workspace for one shape m×n: construct once, then compute()
// and derivative() allocate nothing.

#include <Eigen/Core>
#include <Eigen/SVD>

namespace hitrack {

/// B⁺_ε and d(B⁺_ε) of an m×n matrix by a full SVD (see the header comment).
/// The accessors are real-time safe.
class TruncatedPinv {
 public:
  /// @param rows  rows of B (≥ 1).
  /// @param cols  columns of B (≥ 1).
  /// @throws std::invalid_argument for rows or cols < 1.
  /// @setup
  TruncatedPinv(int rows, int cols);

  /// Rows of B.
  int rows() const { return rows_; }
  /// Columns of B.
  int cols() const { return cols_; }

  /// Decomposes B (rows×cols) and writes B⁺_ε (cols×rows). Returns the retained
  /// rank |𝓡|. ε ≥ 0. Singular values at or below the round-off level
  /// max(rows, cols)·u·max(σ₁, scale) are discarded too, so ε = 0 means "no
  /// truncation beyond the numerical rank"; `scale` is the size of the matrix B
  /// was projected from (B = A·P can be pure round-off when P ≈ 0).
  /// @param B        the matrix, rows×cols.
  /// @param epsilon  ε ≥ 0.
  /// @param pinv     output B⁺_ε, cols×rows.
  /// @param scale    a size of the matrix B came from, ≥ 0 (0: none).
  /// @pre The sizes are those of the constructor.
  /// @realtime
  int compute(const Eigen::Ref<const Eigen::MatrixXd>& B, double epsilon,
              Eigen::Ref<Eigen::MatrixXd> pinv, double scale = 0.0);

  /// d(B⁺_ε) for the last compute(), at its retained rank.
  /// @param Bdot  Ḃ, rows×cols.
  /// @param out   output d(B⁺_ε), cols×rows.
  /// @pre compute() has run; the sizes are those of the constructor.
  /// @realtime
  void derivative(const Eigen::Ref<const Eigen::MatrixXd>& Bdot, Eigen::Ref<Eigen::MatrixXd> out);

  /// Retained rank of the last compute().
  int rank() const { return rank_; }
  /// Singular values of the last compute(), descending, size min(rows, cols).
  const Eigen::VectorXd& singular_values() const { return sigma_; }
  /// Smallest retained singular value (+inf if none retained).
  double smallest_retained() const;
  /// Largest discarded singular value (0 if none discarded or min(m,n) < 1).
  double largest_discarded() const;
  /// U (rows×rows) and V (cols×cols) of the last compute().
  const Eigen::MatrixXd& U() const { return svd_.matrixU(); }
  const Eigen::MatrixXd& V() const { return svd_.matrixV(); }

 private:
  int rows_, cols_, rank_ = 0;
  Eigen::JacobiSVD<Eigen::MatrixXd> svd_;
  Eigen::MatrixXd input_;  // rows×cols copy of B (see compute())
  Eigen::VectorXd sigma_;
  Eigen::MatrixXd G_;  // rows×cols
  Eigen::MatrixXd W_;  // cols×rows scratch
};

}  // namespace hitrack
