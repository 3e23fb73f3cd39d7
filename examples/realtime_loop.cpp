// A 1 kHz torque loop the way a real-time program runs one, against the MuJoCo
// plant instead of a robot: absolute deadlines (clock_nanosleep on
// CLOCK_MONOTONIC with TIMER_ABSTIME, so that lateness does not accumulate),
// memory locked (mlockall) and the loop thread at SCHED_FIFO when the system
// permits, everything allocated before the loop, and targets streamed from a
// second thread at 100 Hz through ReferenceMailbox + StreamedReference.
//
// At the end it prints the loop's lateness (wake-up time − deadline), the
// controller step's duration (percentiles), the missed deadlines and the
// tracking error. docs/realtime.md explains the output and the thread rules.
//
//   hitrack_realtime_loop --duration 10            1 kHz, 100 Hz stream, RT if permitted
//   hitrack_realtime_loop --rate 500 --no-rt       no mlockall, no SCHED_FIFO
//
// Where the plant appears (marked "DRIVER"), a robot driver takes its place:
// read q, q̇ from the arm at the start of the cycle, send τ at its end.

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <sys/prctl.h>
#include <time.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>
#include <Eigen/Core>

#include "hitrack/control/controller.hpp"
#include "hitrack/model/native_model.hpp"
#include "hitrack/reference/streamed_reference.hpp"
#include "hitrack/sim/mujoco_plant.hpp"
#include "hitrack/tasks/joint_task.hpp"
#include "hitrack/tasks/position_task.hpp"

