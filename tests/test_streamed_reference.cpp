// Online references: the lock-free mailbox (newest sample handed over, never a
// torn one), StreamedReference's extrapolation, stale hold and estimated
// derivatives, and the closed loop that shows them at work: a target streamed from
// a second thread at 100 Hz into a 1 kHz loop on a simulated clock.

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <memory>
#include <thread>
#include <vector>

#include <Eigen/Core>

#include "hitrack/control/controller.hpp"
#include "hitrack/model/native_model.hpp"
#include "hitrack/reference/streamed_reference.hpp"
#include "hitrack/sim/model_plant.hpp"
#include "hitrack/tasks/joint_task.hpp"
#include "hitrack/tasks/position_task.hpp"
#include "robot_test_support.hpp"

using namespace hitrack;
using hitrack::test::expect_message;
using hitrack::test::robot_path;

namespace {

Eigen::VectorXd vec(std::initializer_list<double> v) {
  Eigen::VectorXd out(static_cast<Eigen::Index>(v.size()));
  Eigen::Index i = 0;
  for (double e : v) out(i++) = e;
  return out;
}

struct Eval {
  Eigen::VectorXd x, xd, xdd;
};
Eval eval(StreamedReference& r, double t) {
  Eval e{Eigen::VectorXd(r.dim()), Eigen::VectorXd(r.dim()), Eigen::VectorXd(r.dim())};
  r.evaluate(t, e.x, e.xd, e.xdd);
  return e;
}

// Spins (yielding) until `ready()` or until a wall-clock deadline, so that a
// broken hand-over fails the test instead of hanging it.
template <typename F>
bool wait_until(F ready, double seconds = 60.0) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (!ready()) {
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::yield();
  }
  return true;
}

}  // namespace

// ---------------------------------------------------------------- mailbox

TEST(ReferenceMailbox, HandsOverTheNewestSampleOnce) {
  ReferenceMailbox box(2);
  EXPECT_EQ(box.dim(), 2);
  EXPECT_FALSE(box.acquire());  // nothing published yet
  EXPECT_EQ(box.front().sequence, 0u);

  ASSERT_TRUE(box.publish(0.10, vec({1, 2}), vec({3, 4}), vec({5, 6})));
  ASSERT_TRUE(box.acquire());
  EXPECT_EQ(box.front().sequence, 1u);
  EXPECT_EQ(box.front().time, 0.10);
  EXPECT_EQ(box.front().order, SampleOrder::acceleration);
  EXPECT_EQ(box.front().x, vec({1, 2}));
  EXPECT_EQ(box.front().xd, vec({3, 4}));
  EXPECT_EQ(box.front().xdd, vec({5, 6}));
  EXPECT_FALSE(box.acquire());  // not fresh any more; front() stays
  EXPECT_EQ(box.front().sequence, 1u);

  // three publishes before the reader looks: only the last one arrives
  ASSERT_TRUE(box.publish(0.11, vec({7, 7})));
  ASSERT_TRUE(box.publish(0.12, vec({8, 8}), vec({1, 1})));
  ASSERT_TRUE(box.publish(0.13, vec({9, 9})));
  ASSERT_TRUE(box.acquire());
  EXPECT_EQ(box.front().sequence, 4u);
  EXPECT_EQ(box.front().time, 0.13);
  EXPECT_EQ(box.front().x, vec({9, 9}));
  EXPECT_EQ(box.front().xd, vec({0, 0}));  // not given: zero in the sample
  EXPECT_EQ(box.front().order, SampleOrder::position);

  ReferenceSample copy;
  copy.x = copy.xd = copy.xdd = Eigen::VectorXd::Zero(2);
  ASSERT_TRUE(box.publish(0.14, vec({10, 11})));
  EXPECT_TRUE(box.latest(copy));
  EXPECT_EQ(copy.sequence, 5u);
  EXPECT_EQ(copy.x, vec({10, 11}));
}

