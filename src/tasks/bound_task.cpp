#include "hitrack/tasks/bound_task.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace hitrack {

namespace {

void check_settings(const std::string& where, const BoundSettings& s) {
  auto fail = [&](const std::string& what) { throw std::invalid_argument(where + ": " + what); };
  if (!(s.stop_margin >= 0.0) || !std::isfinite(s.stop_margin))
    fail("stop_margin must be finite and >= 0");
  if (!(s.braking_acceleration > 0.0) || !std::isfinite(s.braking_acceleration))
    fail("braking_acceleration must be finite and > 0");
  if (!(s.release_acceleration >= 0.0) || !std::isfinite(s.release_acceleration))
    fail("release_acceleration must be finite and >= 0");
  if (!(s.release_velocity >= 0.0) || !std::isfinite(s.release_velocity))
    fail("release_velocity must be finite and >= 0");
  if (!(s.min_braking_time > 0.0) || !(s.max_braking_time >= s.min_braking_time) ||
      !std::isfinite(s.max_braking_time))
    fail("braking times must satisfy 0 < min_braking_time <= max_braking_time < inf");
}

// p(τ) = Σ c_k τ^k on τ ∈ [0, 1] with p(0) = p0, p'(0) = v0 T, p''(0) = a0 T²,
// p(1) = p1, p'(1) = p''(1) = 0 (τ-derivatives).
void quintic(double p0, double v0, double a0, double p1, double T, double* c) {
  c[0] = p0;
  c[1] = v0 * T;
  c[2] = 0.5 * a0 * T * T;
  const double h = p1 - c[0] - c[1] - c[2], g1 = -c[1] - 2.0 * c[2], g2 = -2.0 * c[2];
  c[3] = 10.0 * h - 4.0 * g1 + 0.5 * g2;
  c[4] = -15.0 * h + 7.0 * g1 - g2;
  c[5] = 6.0 * h - 3.0 * g1 + 0.5 * g2;
}

// Largest value of the profile, sampled (with p(1) = p1 as the target).
double profile_peak(const double* c) {
  double peak = -std::numeric_limits<double>::infinity();
  constexpr int kSamples = 64;
  for (int k = 0; k <= kSamples; ++k) {
    const double s = static_cast<double>(k) / kSamples;
    const double p = c[0] + s * (c[1] + s * (c[2] + s * (c[3] + s * (c[4] + s * c[5]))));
    peak = std::max(peak, p);
  }
  return peak;
}

}  // namespace

BoundTask::BoundTask(std::string name, std::unique_ptr<Task> inner, Eigen::VectorXd lower,
                     Eigen::VectorXd upper, BoundSettings settings)
    : Task(name, inner ? inner->dim() : 1, inner ? inner->dof() : 1),
      inner_(std::move(inner)),
      lower_(std::move(lower)),
      upper_(std::move(upper)),
      settings_(settings) {
  const std::string where = "bound task '" + this->name() + "'";
  if (!inner_) throw std::invalid_argument(where + ": no inner task");
  const int m = inner_->dim();
  if (lower_.size() != m || upper_.size() != m)
    throw std::invalid_argument(where + ": lower and upper bounds must have " + std::to_string(m) +
                                " entries (the inner task's rows), got " +
                                std::to_string(lower_.size()) + " and " +
                                std::to_string(upper_.size()));
  check_settings(where, settings_);
  for (int a = 0; a < m; ++a) {
    const std::string row = where + ", row " + std::to_string(a);
    if (std::isnan(lower_(a)) || std::isnan(upper_(a)))
      throw std::invalid_argument(row + ": bound is NaN");
    if (lower_(a) == std::numeric_limits<double>::infinity() ||
        upper_(a) == -std::numeric_limits<double>::infinity())
      throw std::invalid_argument(row + ": lower bound +inf or upper bound -inf");
    if (!std::isfinite(lower_(a)) && !std::isfinite(upper_(a)))
      throw std::invalid_argument(row + ": no finite bound");
    if (std::isfinite(lower_(a)) && std::isfinite(upper_(a)) &&
        !(upper_(a) - lower_(a) > 2.0 * settings_.stop_margin))
      throw std::invalid_argument(row + ": needs upper - lower > 2 stop_margin (" +
                                  std::to_string(lower_(a)) + ", " + std::to_string(upper_(a)) +
                                  ")");
  }
  rows_.resize(m);
  rate_.setZero(m);
  bias_.setZero(m);
  free_acceleration_.setZero(m);
  margin_.setConstant(m, std::numeric_limits<double>::infinity());
}

