#pragma once
// References whose targets arrive while the controller runs: a target set by
// the control loop itself each cycle, or a stream of timestamped samples from
// another thread (a planner, a teleoperation device, a vision system) handed
// over without a lock.
//
// Thread-safety contract (docs/realtime.md):
//   ReferenceMailbox  exactly one writer thread calls publish(); exactly one
//                     reader thread calls acquire(), front() and latest(); both
//                     fixed for the mailbox's life (they may be one thread).
//                     dim() from any thread. Construction and destruction
//                     happen while neither thread uses the mailbox.
//   StreamedReference every member, set() included, belongs to the control
//                     thread (the thread that calls TrackingController::step(),
//                     which calls evaluate()); it is its mailbox's reader.
//
// Nothing here allocates, locks or throws after construction.

#include <atomic>
#include <cstdint>
#include <limits>
#include <memory>

#include <Eigen/Core>

#include "hitrack/reference/reference.hpp"

namespace hitrack {

/// Which derivatives a sample carries; the others are estimated by the reader
/// (StreamedReference: see there).
enum class SampleOrder {
  position = 0,      // x only
  velocity = 1,      // x, ẋ
  acceleration = 2,  // x, ẋ, ẍ
};

/// One timestamped target x_d, ẋ_d, ẍ_d of fixed dimension m.
struct ReferenceSample {
  /// The time the sample is valid at, s, on the controller's clock (the t that
  /// TrackingController::step() is given).
  double time = 0.0;
  /// 1 for the first accepted publish() of a mailbox, +1 for each next one;
  /// 0 = no sample yet.
  std::uint64_t sequence = 0;
  /// Which of x, ẋ, ẍ were given (the others are zero here).
  SampleOrder order = SampleOrder::position;
  Eigen::VectorXd x, xd, xdd;  // m each
};

/// Lock-free single-producer/single-consumer hand-over of the newest sample
/// (a triple buffer): the writer fills its own back buffer and exchanges it
/// with the middle one in one atomic operation, marking it fresh; the reader
/// exchanges the middle buffer with its own front buffer when it is fresh. The
/// writer never waits for the reader and the reader never sees a half-written
/// sample; samples the reader did not pick up in time are overwritten (only
/// the newest matters).
///
/// Contract: exactly one writer thread (publish()) and one reader thread
/// (acquire(), front(), latest()), fixed for the mailbox's life; dim() from
/// any thread. Shared between them by std::shared_ptr (its reference count is
/// atomic, the mailbox outlives both).
class ReferenceMailbox {
 public:
  /// Sizes the three buffers once.
  /// @param dim  m (≥ 1), the dimension of every sample.
  /// @throws std::invalid_argument for dim < 1.
  /// @setup
  explicit ReferenceMailbox(int dim);
  ReferenceMailbox(const ReferenceMailbox&) = delete;
  ReferenceMailbox& operator=(const ReferenceMailbox&) = delete;

  /// m. Any thread.
  /// @realtime
  int dim() const { return dim_; }

  /// Writer thread: hands over a sample with x only (ẋ, ẍ estimated by the reader).
  /// @param time  the sample's time on the controller's clock, s; finite and
  ///              not earlier than the previous accepted sample's.
  /// @param x     x_d, size dim(), finite.
  /// @return false (nothing handed over) for a wrong size, a non-finite value or
  ///         a time earlier than the previous sample's; true otherwise.
  /// @realtime No allocation, no lock, no wait (one atomic exchange).
  bool publish(double time, const Eigen::Ref<const Eigen::VectorXd>& x);
  /// Writer thread: as above, with ẋ_d (ẍ estimated by the reader).
  /// @realtime
  bool publish(double time, const Eigen::Ref<const Eigen::VectorXd>& x,
               const Eigen::Ref<const Eigen::VectorXd>& xd);
  /// Writer thread: as above, with ẋ_d and ẍ_d.
  /// @realtime
  bool publish(double time, const Eigen::Ref<const Eigen::VectorXd>& x,
               const Eigen::Ref<const Eigen::VectorXd>& xd,
               const Eigen::Ref<const Eigen::VectorXd>& xdd);

  /// Reader thread: takes the newest sample if one arrived since the last
  /// acquire(); front() is then that sample.
  /// @return true if front() changed.
  /// @realtime No allocation, no lock, no wait.
  bool acquire();
  /// Reader thread: the sample taken by the last successful acquire()
  /// (sequence 0 before the first). Valid until the reader's next acquire().
  /// @realtime
  const ReferenceSample& front() const { return buffers_[front_]; }
  /// Reader thread: acquire(), then copies front() into `out`.
  /// @param out  receives the newest sample; allocation-free when its vectors
  ///             already have size dim().
  /// @return true if a sample was ever published (out.sequence ≥ 1).
  /// @realtime (with `out` presized)
  bool latest(ReferenceSample& out);