TEST(ReferenceMailbox, RefusesWrongSizesNonFiniteValuesAndTimeGoingBack) {
  EXPECT_THROW(ReferenceMailbox(0), std::invalid_argument);
  ReferenceMailbox box(3);
  ReferenceSample s;
  EXPECT_FALSE(box.latest(s));  // no sample yet
  EXPECT_FALSE(box.publish(0.0, vec({1, 2})));
  EXPECT_FALSE(box.publish(0.0, vec({1, 2, 3}), vec({1, 2})));
  EXPECT_FALSE(box.publish(0.0, vec({1, 2, 3}), vec({1, 2, 3}), vec({1, 2, 3, 4})));
  EXPECT_FALSE(box.publish(0.0, vec({1, NAN, 3})));
  EXPECT_FALSE(box.publish(0.0, vec({1, 2, 3}), vec({INFINITY, 0, 0})));
  EXPECT_FALSE(box.publish(NAN, vec({1, 2, 3})));
  EXPECT_FALSE(box.acquire());  // none of them was handed over
  ASSERT_TRUE(box.publish(1.0, vec({1, 2, 3})));
  EXPECT_FALSE(box.publish(0.999, vec({4, 5, 6})));  // earlier than the last one
  EXPECT_TRUE(box.publish(1.0, vec({4, 5, 6})));     // the same time is allowed
  ASSERT_TRUE(box.acquire());
  EXPECT_EQ(box.front().x, vec({4, 5, 6}));
  EXPECT_EQ(box.front().sequence, 2u);  // refused publishes take no number
}

// A writer thread publishes samples whose every entry (x, ẋ, ẍ, time) is the
// counter k; the reader checks each sample it acquires is one whole sample
// (all entries equal to its sequence number) and that sequence numbers only
// increase. A hand-over that let the writer reuse a buffer the reader is
// reading (e.g. a missing acquire/release or a wrong index swap) shows up as a
// mixed sample; 64 entries make the window for tearing wide.
TEST(ReferenceMailbox, NoTornReadsBetweenAWriterAndAReaderThread) {
  static constexpr int kDim = 64;
  static constexpr std::uint64_t kSamples = 200000;
  auto box = std::make_shared<ReferenceMailbox>(kDim);
  std::thread writer([box] {
    Eigen::VectorXd v(kDim);
    for (std::uint64_t k = 1; k <= kSamples; ++k) {
      v.setConstant(static_cast<double>(k));
      if (!box->publish(static_cast<double>(k), v, v, v)) return;
    }
  });
  std::uint64_t last = 0, acquired = 0, torn = 0, backwards = 0;
  const bool finished = wait_until([&] {
    if (!box->acquire()) return false;
    const ReferenceSample& s = box->front();
    ++acquired;
    const double k = static_cast<double>(s.sequence);
    if (s.time != k || (s.x.array() != k).any() || (s.xd.array() != k).any() ||
        (s.xdd.array() != k).any())
      ++torn;
    if (s.sequence <= last) ++backwards;
    last = s.sequence;
    return s.sequence == kSamples;
  });
  writer.join();
  ASSERT_TRUE(finished) << "the last sample never arrived (last seen " << last << ")";
  EXPECT_EQ(torn, 0u);
  EXPECT_EQ(backwards, 0u);
  EXPECT_GT(acquired, 1u);  // the reader did overlap with the writer
  EXPECT_EQ(last, kSamples);
}

// ---------------------------------------------------------------- StreamedReference

TEST(StreamedReference, RefusesBadSetup) {
  using E = std::invalid_argument;
  expect_message<E>([] { StreamedReference r{Eigen::VectorXd()}; }, {"dimension"});
  expect_message<E>([] { StreamedReference r(vec({0, NAN})); }, {"initial value", "finite"});
  StreamedReferenceSettings s;
  s.max_age = 0.0;
  expect_message<E>([&] { StreamedReference r(vec({0}), s); }, {"max_age"});
  s.max_age = INFINITY;
  expect_message<E>([&] { StreamedReference r(vec({0}), s); }, {"max_age"});
  expect_message<E>([] { StreamedReference r(nullptr, vec({0})); }, {"mailbox", "null"});
  expect_message<E>(
      [] {
        StreamedReference r(std::make_shared<ReferenceMailbox>(2), vec({0, 0, 0}));
      },
      {"mailbox has dimension 2", "3"});
}