BoundTask::BoundTask(const BoundTask& other)
    : Task(other),
      inner_(other.inner_->clone()),
      lower_(other.lower_),
      upper_(other.upper_),
      settings_(other.settings_),
      rows_(other.rows_),
      rate_(other.rate_),
      bias_(other.bias_),
      free_acceleration_(other.free_acceleration_),
      margin_(other.margin_),
      needs_free_motion_(other.needs_free_motion_),
      activations_(other.activations_),
      releases_(other.releases_),
      last_switch_time_(other.last_switch_time_),
      min_margin_(other.min_margin_) {}

std::unique_ptr<Task> BoundTask::clone() const {
  return std::unique_ptr<Task>(new BoundTask(*this));
}

int BoundTask::active_count() const {
  int k = 0;
  for (const Row& r : rows_) k += r.side != 0;
  return k;
}

void BoundTask::reset_active_set() {
  for (Row& r : rows_) r = Row{};
  needs_free_motion_ = false;
  write_rows();
}

void BoundTask::reset_record() {
  activations_ = releases_ = 0;
  last_switch_time_ = std::numeric_limits<double>::quiet_NaN();
  min_margin_ = std::numeric_limits<double>::infinity();
}

void BoundTask::update(const RobotModel& model, double t) {
  inner_->update(model, t);
  value_ = inner_->value();
  rate_.noalias() = inner_->jacobian() * model.qd();
  bias_.noalias() = inner_->jacobian_dot() * model.qd();
  const double stop = settings_.stop_margin, a_b = settings_.braking_acceleration;
  needs_free_motion_ = false;
  for (int a = 0; a < dim(); ++a) {
    const double x = value_(a), v = rate_(a);
    margin_(a) = std::min(x - lower_(a), upper_(a) - x);
    // a NaN margin (non-finite state) counts as crossed
    min_margin_ = std::isnan(margin_(a)) ? -std::numeric_limits<double>::infinity()
                                         : std::min(min_margin_, margin_(a));
    Row& r = rows_[a];
    // a row released near its stop point is re-armed once it is 2δ away from
    // the bound; until then it switches on only halfway between the stop
    // point and the bound, so that noise at the stop point cannot toggle it
    if (r.released_near && margin_(a) > 2.0 * stop) r.released_near = false;
    const double trigger = r.released_near ? 0.5 * stop : stop;
    const double reach = v * std::abs(v) / (2.0 * a_b);  // braking distance, signed
    r.due = r.side == 0 && ((v > 0.0 && x + reach >= upper_(a) - trigger) || x > upper_(a) ||
                            (v < 0.0 && x + reach <= lower_(a) + trigger) || x < lower_(a));
    needs_free_motion_ = needs_free_motion_ || r.due || r.side != 0;
  }
  write_rows();
}

void BoundTask::write_rows() {
  for (int a = 0; a < dim(); ++a) {
    if (rows_[a].side != 0) {
      jacobian_.row(a) = inner_->jacobian().row(a);
      jacobian_dot_.row(a) = inner_->jacobian_dot().row(a);
    } else {
      jacobian_.row(a).setZero();
      jacobian_dot_.row(a).setZero();
    }
  }
}