namespace {

constexpr std::int64_t kNs = 1000000000;
// The tool error is reported from this time on, s: the circle starts at the
// tool with 0.05 m/s while the arm is at rest, and that transient decays as
// e^{−5t} (D′ = 5Λ): after 2 s to 5e-5 of its 0.4 mm.
constexpr double kErrorLag = 2.0;

std::int64_t to_ns(const timespec& ts) { return std::int64_t(ts.tv_sec) * kNs + ts.tv_nsec; }
timespec to_timespec(std::int64_t ns) {
  timespec ts;
  ts.tv_sec = static_cast<time_t>(ns / kNs);
  ts.tv_nsec = static_cast<long>(ns % kNs);
  return ts;
}
std::int64_t now_ns() {
  timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return to_ns(ts);
}
// Sleeps until the absolute time `deadline` (CLOCK_MONOTONIC): a late wake-up
// does not shift the next deadline, unlike a relative sleep.
void sleep_until(std::int64_t deadline) {
  const timespec ts = to_timespec(deadline);
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

// The streamed target: a horizontal circle through the tool's start point,
// x_c + r (cos ωt − 1, sin ωt, 0), with its exact derivatives.
struct Circle {
  Eigen::Vector3d start;
  double radius, omega;
  void at(double t, Eigen::Vector3d& p, Eigen::Vector3d& v, Eigen::Vector3d& a) const {
    const double c = std::cos(omega * t), s = std::sin(omega * t);
    p = start + radius * Eigen::Vector3d(c - 1.0, s, 0.0);
    v = radius * omega * Eigen::Vector3d(-s, c, 0.0);
    a = -radius * omega * omega * Eigen::Vector3d(c, s, 0.0);
  }
};

// Locks memory and raises the calling thread to SCHED_FIFO; one line per
// refusal (containers and unprivileged users usually get EPERM).
void enter_realtime(int priority) {
  if (mlockall(MCL_CURRENT | MCL_FUTURE) != 0)
    std::printf(
        "warning: mlockall not permitted (%s): pages may fault in the loop "
        "(needs CAP_IPC_LOCK or a memlock limit, ulimit -l, above the process size)\n",
        std::strerror(errno));
  sched_param param{};
  param.sched_priority = priority;
  const int rc = pthread_setschedparam(pthread_self(), SCHED_FIFO, &param);
  if (rc != 0)
    std::printf(
        "warning: SCHED_FIFO not permitted (%s): the loop runs at normal priority "
        "(needs root, CAP_SYS_NICE or an rtprio limit)\n",
        std::strerror(rc));
  else
    std::printf("loop thread at SCHED_FIFO priority %d\n", priority);
}

// Touches a stack region once so that its pages are mapped (and, with
// MCL_FUTURE, locked) before the loop instead of faulting in during it.
void prefault_stack() {
  volatile unsigned char stack[256 * 1024];
  for (std::size_t i = 0; i < sizeof(stack); i += 4096) stack[i] = 0;
}

struct Percentiles {
  double p50, p90, p99, p999, max;
};
Percentiles percentiles(std::vector<double> v) {
  if (v.empty()) return {NAN, NAN, NAN, NAN, NAN};
  std::sort(v.begin(), v.end());
  const auto at = [&](double q) {
    return v[std::min(v.size() - 1, static_cast<std::size_t>(q * double(v.size())))];
  };
  return {at(0.5), at(0.9), at(0.99), at(0.999), v.back()};
}
void print_row(const char* what, const Percentiles& p) {
  std::printf("  %-22s %9.1f %9.1f %9.1f %9.1f %9.1f\n", what, p.p50, p.p90, p.p99, p.p999, p.max);
}

}  // namespace

int main(int argc, char** argv) {
  double duration = 10.0, rate = 1000.0, stream_rate = 100.0;
  int priority = 80;
  bool no_rt = false;
  std::string urdf = std::string(HITRACK_SOURCE_DIR) + "/robots/iiwa14.urdf";
  CLI::App app{
      "hitrack_realtime_loop: a real-time torque loop (iiwa 14, MuJoCo plant) "
      "with targets streamed from a second thread"};
  app.add_option("--duration", duration, "run time, s")->check(CLI::Range(0.1, 3600.0));
  app.add_option("--rate", rate, "control rate, Hz")->check(CLI::Range(10.0, 10000.0));
  app.add_option("--stream-rate", stream_rate, "target stream rate, Hz")
      ->check(CLI::Range(1.0, 10000.0));
  app.add_option("--priority", priority, "SCHED_FIFO priority of the loop")
      ->check(CLI::Range(1, 99));
  app.add_flag("--no-rt", no_rt, "no mlockall, no SCHED_FIFO");
  app.add_option("--urdf", urdf, "the robot (iiwa 14: base 'base', tool 'ee')");
  CLI11_PARSE(app, argc, argv);

  using namespace hitrack;
  const double dt = 1.0 / rate;

  // ---------------------------------------------------------------- setup (may allocate, throw)
  auto model = std::make_shared<NativeModel>(urdf, "base", "ee");
  Eigen::VectorXd q0(7);
  q0 << 0.25, 0.65, -0.05, -1.45, 0.25, 0.95, 0.15;
  const Eigen::VectorXd qd0 = Eigen::VectorXd::Zero(7);
  auto tool = std::make_shared<PositionTask>("tool", *model, "ee");
  model->update(q0, qd0);
  const Circle circle{model->frame(tool->frame()).pose.translation(), 0.1, 0.5};

  auto mailbox = std::make_shared<ReferenceMailbox>(3);
  StreamedReferenceSettings rs;
  rs.max_age = 5.0 / stream_rate;  // five samples missed: hold still
  auto target = std::make_shared<StreamedReference>(mailbox, circle.start, rs);
  std::vector<StackEntry> stack{{tool, target, TaskGains::defaults(3)},
                                {std::make_shared<JointTask>("posture", *model),
                                 std::make_shared<ConstantReference>(q0), TaskGains::defaults(7)}};
  auto controller = make_hierarchical_tracker(model, std::move(stack));

  // DRIVER: instead of the plant, connect to the arm here (its torque mode at
  // `rate`); q0 is then the arm's measured start pose.
  MujocoPlant plant(urdf, model->joint_names(), Integrator::RK4, dt);
  plant.reset(q0, qd0);

  const auto cycles = static_cast<std::size_t>(std::llround(duration * rate));
  std::vector<double> lateness_us, step_us, plant_us;  // sized here, written in the loop
  lateness_us.reserve(cycles);
  step_us.reserve(cycles);
  plant_us.reserve(cycles);
  Eigen::VectorXd tau = Eigen::VectorXd::Zero(7);
  Eigen::Vector3d p, v, a;
  double max_error = 0.0, sum_sq_error = 0.0;
  std::size_t error_samples = 0, unusable = 0, missed = 0, skipped = 0;

  // ---------------------------------------------------------------- the streamer
  // A second thread at normal priority stands for a planner or a device:
  // every 1/stream_rate it publishes the circle at its own time, on the
  // loop's clock (seconds since t0). publish() never blocks it nor the loop.
  // It is started before the loop thread switches to SCHED_FIFO, since a new
  // thread inherits its creator's policy; it waits for t0.
  const std::int64_t period_ns = std::llround(double(kNs) / rate);
  const std::int64_t stream_period_ns = std::llround(double(kNs) / stream_rate);
  std::atomic<std::int64_t> start{0};  // t0, once the loop is ready
  std::atomic<bool> running{true};
  std::thread streamer([&] {
    std::int64_t t0 = 0;
    while ((t0 = start.load(std::memory_order_acquire)) == 0)
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    Eigen::Vector3d sp, sv, sa;
    for (std::int64_t next = t0; running.load(std::memory_order_relaxed);
         next += stream_period_ns) {
      sleep_until(next);
      const double ts = double(now_ns() - t0) / double(kNs);  // stamped when measured
      circle.at(ts, sp, sv, sa);
      mailbox->publish(ts, sp, sv, sa);
    }
  });

  // a normal thread's sleeps end up to its timer slack (50 µs by default)
  // late, so that the kernel can batch wake-ups; a SCHED_FIFO thread has none
  prctl(PR_SET_TIMERSLACK, 1UL, 0UL, 0UL, 0UL);
  if (!no_rt) enter_realtime(priority);
  prefault_stack();
  const std::int64_t t0 = now_ns() + 20 * period_ns;  // the first deadline, a little ahead
  start.store(t0, std::memory_order_release);

  // ---------------------------------------------------------------- the loop (no allocation)
  // until the duration has passed (dropped periods included), and never
  // beyond the buffers' capacity: push_back must not allocate
  const std::int64_t end_time = t0 + std::llround(duration * double(kNs));
  for (std::int64_t deadline = t0; deadline < end_time && lateness_us.size() < cycles;
       deadline += period_ns) {
    sleep_until(deadline);
    const std::int64_t woke = now_ns();
    lateness_us.push_back(double(woke - deadline) * 1e-3);
    const double t = double(deadline - t0) / double(kNs);

    // DRIVER: read q, q̇ from the arm here (the plant's state stands for them)
    const Eigen::VectorXd& q = plant.q();
    const Eigen::VectorXd& qd = plant.qd();

    const std::int64_t begin = now_ns();
    const StepStatus status = controller->step(t, q, qd, tau);
    const std::int64_t end = now_ns();
    step_us.push_back(double(end - begin) * 1e-3);
    if (!usable(status)) ++unusable;  // τ holds the last valid command: a driver would stop here

    // DRIVER: send τ to the arm here; the arm then moves for one period by
    // itself, which the plant's step stands for
    plant.step(tau, dt);
    plant_us.push_back(double(now_ns() - end) * 1e-3);

    circle.at(t, p, v, a);
    const double error = (controller->diagnostics().x.head<3>() - p).norm();
    if (t >= kErrorLag) {  // after the start transient
      max_error = std::max(max_error, error);
      sum_sq_error += error * error;
      ++error_samples;
    }
    // missed: the cycle's command went out after the next deadline. The loop
    // does not try to catch up with a backlog of periods (that would send a
    // burst of commands): it drops them and resumes on the period grid.
    // Meanwhile a real arm goes on moving under the last command (the drive
    // holds τ), so the plant is advanced by the dropped periods too.
    const std::int64_t done = now_ns();
    if (done > deadline + period_ns) {
      ++missed;
      const std::int64_t behind = (done - deadline) / period_ns - 1;
      if (behind > 0) {
        skipped += static_cast<std::size_t>(behind);
        deadline += behind * period_ns;
        // DRIVER: nothing to do here, the arm moves by itself
        for (std::int64_t i = 0; i < behind; ++i) plant.step(tau, dt);
      }
    }
  }
  running.store(false);
  streamer.join();

  // ---------------------------------------------------------------- report
  std::printf("%zu cycles at %.0f Hz in %.1f s, stream at %.0f Hz, %s\n", lateness_us.size(), rate,
              duration, stream_rate, no_rt ? "--no-rt" : "real-time settings as permitted above");
  std::printf("  %-22s %9s %9s %9s %9s %9s\n", "µs", "p50", "p90", "p99", "p99.9", "max");
  print_row("lateness (wake-up)", percentiles(lateness_us));
  print_row("controller step", percentiles(step_us));
  print_row("plant step (MuJoCo)", percentiles(plant_us));
  std::printf("missed deadlines: %zu (periods skipped: %zu); unusable steps: %zu\n", missed,
              skipped, unusable);
  std::printf("stream: %llu samples taken, %llu stale evaluations\n",
              static_cast<unsigned long long>(target->samples_received()),
              static_cast<unsigned long long>(target->stale_evaluations()));
  if (error_samples > 0)
    std::printf("tool error vs the streamed circle after %.0f s: max %.3g m, rms %.3g m\n",
                kErrorLag, max_error, std::sqrt(sum_sq_error / double(error_samples)));
  else
    std::printf("tool error: not measured (the run is shorter than the %.0f s lag)\n", kErrorLag);
  return unusable == 0 ? 0 : 1;
}