TEST(StreamedReference, HoldsTheInitialValueUntilTheFirstSampleAndCountsThatAsStale) {
  auto box = std::make_shared<ReferenceMailbox>(2);
  StreamedReference r(box, vec({0.5, -0.5}));
  EXPECT_EQ(r.sample_time(), -INFINITY);
  EXPECT_EQ(r.age(1.0), INFINITY);
  const Eval e = eval(r, 0.0);
  EXPECT_EQ(e.x, vec({0.5, -0.5}));
  EXPECT_EQ(e.xd, vec({0, 0}));
  EXPECT_TRUE(r.stale());
  EXPECT_EQ(r.stale_evaluations(), 1u);
  EXPECT_EQ(r.samples_received(), 0u);
}

// Sample at t = 1: x = (1, 2), ẋ = (0.5, −1), ẍ = (2, 0). At t = 1.02
// (τ = 0.02): x = 1 + 0.5·0.02 + ½·2·0.02² = 1.0104, 2 − 0.02 = 1.98;
// ẋ = 0.5 + 2·0.02 = 0.54, −1; ẍ = (2, 0).
TEST(StreamedReference, ExtrapolatesTheNewestSampleWithConstantAcceleration) {
  auto box = std::make_shared<ReferenceMailbox>(2);
  StreamedReference r(box, vec({0, 0}));
  ASSERT_TRUE(box->publish(1.0, vec({1, 2}), vec({0.5, -1}), vec({2, 0})));
  Eval e = eval(r, 1.02);
  EXPECT_FALSE(r.stale());
  EXPECT_EQ(r.sample_time(), 1.0);
  EXPECT_NEAR(r.age(1.02), 0.02, 1e-15);
  EXPECT_EQ(r.sequence(), 1u);
  EXPECT_NEAR(e.x(0), 1.0104, 1e-14);
  EXPECT_NEAR(e.x(1), 1.98, 1e-14);
  EXPECT_NEAR(e.xd(0), 0.54, 1e-14);
  EXPECT_NEAR(e.xd(1), -1.0, 1e-14);
  EXPECT_EQ(e.xdd, vec({2, 0}));
  // at the sample's own time: the sample itself; before it (a sample stamped
  // ahead of the clock): also the sample, not a backward extrapolation
  e = eval(r, 1.0);
  EXPECT_EQ(e.x, vec({1, 2}));
  e = eval(r, 0.99);
  EXPECT_EQ(e.x, vec({1, 2}));
  EXPECT_EQ(e.xd, vec({0.5, -1}));
  EXPECT_EQ(r.stale_evaluations(), 0u);
}

