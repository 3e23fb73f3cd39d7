#pragma once
// The control laws (20) and (22) on a computed StackDecomposition:
//
//   v = J̄ q̇,  w = T⁻¹ ẋ_d,  v_d = Π w,  v_r = v_d − K x̃,  s = v − v_r
//   K = Π K′ Π,  D = Π D′ Π,  Λ = J̄⁺ᵀ M J̄⁺,  Γ = J̄⁺ᵀ(C J̄⁺ + M d(J̄⁺))   (16)–(18)
//   v̇_r = Π̇ w + Π T⁻¹(ẍ_d − Ṫ w) − K̇ x̃ − K (J q̇ − ẋ_d),  K̇ = Π̇K′Π + ΠK′Π̇
//   (20)  τ = g + J̄ᵀ(Λ v̇_r + Γ_d v_r + (Γ − Γ_d) v − D s)     Decoupled
//   (22)  τ = g + J̄ᵀ(Λ v̇_r + Γ v_r − D s)                     Feedforward
//
// Cost. Nothing m×m is formed or applied. Π, Π̇, K′, D′, Λ_i and Γ_d are
// block-diagonal and T is lower block-triangular, so the law is one pass over
// the tasks: T⁻¹ by block forward substitution (w_i = ẋ_d,i − J_i Σ_{j<i} J̄_j⁺ w_j,
// and ẇ_i alike with Ṫ w from J̇ and d(J̄⁺)), the block products per task, and
// the n-vectors J̄⁺w, J̄⁺v̇_r, ... accumulated on the way; then Λ v̇_r + Γ x =
// J̄⁺ᵀ(M(J̄⁺v̇_r + d(J̄⁺)x) + C J̄⁺x) at once. That is O(n² r + n m + Σm_i²) per
// step (instead of O(n²m + m²) with the blocks formed and T solved).
// Tasks of rank 0 cost nothing beyond v_i = 0; a task of rank 1 handed over
// as outer products (StackDecomposition::rank_one) costs dot products where
// its blocks would cost n×m_i and m_i×m_i products.
// Everything is sized at construction; evaluate() allocates nothing.

#include <limits>
#include <vector>

#include <Eigen/Core>

#include "hitrack/control/stack_decomposition.hpp"
#include "hitrack/control/stack_law.hpp"

namespace hitrack {

enum class ControlLaw { Decoupled /* (20) */, Feedforward /* (22) */ };
/// "decoupled" or "feedforward" (a static string).
/// @realtime
const char* to_string(ControlLaw law);

/// Law (20) or (22) on a StackDecomposition, with its workspace sized once.
class TrackingLaw final : public StackLaw {
 public:
  /// `gains` has one entry per task of `layout`, sized like the task; they are
  /// not checked here (TrackingController does, with the task names).
  /// @param dof     n, the number of joints.
  /// @param layout  the stack's task dimensions m_i.
  /// @param gains   one entry per task: K′_i and D′_i (m_i×m_i) or a damping factor.
  /// @param law     (20) or (22).
  /// @pre Each gain is m_i×m_i symmetric positive definite, the damping factor
  ///      > 0 where D′_i is empty.
  /// @throws std::out_of_range if `gains` has fewer entries than `layout` tasks.
  /// @setup
  TrackingLaw(int dof, StackLayout layout, const std::vector<LawGains>& gains, ControlLaw law);

  /// (20) or (22).
  /// @realtime
  ControlLaw law() const { return law_; }
  /// "decoupled" or "feedforward".
  const char* name() const override { return to_string(law_); }
  /// Evaluates the law: v, v_r, s and τ from the decomposition and the inputs
  /// (StackLaw::evaluate()).
  /// @realtime
  void evaluate(const StackDecomposition& d, const LawInputs& in, const LawOutputs& out) override;
  /// The limiter on τ = g + Σ J̄_iᵀ f_i, with the shares J̄_iᵀ f_i.
  /// @realtime
  const TorqueLimitReport& limit(TorqueLimiter& limiter, const StackDecomposition& d,
                                 const LawInputs& in, Eigen::Ref<Eigen::VectorXd> tau) override {
    return limiter.apply(*in.g, d.jbar, f_, tau);
  }
  /// The task forces f of the last evaluate(), size m: τ = g + J̄ᵀ f, so
  /// J̄_iᵀ f_i is task i's share of the torque (what TorqueLimiter scales).
  /// @realtime
  const Eigen::VectorXd& task_forces() const { return f_; }
  /// Replaces task i's gains for the next evaluate(). Not checked here (the
  /// controller checks them, TrackingController::set_gains()).
  /// @param i  the task, 0 … r − 1.
  /// @param stiffness  K′_i, m_i×m_i.
  /// @param damping    D′_i, m_i×m_i, or empty for D′_i = damping_factor·Λ_i.
  /// @param damping_factor, max_feedback_velocity  as in LawGains.
  /// @pre 0 ≤ i < r and the sizes as stated.
  /// @realtime
  void set_gains(int i, const Eigen::Ref<const Eigen::MatrixXd>& stiffness,
                 const Eigen::Ref<const Eigen::MatrixXd>& damping, double damping_factor,
                 double max_feedback_velocity) override;

 private:
  template <int N>
  struct Pass;  // n-sized views of one evaluation's inputs and accumulators
  template <int N>
  void evaluate_sized(const StackDecomposition& d, const LawInputs& in, const LawOutputs& out);
  /// Everything of task i with its dimension Mi fixed at compile time where it can be.
  template <int N, int Mi>
  void task_terms(Pass<N>& pass, int i, const LawInputs& in, const LawOutputs& out);
  /// Block i of w = T⁻¹ ẋ_d and of ẇ (15), from the n-vectors accumulated so far.
  template <int N, int Mi>
  void substitute(Pass<N>& pass, int i, const LawInputs& in);
  /// The same for a task of rank 1 in outer-product form (StackDecomposition::rank_one).
  template <int N, int Mi>
  void rank_one_terms(Pass<N>& pass, int i, const LawInputs& in, const LawOutputs& out);

  ControlLaw law_;
  StackLayout layout_;
  Eigen::MatrixXd Kp_, Dp_fixed_;       // m×m, block-diagonal K′ and fixed D′ blocks
  std::vector<double> damping_factor_;  // per task; 0 where D′ is fixed
  std::vector<double> feedback_bound_;  // per task ρ_i; +inf: the paper's law
  // m-vectors, read and written by blocks: w, ẇ, x̃̇ = J q̇ − ẋ_d, v̇_r, f, scratch,
  // and k = K′Π x̃ with its derivative where a feedback bound is set
  Eigen::VectorXd w_, wdot_, xtilde_dot_, vr_dot_, f_, a_, b_, k_, k_dot_;
  static constexpr int kPassVectors = 7;  // u, u2, y, p, p_dot and two scratch (Pass)
  Eigen::MatrixXd nv_;                    // n × kPassVectors
};

}  // namespace hitrack
