#include "hitrack/reference/streamed_reference.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

namespace hitrack {

namespace {

// A sample of dimension m, all zeros (so that the buffers are sized once and
// every later assignment is a copy into existing storage).
void size_sample(ReferenceSample& s, int dim) {
  s.time = 0.0;
  s.sequence = 0;
  s.order = SampleOrder::position;
  s.x = Eigen::VectorXd::Zero(dim);
  s.xd = Eigen::VectorXd::Zero(dim);
  s.xdd = Eigen::VectorXd::Zero(dim);
}

// m of a StreamedReference, checked before the base class sees it (so that the
// message names this class)
int initial_dimension(const Eigen::VectorXd& initial) {
  if (initial.size() < 1)
    throw std::invalid_argument(
        "StreamedReference: the initial value must have dimension >= 1 (it is empty)");
  return static_cast<int>(initial.size());
}

bool fits(const Eigen::Ref<const Eigen::VectorXd>& v, int dim) {
  return v.size() == dim && v.allFinite();
}

}  // namespace

// ---------------------------------------------------------------- ReferenceMailbox

ReferenceMailbox::ReferenceMailbox(int dim)
    : dim_(dim), last_time_(-std::numeric_limits<double>::infinity()) {
  if (dim < 1)
    throw std::invalid_argument("ReferenceMailbox: dimension must be >= 1, got " +
                                std::to_string(dim));
  for (ReferenceSample& b : buffers_) size_sample(b, dim);
  // why these indices: the reader starts on buffer 0 (an empty sample,
  // sequence 0), the writer on 1, the middle is 2 and not fresh
  static_assert(std::atomic<unsigned>::is_always_lock_free,
                "the mailbox's hand-over must be lock-free");
}

bool ReferenceMailbox::publish(double time, const Eigen::Ref<const Eigen::VectorXd>& x) {
  if (!fits(x, dim_)) return false;
  ReferenceSample& b = buffers_[back_];
  b.x = x;
  b.xd.setZero();
  b.xdd.setZero();
  return hand_over(time, SampleOrder::position);
}

bool ReferenceMailbox::publish(double time, const Eigen::Ref<const Eigen::VectorXd>& x,
                               const Eigen::Ref<const Eigen::VectorXd>& xd) {
  if (!fits(x, dim_) || !fits(xd, dim_)) return false;
  ReferenceSample& b = buffers_[back_];
  b.x = x;
  b.xd = xd;
  b.xdd.setZero();
  return hand_over(time, SampleOrder::velocity);
}

bool ReferenceMailbox::publish(double time, const Eigen::Ref<const Eigen::VectorXd>& x,
                               const Eigen::Ref<const Eigen::VectorXd>& xd,
                               const Eigen::Ref<const Eigen::VectorXd>& xdd) {
  if (!fits(x, dim_) || !fits(xd, dim_) || !fits(xdd, dim_)) return false;
  ReferenceSample& b = buffers_[back_];
  b.x = x;
  b.xd = xd;
  b.xdd = xdd;
  return hand_over(time, SampleOrder::acceleration);
}

bool ReferenceMailbox::hand_over(double time, SampleOrder order) {
  // a refused sample leaves the back buffer half-written, which is harmless:
  // the back buffer is the writer's alone until the exchange below
  if (!std::isfinite(time) || time < last_time_) return false;
  last_time_ = time;
  ReferenceSample& b = buffers_[back_];
  b.time = time;
  b.order = order;
  b.sequence = ++published_;
  // release: the sample's contents become visible with the index; acquire: the
  // buffer we get back is one the reader has finished reading (it released it
  // by its own exchange)
  const unsigned previous = middle_.exchange(back_ | kFresh, std::memory_order_acq_rel);
  back_ = previous & kIndexMask;
  return true;
}

bool ReferenceMailbox::acquire() {
  // only the reader clears "fresh", so a fresh middle stays fresh until our
  // exchange (the writer may replace it by a newer one meanwhile: still fresh)
  if ((middle_.load(std::memory_order_relaxed) & kFresh) == 0) return false;
  const unsigned previous = middle_.exchange(front_, std::memory_order_acq_rel);
  front_ = previous & kIndexMask;
  return true;
}

bool ReferenceMailbox::latest(ReferenceSample& out) {
  acquire();
  const ReferenceSample& f = front();
  out.time = f.time;
  out.sequence = f.sequence;
  out.order = f.order;
  out.x = f.x;
  out.xd = f.xd;
  out.xdd = f.xdd;
  return f.sequence > 0;
}

// ---------------------------------------------------------------- StreamedReference

StreamedReference::StreamedReference(const Eigen::VectorXd& initial,
                                     const StreamedReferenceSettings& settings)
    : StreamedReference(nullptr, initial, settings, 0) {}

StreamedReference::StreamedReference(std::shared_ptr<ReferenceMailbox> mailbox,
                                     const Eigen::VectorXd& initial,
                                     const StreamedReferenceSettings& settings)
    : StreamedReference(std::move(mailbox), initial, settings, 0) {
  if (!mailbox_) throw std::invalid_argument("StreamedReference: the mailbox is null");
  if (mailbox_->dim() != dim())
    throw std::invalid_argument("StreamedReference: the mailbox has dimension " +
                                std::to_string(mailbox_->dim()) + ", the initial value " +
                                std::to_string(dim()));
}

StreamedReference::StreamedReference(std::shared_ptr<ReferenceMailbox> mailbox,
                                     const Eigen::VectorXd& initial,
                                     const StreamedReferenceSettings& settings, int)
    : Reference(initial_dimension(initial)),
      mailbox_(std::move(mailbox)),
      settings_(settings),
      initial_(initial) {
  if (!initial_.allFinite())
    throw std::invalid_argument("StreamedReference: the initial value is not finite");
  if (!(std::isfinite(settings_.max_age) && settings_.max_age > 0.0))
    throw std::invalid_argument("StreamedReference: max_age must be finite and > 0, got " +
                                std::to_string(settings_.max_age));
  for (ReferenceSample* s : {&current_, &previous_, &pending_}) size_sample(*s, dim());
  slope_ = Eigen::VectorXd::Zero(dim());
  current_.x = initial_;
}

bool StreamedReference::set(const Eigen::Ref<const Eigen::VectorXd>& x) {
  return stage(x, nullptr, nullptr);
}
bool StreamedReference::set(const Eigen::Ref<const Eigen::VectorXd>& x,
                            const Eigen::Ref<const Eigen::VectorXd>& xd) {
  return stage(x, &xd, nullptr);
}
bool StreamedReference::set(const Eigen::Ref<const Eigen::VectorXd>& x,
                            const Eigen::Ref<const Eigen::VectorXd>& xd,
                            const Eigen::Ref<const Eigen::VectorXd>& xdd) {
  return stage(x, &xd, &xdd);
}

bool StreamedReference::stage(const Eigen::Ref<const Eigen::VectorXd>& x,
                              const Eigen::Ref<const Eigen::VectorXd>* xd,
                              const Eigen::Ref<const Eigen::VectorXd>* xdd) {
  if (!fits(x, dim()) || (xd && !fits(*xd, dim())) || (xdd && !fits(*xdd, dim()))) return false;
  pending_.x = x;
  if (xd)
    pending_.xd = *xd;
  else
    pending_.xd.setZero();
  if (xdd)
    pending_.xdd = *xdd;
  else
    pending_.xdd.setZero();
  pending_.order =
      xdd ? SampleOrder::acceleration : (xd ? SampleOrder::velocity : SampleOrder::position);
  pending_.sequence = 0;  // not from a mailbox
  has_pending_ = true;
  return true;
}

void StreamedReference::take(const ReferenceSample& sample) {
  // copies into presized storage: no allocation
  if (has_sample_) previous_ = current_;
  has_previous_ = has_sample_;
  current_ = sample;
  has_sample_ = true;
  ++samples_received_;
  // the derivatives the sample lacks, from the newest samples if they belong
  // to one stretch of the stream (consecutive ones less than max_age apart)
  const double h = current_.time - previous_.time;
  const bool differentiable = has_previous_ && h > 0.0 && h <= settings_.max_age;
  const bool had_slope = has_slope_;
  has_slope_ = false;
  if (current_.order == SampleOrder::position) {
    if (!differentiable) {
      current_.xd.setZero();
      current_.xdd.setZero();
      return;
    }
    // slope_ becomes (x_k − x_{k−1})/h, the velocity at the midpoint of the
    // last interval; with the slope of the interval before (length h_prev),
    // the parabola through the three newest samples gives, at t_k,
    //   ẍ = 2 (slope_k − slope_{k−1}) / (h + h_prev),  ẋ = slope_k + ẍ h/2,
    // exact for motions quadratic in time (no half-period lag in ẋ)
    current_.xdd = slope_;  // the previous slope, kept until it is used
    slope_ = (current_.x - previous_.x) / h;
    if (settings_.estimate_acceleration && had_slope && previous_.order == SampleOrder::position) {
      current_.xdd = (2.0 / (h + slope_interval_)) * (slope_ - current_.xdd);
      current_.xd = slope_ + (0.5 * h) * current_.xdd;
    } else {
      current_.xd = slope_;
      current_.xdd.setZero();
    }
    slope_interval_ = h;
    has_slope_ = true;
  } else if (current_.order == SampleOrder::velocity) {
    if (differentiable)
      current_.xdd = (current_.xd - previous_.xd) / h;
    else
      current_.xdd.setZero();
  }
}

void StreamedReference::evaluate(double t, Eigen::Ref<Eigen::VectorXd> x,
                                 Eigen::Ref<Eigen::VectorXd> xd, Eigen::Ref<Eigen::VectorXd> xdd) {
  if (mailbox_ && mailbox_->acquire()) take(mailbox_->front());
  if (has_pending_ && std::isfinite(t)) {
    pending_.time = t;
    take(pending_);
    has_pending_ = false;
  }
  if (!has_sample_) {
    x = initial_;
    xd.setZero();
    xdd.setZero();
    stale_ = true;
    ++stale_evaluations_;
    return;
  }
  const double age = t - current_.time;
  if (!std::isfinite(age)) {  // t not finite: the controller reports it
    x = current_.x;
    xd = current_.xd;
    xdd = current_.xdd;
    return;
  }
  stale_ = age > settings_.max_age;
  if (stale_) ++stale_evaluations_;
  if (settings_.extrapolation == Extrapolation::hold_sample) {
    x = current_.x;
    if (stale_) {
      xd.setZero();
      xdd.setZero();
    } else {
      xd = current_.xd;
      xdd = current_.xdd;
    }
    return;
  }
  // constant acceleration over the age; a stale sample holds at the value
  // extrapolated to max_age, so x_d does not jump when the stream stops
  const double tau = stale_ ? settings_.max_age : std::max(age, 0.0);
  x = current_.x + tau * current_.xd + (0.5 * tau * tau) * current_.xdd;
  if (stale_) {
    xd.setZero();
    xdd.setZero();
  } else {
    xd = current_.xd + tau * current_.xdd;
    xdd = current_.xdd;
  }
}

}  // namespace hitrack