// Beyond max_age = 0.05: x_d holds at the value extrapolated to τ = 0.05
// (1 + 0.5·0.05 + ½·2·0.05² = 1.0275), ẋ_d = ẍ_d = 0, stale() and the counter;
// a new sample ends it.
TEST(StreamedReference, HoldsStillWhenTheNewestSampleIsOlderThanMaxAge) {
  auto box = std::make_shared<ReferenceMailbox>(1);
  StreamedReferenceSettings settings;
  settings.max_age = 0.05;
  StreamedReference r(box, vec({0}), settings);
  ASSERT_TRUE(box->publish(1.0, vec({1}), vec({0.5}), vec({2})));
  Eval e = eval(r, 1.04);  // τ = 0.04 ≤ max_age: fresh
  EXPECT_FALSE(r.stale());
  EXPECT_NEAR(e.x(0), 1.0 + 0.5 * 0.04 + 0.04 * 0.04, 1e-14);
  EXPECT_NEAR(e.xd(0), 0.58, 1e-14);
  for (double t : {1.0501, 1.2, 7.0}) {
    e = eval(r, t);
    EXPECT_TRUE(r.stale()) << t;
    EXPECT_NEAR(e.x(0), 1.0275, 1e-14) << t;
    EXPECT_EQ(e.xd(0), 0.0);
    EXPECT_EQ(e.xdd(0), 0.0);
  }
  EXPECT_EQ(r.stale_evaluations(), 3u);
  EXPECT_NEAR(r.age(7.0), 6.0, 1e-15);
  ASSERT_TRUE(box->publish(7.0, vec({3})));
  e = eval(r, 7.001);
  EXPECT_FALSE(r.stale());
  EXPECT_EQ(e.x(0), 3.0);  // position only, after a gap: ẋ = 0
  EXPECT_EQ(e.xd(0), 0.0);
  EXPECT_EQ(r.stale_evaluations(), 3u);
  EXPECT_EQ(r.samples_received(), 2u);
}

// Positions only at 100 Hz along x = (0.1 t, 2 t²): from two samples ẋ is the
// backward difference and ẍ = 0; from three, the parabola through them gives
// ẋ and ẍ at t_k exactly (ẋ = (0.1, 4 t), ẍ = (0, 4)).
TEST(StreamedReference, EstimatesTheDerivativesOfAPositionOnlyStream) {
  auto box = std::make_shared<ReferenceMailbox>(2);
  StreamedReference r(box, vec({0, 0}));
  ASSERT_TRUE(box->publish(0.00, vec({0.000, 0.0})));
  Eval e = eval(r, 0.005);
  EXPECT_EQ(e.x, vec({0, 0}));  // first sample: no velocity yet
  EXPECT_EQ(e.xd, vec({0, 0}));
  ASSERT_TRUE(box->publish(0.01, vec({0.001, 2e-4})));
  e = eval(r, 0.015);
  EXPECT_NEAR(e.xd(0), 0.1, 1e-12);
  EXPECT_NEAR(e.xd(1), 0.02, 1e-12);  // (2·0.01² − 0)/0.01: half a period late
  EXPECT_NEAR(e.x(0), 0.0015, 1e-15);
  EXPECT_NEAR(e.x(1), 2e-4 + 0.02 * 0.005, 1e-15);
  EXPECT_EQ(e.xdd, vec({0, 0}));
  ASSERT_TRUE(box->publish(0.02, vec({0.002, 8e-4})));
  e = eval(r, 0.025);
  EXPECT_NEAR(e.xdd(0), 0.0, 1e-10);
  EXPECT_NEAR(e.xdd(1), 4.0, 1e-10);
  EXPECT_NEAR(e.xd(0), 0.1, 1e-12);
  EXPECT_NEAR(e.xd(1), 4.0 * 0.025, 1e-12);         // at t, after the extrapolation
  EXPECT_NEAR(e.x(1), 2.0 * 0.025 * 0.025, 1e-15);  // exact for a parabola
  // with ẋ given, ẍ is the backward difference of ẋ (the previous one estimated)
  ASSERT_TRUE(box->publish(0.03, vec({0.003, 0.0018}), vec({0.1, 0.12})));
  e = eval(r, 0.03);
  EXPECT_NEAR(e.xdd(0), 0.0, 1e-9);
  EXPECT_NEAR(e.xdd(1), (0.12 - 0.08) / 0.01, 1e-9);
}