void BoundTask::activate(int a, double t, double acceleration) {
  Row& r = rows_[a];
  const double x = value_(a), v = rate_(a);
  // the bound being approached (or crossed)
  const bool upper_side = x > upper_(a) || (x >= lower_(a) && v > 0.0);
  r.side = upper_side ? 1 : -1;
  const double target =
      upper_side ? upper_(a) - settings_.stop_margin : lower_(a) + settings_.stop_margin;
  // mirror to an approach from below: y = side·x, target y1 (the stop point)
  // and the bound y_b = y1 + δ above
  const double y0 = r.side * x, vy = r.side * v, ay = r.side * acceleration, y1 = r.side * target;
  const double y_bound = y1 + settings_.stop_margin;
  double T, ceiling;
  if (vy > 0.0 && y1 > y0) {
    // braking before the stop point: the time a linear slow-down would take,
    // shortened while the profile (still accelerating) would pass the stop point
    T = 2.0 * (y1 - y0) / vy;
    ceiling = y1;
  } else {
    // at or past the stop point (switched on inside the margin, past the
    // bound, or at rest): turn back at about a_b, a rest-to-rest quintic's
    // peak acceleration being 5.77 Δ/T², plus the time to stop ẋ at a_b;
    // shortened only while the profile would pass the bound
    T = std::sqrt(5.78 * std::abs(y1 - y0) / settings_.braking_acceleration) +
        2.0 * std::max(vy, 0.0) / settings_.braking_acceleration;
    ceiling = std::max(y0, y_bound);
  }
  T = std::clamp(T, settings_.min_braking_time, settings_.max_braking_time);
  double c[6];
  quintic(y0, vy, ay, y1, T, c);
  const double tolerance = 1e-9 + 1e-6 * std::abs(y1 - y0);
  while (profile_peak(c) > ceiling + tolerance && T > settings_.min_braking_time) {
    T = std::max(settings_.min_braking_time, 0.8 * T);
    quintic(y0, vy, ay, y1, T, c);
  }
  r.t0 = t;
  r.duration = T;
  for (int k = 0; k < 6; ++k) r.c[k] = r.side * c[k];  // back to x
  ++activations_;
  last_switch_time_ = t;
}

int BoundTask::update_active_set(double t, const Eigen::Ref<const Eigen::VectorXd>& qdd_free) {
  // a free acceleration that could not be computed (or is not finite) leaves
  // every row as it is but lets due rows switch on with ẍ_d = 0
  const bool known = qdd_free.size() == inner_->dof() && qdd_free.allFinite();
  if (known) {
    free_acceleration_.noalias() = inner_->jacobian() * qdd_free;
    free_acceleration_ += bias_;  // ẍ = J q̈ + J̇ q̇
  }
  int switched = 0;
  for (int a = 0; a < dim(); ++a) {
    Row& r = rows_[a];
    if (r.side != 0) {
      // released only at rest at the hold, inside the bounds, and pulled away
      const bool holding = t >= r.t0 + r.duration && margin_(a) >= 0.0;
      if (known && holding && r.side * free_acceleration_(a) < -settings_.release_acceleration &&
          r.side * rate_(a) <= settings_.release_velocity) {
        r.side = 0;
        r.released_near = true;
        ++releases_;
        last_switch_time_ = t;
        ++switched;
      }
    } else if (r.due) {
      activate(a, t, known ? free_acceleration_(a) : 0.0);
      r.due = false;
      ++switched;
    }
  }
  if (switched > 0) write_rows();
  return switched;
}

void BoundTask::hold_reference(double t, Eigen::Ref<Eigen::VectorXd> x,
                               Eigen::Ref<Eigen::VectorXd> xd,
                               Eigen::Ref<Eigen::VectorXd> xdd) const {
  for (int a = 0; a < dim(); ++a) {
    const Row& r = rows_[a];
    if (r.side == 0) {
      x(a) = value_(a);
      xd(a) = 0.0;
      xdd(a) = 0.0;
      continue;
    }
    const double T = r.duration, s = std::clamp((t - r.t0) / T, 0.0, 1.0);
    const double* c = r.c;
    x(a) = c[0] + s * (c[1] + s * (c[2] + s * (c[3] + s * (c[4] + s * c[5]))));
    if (s >= 1.0) {
      xd(a) = 0.0;
      xdd(a) = 0.0;
    } else {
      xd(a) = (c[1] + s * (2 * c[2] + s * (3 * c[3] + s * (4 * c[4] + s * 5 * c[5])))) / T;
      xdd(a) = (2 * c[2] + s * (6 * c[3] + s * (12 * c[4] + s * 20 * c[5]))) / (T * T);
    }
  }
}

void BoundTask::difference(const Eigen::Ref<const Eigen::VectorXd>& x,
                           const Eigen::Ref<const Eigen::VectorXd>& xd,
                           Eigen::Ref<Eigen::VectorXd> out) const {
  inner_->difference(x, xd, out);
  for (int a = 0; a < dim(); ++a)
    if (rows_[a].side == 0) out(a) = 0.0;
}

}  // namespace hitrack