 private:
  bool hand_over(double time, SampleOrder order);
  // the shared word: bits 0–1 index of the middle buffer, bit 2 "fresh"
  static constexpr unsigned kIndexMask = 3u, kFresh = 4u;
  int dim_;
  ReferenceSample buffers_[3];
  // writer-only state
  unsigned back_ = 1;
  std::uint64_t published_ = 0;
  double last_time_;
  // on its own cache line: the only word both threads write
  alignas(64) std::atomic<unsigned> middle_{2};
  // reader-only state, away from the writer's line
  alignas(64) unsigned front_ = 0;
};

/// How StreamedReference fills the time between samples.
enum class Extrapolation {
  /// x_d = x_k + ẋ_k τ + ½ ẍ_k τ², ẋ_d = ẋ_k + ẍ_k τ, ẍ_d = ẍ_k with τ = t − t_k
  /// the sample's age: exact for motions up to quadratic in time, and for a
  /// smooth stream the jump at the next sample is O(jerk·Δt³) (for a 100 Hz
  /// stream of a 0.1 m circle at 0.5 rad/s, 2e-9 m).
  constant_acceleration,
  /// x_d, ẋ_d, ẍ_d = the newest sample as it is, whatever its age: a staircase
  /// in x_d that lags the stream by up to one sample period (for comparison,
  /// and for streams whose derivatives are not to be trusted).
  hold_sample,
};

struct StreamedReferenceSettings {
  /// Beyond this age (t − t_k, s, > 0) the newest sample is stale: x_d holds
  /// still at the value extrapolated to age max_age, ẋ_d = ẍ_d = 0.
  double max_age = 0.05;
  Extrapolation extrapolation = Extrapolation::constant_acceleration;
  /// Position-only samples: true estimates ẋ and ẍ at t_k from the parabola
  /// through the three newest samples (exact for quadratic motion; noise in
  /// x reaches ẍ amplified by about 4/Δt², 4·10⁴ at 100 Hz); false takes ẋ as
  /// the backward difference of the two newest (half a period late) and
  /// ẍ = 0, for noisy measured targets. See the class comment.
  bool estimate_acceleration = true;
};

/// A Reference whose target is set at run time: by the control loop itself
/// (set(), between steps) or from a ReferenceMailbox that another thread
/// publishes to (read at each evaluate()).
///
/// At evaluate(t): a new mailbox sample, if any, becomes the current sample;
/// then a set() since the last evaluate(), if any, becomes the current sample,
/// stamped with this t (the control thread's own decision is the more recent
/// one). The output is the current sample extrapolated to its age
/// τ = t − t_k (Extrapolation; τ < 0, a sample stamped ahead of the
/// controller's clock, is evaluated at τ = 0). When τ > max_age, or before the
/// first sample, the reference is stale: x_d holds still (at the initial value
/// before the first sample, else at the value extrapolated to τ = max_age, so
/// x_d stays continuous; with hold_sample, at the sample), ẋ_d = ẍ_d = 0, stale() is true and
/// stale_evaluations() counts it.
///
/// Derivatives a sample does not carry (SampleOrder) are estimated from the
/// newest samples of one stretch of the stream (consecutive samples at most
/// max_age apart). A position-only stream: ẋ and ẍ at t_k from the parabola
/// through the three newest samples, ẍ = 2 (d_k − d_{k−1})/(h_k + h_{k−1}),
/// ẋ = d_k + ẍ h_k/2 with d_k = (x_k − x_{k−1})/h_k and h_k = t_k − t_{k−1}
/// (with settings().estimate_acceleration false, or from only two samples:
/// ẋ = d_k, ẍ = 0). For a 0.1 m circle at 0.5 rad/s streamed at 100 Hz into
/// the 1 kHz loop of the tests, ẍ = 0 instead of the parabola leaves a
/// tracking error of 1.0e-4 m instead of 4e-7 m: the missing feedforward.
/// A position-and-velocity stream: ẍ by the backward difference of ẋ. A
/// sample that starts a stretch gets zero for what it lacks.
///
/// Threads: every member belongs to the control thread (see the file comment).
class StreamedReference final : public Reference {
 public:
  /// Fed by set() only.
  /// @param initial   x_d before the first set(), size m ≥ 1, finite.
  /// @param settings  max_age (> 0, finite) and the extrapolation.
  /// @throws std::invalid_argument for an empty or non-finite initial value or
  ///         a max_age that is not positive and finite.
  /// @setup
  explicit StreamedReference(const Eigen::VectorXd& initial,
                             const StreamedReferenceSettings& settings = {});
  /// Fed by a mailbox (and set(), which takes precedence when both arrive
  /// before one evaluate()). This reference is the mailbox's reader.
  /// @param mailbox   not null, dim() = initial.size().
  /// @param initial   x_d before the first sample, size m ≥ 1, finite.
  /// @param settings  max_age (> 0, finite) and the extrapolation.
  /// @throws std::invalid_argument as above, and for a null mailbox or one of
  ///         another dimension.
  /// @setup
  StreamedReference(std::shared_ptr<ReferenceMailbox> mailbox, const Eigen::VectorXd& initial,
                    const StreamedReferenceSettings& settings = {});