// estimate_acceleration = false: ẋ the backward difference, ẍ = 0 throughout
TEST(StreamedReference, WithoutAccelerationEstimateAPositionStreamGetsTheBackwardDifference) {
  auto box = std::make_shared<ReferenceMailbox>(1);
  StreamedReferenceSettings settings;
  settings.estimate_acceleration = false;
  StreamedReference r(box, vec({0}), settings);
  for (int k = 0; k <= 2; ++k) ASSERT_TRUE(box->publish(0.01 * k, vec({2.0 * 1e-4 * k * k})));
  // only the newest sample is handed over: r saw the third one alone
  Eval e = eval(r, 0.02);
  EXPECT_EQ(e.xd(0), 0.0);
  for (int k = 3; k <= 4; ++k) {
    ASSERT_TRUE(box->publish(0.01 * k, vec({2.0 * 1e-4 * k * k})));
    e = eval(r, 0.01 * k);
  }
  EXPECT_NEAR(e.xd(0), (2e-4 * 16 - 2e-4 * 9) / 0.01, 1e-12);
  EXPECT_EQ(e.xdd(0), 0.0);
}

TEST(StreamedReference, HoldSampleGivesTheSampleAsItIs) {
  auto box = std::make_shared<ReferenceMailbox>(1);
  StreamedReferenceSettings settings;
  settings.extrapolation = Extrapolation::hold_sample;
  StreamedReference r(box, vec({0}), settings);
  ASSERT_TRUE(box->publish(1.0, vec({1}), vec({0.5}), vec({2})));
  const Eval e = eval(r, 1.02);
  EXPECT_EQ(e.x(0), 1.0);
  EXPECT_EQ(e.xd(0), 0.5);
  EXPECT_EQ(e.xdd(0), 2.0);
}

// set(): the control loop's own target, stamped by the next evaluate()'s t.
TEST(StreamedReference, SetFromTheControlLoopIsStampedByTheNextEvaluate) {
  StreamedReference r(vec({0, 0}));
  EXPECT_FALSE(r.set(vec({1, 2, 3})));
  EXPECT_FALSE(r.set(vec({1, NAN})));
  EXPECT_FALSE(r.set(vec({1, 2}), vec({1})));
  Eval e = eval(r, 2.0);
  EXPECT_TRUE(r.stale());  // nothing accepted yet
  EXPECT_EQ(e.x, vec({0, 0}));

  ASSERT_TRUE(r.set(vec({1, 2}), vec({10, 0}), vec({0, 100})));
  e = eval(r, 2.5);
  EXPECT_EQ(r.sample_time(), 2.5);
  EXPECT_EQ(r.sequence(), 0u);  // not from a mailbox
  EXPECT_EQ(e.x, vec({1, 2}));
  e = eval(r, 2.51);
  EXPECT_NEAR(e.x(0), 1.1, 1e-13);
  EXPECT_NEAR(e.x(1), 2.005, 1e-13);
  // positions only, each cycle: ẋ from the two newest targets
  ASSERT_TRUE(r.set(vec({1.5, 2})));
  e = eval(r, 2.52);
  EXPECT_NEAR(e.xd(0), (1.5 - 1.0) / 0.02, 1e-9);
  EXPECT_EQ(r.samples_received(), 2u);

  // set() beats a mailbox sample that arrived in the same cycle
  auto box = std::make_shared<ReferenceMailbox>(1);
  StreamedReference both(box, vec({0}));
  ASSERT_TRUE(box->publish(1.0, vec({5})));
  ASSERT_TRUE(both.set(vec({6})));
  e = eval(both, 1.0);
  EXPECT_EQ(e.x(0), 6.0);
}

// ---------------------------------------------------------------- closed loop

namespace {

constexpr double kRadius = 0.1;       // m
constexpr double kOmega = 0.5;        // rad/s
constexpr long kStreamPeriodMs = 10;  // 100 Hz
constexpr long kSteps = 3000;         // 3 s at 1 kHz
constexpr double kDt = 1e-3;

enum class Feed { full, positions_only };

struct StreamRun {
  double max_error_after_lag = 0.0;  // m, ‖p_tool(t) − p_path(t)‖ for t ≥ lag
  double max_error = 0.0;            // m, over the whole run
  long steps = 0, not_newest = 0, not_usable = 0;
  std::uint64_t stale = 0;
};

// The tool (iiwa 14 "ee") follows a circle of radius 0.1 m at 0.5 rad/s in the
// horizontal plane through its start point, streamed at 100 Hz; a joint
// posture task below it (m = 10 > n = 7). The simulated clock: step k is at
// t = k ms; the streamer publishes sample j (time 10 j ms) once the control
// thread's clock has reached it, and the control thread at a multiple of
// 10 ms waits until the sample due has been published. So at every step the
// newest sample is exactly sample ⌊k/10⌋, whatever the two threads' speeds,
// and what is measured is deterministic.
StreamRun stream_circle(Feed feed, Extrapolation extrapolation, double lag,
                        bool estimate_acceleration = true) {
  auto model = std::make_shared<NativeModel>(robot_path("iiwa14"), "base", "ee");
  Eigen::VectorXd q0(7);
  q0 << 0.25, 0.65, -0.05, -1.45, 0.25, 0.95, 0.15;
  const Eigen::VectorXd qd0 = Eigen::VectorXd::Zero(7);
  auto tool = std::make_shared<PositionTask>("tool", *model, "ee");
  model->update(q0, qd0);
  const Eigen::Vector3d start = model->frame(tool->frame()).pose.translation();
  const Eigen::Vector3d centre = start - Eigen::Vector3d(kRadius, 0, 0);
  const auto path = [&](double t, Eigen::Vector3d& p, Eigen::Vector3d& v, Eigen::Vector3d& a) {
    const double c = std::cos(kOmega * t), s = std::sin(kOmega * t);
    p = centre + kRadius * Eigen::Vector3d(c, s, 0);
    v = kRadius * kOmega * Eigen::Vector3d(-s, c, 0);
    a = -kRadius * kOmega * kOmega * Eigen::Vector3d(c, s, 0);
  };

  auto box = std::make_shared<ReferenceMailbox>(3);
  StreamedReferenceSettings rs;
  rs.max_age = 0.05;  // five missed samples
  rs.extrapolation = extrapolation;
  rs.estimate_acceleration = estimate_acceleration;
  auto target = std::make_shared<StreamedReference>(box, start, rs);
  std::vector<StackEntry> stack{{tool, target, TaskGains::defaults(3)},
                                {std::make_shared<JointTask>("posture", *model),
                                 std::make_shared<ConstantReference>(q0), TaskGains::defaults(7)}};
  auto controller = make_hierarchical_tracker(model, std::move(stack));
  ModelPlant plant(*model, Integrator::RK4);
  plant.reset(q0, qd0);

  std::atomic<long> clock_ms{-1};   // control thread → streamer: the current step
  std::atomic<long> published{-1};  // streamer → control thread: the last sample index
  std::atomic<bool> stop{false};
  std::thread streamer([&] {
    Eigen::Vector3d p, v, a;
    for (long j = 0; j * kStreamPeriodMs <= kSteps; ++j) {
      const long due = j * kStreamPeriodMs;
      if (!wait_until(
              [&] { return stop.load() || clock_ms.load(std::memory_order_acquire) >= due; }))
        return;
      if (stop.load()) return;
      const double t = static_cast<double>(due) * kDt;
      path(t, p, v, a);
      const bool ok = feed == Feed::full ? box->publish(t, p, v, a) : box->publish(t, p);
      if (!ok) return;
      published.store(j, std::memory_order_release);
    }
  });

  StreamRun out;
  Eigen::VectorXd tau(7);
  Eigen::Vector3d p, v, a;
  for (long k = 0; k <= kSteps; ++k) {
    clock_ms.store(k, std::memory_order_release);
    if (k % kStreamPeriodMs == 0 && !wait_until([&] {
          return published.load(std::memory_order_acquire) >= k / kStreamPeriodMs;
        }))
      break;  // the streamer died: out.steps tells
    const double t = static_cast<double>(k) * kDt;
    const StepStatus status = controller->step(t, plant.q(), plant.qd(), tau);
    if (!usable(status)) ++out.not_usable;
    // the sample in use is the newest one due (⌊k/10⌋·10 ms), never an older one
    const double newest = static_cast<double>((k / kStreamPeriodMs) * kStreamPeriodMs) * kDt;
    if (target->sample_time() != newest) ++out.not_newest;
    path(t, p, v, a);
    const double error = (controller->diagnostics().x.head<3>() - p).norm();
    out.max_error = std::max(out.max_error, error);
    if (t >= lag) out.max_error_after_lag = std::max(out.max_error_after_lag, error);
    plant.step(tau, kDt);
    ++out.steps;
  }
  stop.store(true);
  streamer.join();
  out.stale = target->stale_evaluations();
  return out;
}

// Lag and bound. The path starts at the tool's position but with speed
// rω = 0.05 m/s while the arm is at rest: the error peaks at 0.4 mm in the
// first 0.25 s and decays with the sliding variable, s ∝ e^{−ct} with c = 5
// (D′ = 5Λ), then x̃ with K′ = 100/s. After kLag = 1.5 s (e^{−7.5} ≈ 5e-4 of
// the start) the runs give a maximum of 7.6e-7 m with full samples and
// 4.3e-7 m with positions only (parabola estimate); the bound 5e-6 m leaves a
// factor 6.6 and 11. Measured in the same loop: without extrapolation (the
// newest sample held, a staircase up to 10 ms behind) 2.3e-4 m, and positions
// only with ẍ = 0 (estimate_acceleration = false) 1.0e-4 m, both asserted
// above 5·kBound (factors 9 and 4 beyond that): the test fails if the
// extrapolation or the feedforward of the estimated derivatives is removed. A
// mailbox that handed over an older sample than the newest due fails
// not_newest, which is checked at every step (an old sample extrapolated over
// 20 ms of a smooth path would still pass the bound).
constexpr double kLag = 1.5;     // s
constexpr double kBound = 5e-6;  // m

}  // namespace