  /// Control thread, between steps: the target for the next evaluate(), which
  /// stamps it with its own t; ẋ_d and ẍ_d estimated as for a position-only
  /// mailbox sample (see the class comment).
  /// @param x  x_d, size dim(), finite.
  /// @return false (nothing changed) for a wrong size or a non-finite value.
  /// @realtime
  bool set(const Eigen::Ref<const Eigen::VectorXd>& x);
  /// As set(x), with ẋ_d given (ẍ_d estimated).
  /// @param x, xd  x_d and ẋ_d, size dim() each, finite.
  /// @return false (nothing changed) for a wrong size or a non-finite value.
  /// @realtime
  bool set(const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>& xd);
  /// As set(x), with ẋ_d and ẍ_d given.
  /// @param x, xd, xdd  x_d, ẋ_d and ẍ_d, size dim() each, finite.
  /// @return false (nothing changed) for a wrong size or a non-finite value.
  /// @realtime
  bool set(const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>& xd,
           const Eigen::Ref<const Eigen::VectorXd>& xdd);

  /// As Reference::evaluate() (see the class comment). A non-finite t gives
  /// the current sample itself (the controller reports non_finite_input).
  /// @realtime No allocation, no lock, no throw.
  void evaluate(double t, Eigen::Ref<Eigen::VectorXd> x, Eigen::Ref<Eigen::VectorXd> xd,
                Eigen::Ref<Eigen::VectorXd> xdd) override;

  /// t_k of the current sample, s; −inf before the first one.
  /// @realtime
  double sample_time() const { return has_sample_ ? current_.time : -kInf; }
  /// t − sample_time(), s; +inf before the first sample.
  /// @realtime
  double age(double t) const { return has_sample_ ? t - current_.time : kInf; }
  /// Whether the last evaluate() was stale (true before the first evaluate()).
  /// @realtime
  bool stale() const { return stale_; }
  /// How many evaluate() calls were stale.
  /// @realtime
  std::uint64_t stale_evaluations() const { return stale_evaluations_; }
  /// How many samples (mailbox samples and set() targets) became current.
  /// @realtime
  std::uint64_t samples_received() const { return samples_received_; }
  /// The mailbox's sequence number of the current sample (0: none, or set()).
  /// @realtime
  std::uint64_t sequence() const { return current_.sequence; }
  const StreamedReferenceSettings& settings() const { return settings_; }

 private:
  static constexpr double kInf = std::numeric_limits<double>::infinity();
  // the one constructor both public ones delegate to (the int tells it apart)
  StreamedReference(std::shared_ptr<ReferenceMailbox> mailbox, const Eigen::VectorXd& initial,
                    const StreamedReferenceSettings& settings, int);
  bool stage(const Eigen::Ref<const Eigen::VectorXd>& x,
             const Eigen::Ref<const Eigen::VectorXd>* xd,
             const Eigen::Ref<const Eigen::VectorXd>* xdd);
  void take(const ReferenceSample& sample);  // makes `sample` current, estimating derivatives

  std::shared_ptr<ReferenceMailbox> mailbox_;
  StreamedReferenceSettings settings_;
  Eigen::VectorXd initial_;
  ReferenceSample current_, previous_, pending_;
  bool has_sample_ = false, has_previous_ = false, has_pending_ = false;
  // position-only streams: the backward difference of the last interval and
  // that interval's length (for the parabola through three samples)
  Eigen::VectorXd slope_;
  double slope_interval_ = 0.0;
  bool has_slope_ = false;
  bool stale_ = true;
  std::uint64_t stale_evaluations_ = 0, samples_received_ = 0;
};

}  // namespace hitrack