TEST(StreamedReferenceClosedLoop, ToolFollowsA100HzStreamInA1kHzLoop) {
  const StreamRun run = stream_circle(Feed::full, Extrapolation::constant_acceleration, kLag);
  ASSERT_EQ(run.steps, kSteps + 1);
  EXPECT_EQ(run.not_newest, 0);
  EXPECT_EQ(run.not_usable, 0);
  EXPECT_EQ(run.stale, 0u);
  EXPECT_LT(run.max_error_after_lag, kBound) << "whole run: " << run.max_error;
  EXPECT_GT(run.max_error, 1e-4);  // the start transient was there: the error is measured
}

TEST(StreamedReferenceClosedLoop, APositionOnlyStreamIsTrackedToo) {
  const StreamRun run =
      stream_circle(Feed::positions_only, Extrapolation::constant_acceleration, kLag);
  ASSERT_EQ(run.steps, kSteps + 1);
  EXPECT_EQ(run.not_newest, 0);
  EXPECT_EQ(run.stale, 0u);
  EXPECT_LT(run.max_error_after_lag, kBound) << "whole run: " << run.max_error;
}

// The same loop with the sample held as it is: the staircase shows in the
// error, so the bound above does depend on the extrapolation.
TEST(StreamedReferenceClosedLoop, APositionStreamWithoutTheAccelerationEstimateMissesTheBound) {
  const StreamRun run =
      stream_circle(Feed::positions_only, Extrapolation::constant_acceleration, kLag, false);
  ASSERT_EQ(run.steps, kSteps + 1);
  EXPECT_GT(run.max_error_after_lag, 5 * kBound);
}

TEST(StreamedReferenceClosedLoop, WithoutExtrapolationTheBoundIsMissed) {
  const StreamRun run = stream_circle(Feed::full, Extrapolation::hold_sample, kLag);
  ASSERT_EQ(run.steps, kSteps + 1);
  EXPECT_EQ(run.not_newest, 0);
  EXPECT_GT(run.max_error_after_lag, 5 * kBound);
}
