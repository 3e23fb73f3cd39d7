#include <cmath>
#include <stdexcept>

#include <Eigen/Eigenvalues>

#include "hitrack/baselines/damped_hierarchy.hpp"
#include "hitrack/baselines/inverse_extended_jacobian.hpp"
#include "hitrack/baselines/nullspace_projection_law.hpp"
#include "hitrack/baselines/task_jacobians.hpp"
#include "hitrack/baselines/weighted_tasks_law.hpp"
#include "hitrack/common/enum_names.hpp"
#include "hitrack/control/controller.hpp"
#include "hitrack/control/hierarchy.hpp"
#include "hitrack/math/smooth_step.hpp"
#include "hitrack/tasks/bound_task.hpp"

namespace hitrack {

namespace {
constexpr EnumName<StepStatus> kStepStatusNames[] = {
    {StepStatus::ok, "ok"},
    {StepStatus::degraded, "degraded"},
    {StepStatus::singular, "singular"},
    {StepStatus::non_finite_input, "non_finite_input"},
    {StepStatus::non_finite_output, "non_finite_output"},
    {StepStatus::invalid_input, "invalid_input"}};
}  // namespace

const char* to_string(StepStatus status) { return enum_name(status, kStepStatusNames); }

namespace {
constexpr EnumName<UpdateStatus> kUpdateStatusNames[] = {
    {UpdateStatus::ok, "ok"},
    {UpdateStatus::invalid_level, "invalid_level"},
    {UpdateStatus::wrong_size, "wrong_size"},
    {UpdateStatus::not_positive_definite, "not_positive_definite"},
    {UpdateStatus::invalid_value, "invalid_value"}};
}  // namespace

const char* to_string(UpdateStatus status) { return enum_name(status, kUpdateStatusNames); }

TaskGains TaskGains::defaults(int dim) {
  TaskGains g;
  g.stiffness = 100.0 * Eigen::MatrixXd::Identity(dim, dim);
  g.damping_factor = 5.0;
  return g;
}

namespace {

// Symmetric (to round-off) and positive definite, through `llt`, sized for A
// beforehand (so that set_gains() checks without allocating).
bool spd_in_place(const Eigen::MatrixXd& A, Eigen::LLT<Eigen::MatrixXd>& llt) {
  if (!A.allFinite()) return false;
  const double scale = A.cwiseAbs().maxCoeff();
  for (int r = 0; r < A.rows(); ++r)
    for (int c = 0; c < r; ++c)
      if (std::abs(A(r, c) - A(c, r)) > 1e-12 * scale) return false;
  llt.compute(A);
  return llt.info() == Eigen::Success;
}

bool positive_definite(const Eigen::MatrixXd& A) {
  Eigen::LLT<Eigen::MatrixXd> llt(A.rows());
  return spd_in_place(A, llt);
}

std::vector<int> dims_of(const std::vector<StackEntry>& stack) {
  std::vector<int> d;
  for (std::size_t i = 0; i < stack.size(); ++i) {
    if (!stack[i].task)
      throw std::invalid_argument("stack level " + std::to_string(i + 1) + " has no task");
    d.push_back(stack[i].task->dim());
  }
  return d;
}

}  // namespace

TrackingController::TrackingController(std::string name, std::shared_ptr<RobotModel> model,
                                       std::vector<StackEntry> stack,
                                       std::unique_ptr<TaskSpaceDecomposition> decomposition,
                                       ControlLaw law)
    : name_(std::move(name)),
      model_(std::move(model)),
      stack_(std::move(stack)),
      decomposition_(std::move(decomposition)),
      law_(law) {
  setup(nullptr);
}

TrackingController::TrackingController(std::string name, std::shared_ptr<RobotModel> model,
                                       std::vector<StackEntry> stack,
                                       std::unique_ptr<TaskSpaceDecomposition> decomposition,
                                       LawFactory make_law, const ControllerSettings& settings)
    : name_(std::move(name)),
      model_(std::move(model)),
      stack_(std::move(stack)),
      decomposition_(std::move(decomposition)),
      law_(settings.law),
      make_law_(make_law) {
  if (!make_law_) throw std::invalid_argument("controller '" + name_ + "': no control law");
  setup(&settings);
}

// The checks and sizes of both constructors; `settings` is given with a law
// factory (the baselines), null for (20)/(22).
void TrackingController::setup(const ControllerSettings* settings) {
  if (!model_) throw std::invalid_argument("controller '" + name_ + "': no robot model");
  if (stack_.empty()) throw std::invalid_argument("controller '" + name_ + "': the stack is empty");
  if (!decomposition_) throw std::invalid_argument("controller '" + name_ + "': no decomposition");
  const int n = model_->dof();
  const StackLayout& L = decomposition_->layout();
  if (decomposition_->dof() != n || L.count() != static_cast<int>(stack_.size()))
    throw std::invalid_argument("controller '" + name_ +
                                "': decomposition sized for another stack");
  const int m = L.total;
  std::vector<LawGains> law_gains;
  for (std::size_t i = 0; i < stack_.size(); ++i) {
    const StackEntry& e = stack_[i];
    const std::string where =
        "task '" + e.task->name() + "' (stack level " + std::to_string(i + 1) + ")";
    const int mi = e.task->dim();
    if (mi != L.dims[i]) throw std::invalid_argument(where + ": dimension differs from the layout");
    if (e.task->dof() != n)
      throw std::invalid_argument(where + ": built for " + std::to_string(e.task->dof()) +
                                  " joints, the model has " + std::to_string(n));
    auto* bound = dynamic_cast<BoundTask*>(e.task.get());
    bound_tasks_.push_back(bound);
    if (bound) {
      if (e.reference)
        throw std::invalid_argument(where + ": a bound task carries its own reference; give none");
      has_bounds_ = true;
    } else if (!e.reference) {
      throw std::invalid_argument(where + ": no reference");
    } else if (e.reference->dim() != mi)
      throw std::invalid_argument(where + ": reference has dimension " +
                                  std::to_string(e.reference->dim()) + ", the task " +
                                  std::to_string(mi));
    if (e.gains.stiffness.rows() != mi || e.gains.stiffness.cols() != mi)
      throw std::invalid_argument(where + ": stiffness K' must be " + std::to_string(mi) + "x" +
                                  std::to_string(mi) + ", got " +
                                  std::to_string(e.gains.stiffness.rows()) + "x" +
                                  std::to_string(e.gains.stiffness.cols()));
    if (!positive_definite(e.gains.stiffness))
      throw std::invalid_argument(where + ": stiffness K' must be symmetric positive definite");
    const bool from_lambda = e.gains.damping.size() == 0;
    law_gains.push_back({e.gains.stiffness, e.gains.damping, e.gains.damping_factor,
                         e.gains.max_feedback_velocity});
    if (!(e.gains.max_feedback_velocity > 0.0))
      throw std::invalid_argument(where + ": max_feedback_velocity must be > 0 (+inf for none)");
    if (from_lambda) {
      if (!(e.gains.damping_factor > 0.0) || !std::isfinite(e.gains.damping_factor))
        throw std::invalid_argument(where + ": damping factor must be > 0");
    } else {
      if (e.gains.damping.rows() != mi || e.gains.damping.cols() != mi)
        throw std::invalid_argument(where + ": damping D' must be " + std::to_string(mi) + "x" +
                                    std::to_string(mi));
      if (!positive_definite(e.gains.damping))
        throw std::invalid_argument(where + ": damping D' must be symmetric positive definite");
    }
  }
  if (m < n)
    warnings_.push_back("total task dimension m = " + std::to_string(m) +
                        " is less than the number of joints n = " + std::to_string(n) +
                        " (Assumption 1): " + std::to_string(n - m) +
                        " DoF are left uncontrolled; consider a joint task x_r = q last");

  levels_.assign(stack_.size(), LevelState{});
  for (int i = 0; i < L.count(); ++i) gain_check_.emplace_back(L.dims[i]);
  blend_offset_.setZero(m);
  blend_rate_.setZero(m);
  inertia_llt_ = Eigen::LLT<Eigen::MatrixXd>(n);
  qdd_free_.setZero(n);
  torque_limiter_ = std::make_unique<TorqueLimiter>(Eigen::VectorXd::Constant(n, INFINITY),
                                                    TorqueLimitMode::off, L);
  J_.setZero(m, n);
  Jdot_.setZero(m, n);
  nn_.setZero(n, n);
  if (make_law_)
    tracking_law_ = make_law_(n, L, law_gains, *settings);
  else
    tracking_law_ = std::make_unique<TrackingLaw>(n, L, law_gains, law_);
  for (std::size_t i = 0; i < stack_.size(); ++i)
    if (const char* why = tracking_law_->unsupported(law_gains[i].damping.size() != 0,
                                                     law_gains[i].max_feedback_velocity))
      throw std::invalid_argument("controller '" + name_ + "', task '" + stack_[i].task->name() +
                                  "' (stack level " + std::to_string(i + 1) + "): " + why);
  // the law reads and writes buffers owned here and by the model, sized once
  law_inputs_.M = &model_->inertia();
  law_inputs_.C = &model_->coriolis();
  law_inputs_.g = &model_->gravity();
  law_inputs_.qd = &model_->qd();
  law_inputs_.J = &J_;
  law_inputs_.Jdot = &Jdot_;
  law_inputs_.xd_d = &diag_.xd_desired;
  law_inputs_.xdd_d = &diag_.xdd_desired;
  law_inputs_.error = &diag_.error;
  law_outputs_ = {&diag_.v, &diag_.v_r, &diag_.s, &diag_.tau};
  tau_last_.setZero(n);
  for (Eigen::VectorXd* v : {&diag_.x, &diag_.x_desired, &diag_.xd_desired, &diag_.xdd_desired,
                             &diag_.error, &diag_.v, &diag_.v_r, &diag_.s})
    v->setZero(m);
  diag_.tau.setZero(n);
  diag_.tau_unlimited.setZero(n);
  diag_.ranks.assign(stack_.size(), 0);
  diag_.smallest_retained.assign(stack_.size(), 0.0);
  diag_.largest_discarded.assign(stack_.size(), 0.0);
}

StepStatus TrackingController::step(double t, const Eigen::Ref<const Eigen::VectorXd>& q,
                                    const Eigen::Ref<const Eigen::VectorXd>& qd,
                                    Eigen::Ref<Eigen::VectorXd> tau) {
  // Sizes first: writing a τ of another size, or reading q past its end, is
  // out of bounds in a Release build. Nothing is touched, not even the status.
  const int n = model_->dof();
  if (q.size() != n || qd.size() != n || tau.size() != n) return StepStatus::invalid_input;
  auto finish = [&](StepStatus s) {
    diag_.status = s;
    if (usable(s)) tau_last_ = diag_.tau;
    tau = tau_last_;
    return s;
  };
  // this step's own reports (a step that stops early has none)
  diag_.bound_switches = 0;
  diag_.free_motion_evaluated = false;
  diag_.torque_limit = TorqueLimitReport{};
  if (!q.allFinite() || !qd.allFinite() || !std::isfinite(t))
    return finish(StepStatus::non_finite_input);

  // model → tasks and references
  model_->update(q, qd);  // sizes checked above
  const StackLayout& L = decomposition_->layout();
  for (std::size_t i = 0; i < stack_.size(); ++i) {
    const int o = L.offsets[i], mi = L.dims[i];
    Task& task = *stack_[i].task;
    task.update(*model_, t);
    diag_.x.segment(o, mi) = task.value();
    write_level(static_cast<int>(i), t);
  }
  if (!diag_.x_desired.allFinite() || !diag_.xd_desired.allFinite() ||
      !diag_.xdd_desired.allFinite())
    return finish(StepStatus::non_finite_input);

  // tasks → decomposition (Ṁ = C + Cᵀ)
  nn_ = model_->coriolis();
  nn_ += model_->coriolis().transpose();
  if (has_bounds_) evaluate_free_motion(t);
  const bool exists = decomposition_->compute(model_->inertia(), nn_, J_, Jdot_);
  const StackDecomposition& d = decomposition_->result();
  diag_.ranks = d.ranks;
  diag_.smallest_retained = d.smallest_retained;
  diag_.largest_discarded = d.largest_discarded;
  diag_.total_rank = d.total_rank;
  if (!exists) return finish(StepStatus::singular);

  // decomposition → law → torque limits
  tracking_law_->evaluate(d, law_inputs_, law_outputs_);
  if (!diag_.tau.allFinite()) return finish(StepStatus::non_finite_output);
  diag_.tau_unlimited = diag_.tau;
  diag_.torque_limit = tracking_law_->limit(*torque_limiter_, d, law_inputs_, diag_.tau);
  return finish(d.total_rank < n ? StepStatus::degraded : StepStatus::ok);
}

// The active-set rule of the bound tasks (bound_task.hpp) needs the motion the
// stack would command without any bound row: the same decomposition and law
// with those rows zero, q̈_free = M⁻¹(τ_free − C q̇ − g). Only while a row is
// active or due to switch on; then the rows are rewritten for the real pass.
void TrackingController::evaluate_free_motion(double t) {
  bool needed = false;
  for (std::size_t i = 0; i < stack_.size(); ++i)
    needed =
        needed || (bound_tasks_[i] && levels_[i].enabled && bound_tasks_[i]->needs_free_motion());
  if (!needed) return;
  const StackLayout& L = decomposition_->layout();
  for (std::size_t i = 0; i < stack_.size(); ++i) {
    if (!bound_tasks_[i]) continue;
    J_.middleRows(L.offsets[i], L.dims[i]).setZero();
    Jdot_.middleRows(L.offsets[i], L.dims[i]).setZero();
  }
  bool known = decomposition_->compute(model_->inertia(), nn_, J_, Jdot_);
  if (known) {
    tracking_law_->evaluate(decomposition_->result(), law_inputs_, law_outputs_);
    inertia_llt_.compute(model_->inertia());
    qdd_free_ = diag_.tau;
    qdd_free_ -= model_->gravity();
    qdd_free_.noalias() -= model_->coriolis() * model_->qd();
    inertia_llt_.solveInPlace(qdd_free_);
    known = inertia_llt_.info() == Eigen::Success && qdd_free_.allFinite();
  }
  diag_.free_motion_evaluated = true;
  for (std::size_t i = 0; i < stack_.size(); ++i) {
    if (!bound_tasks_[i]) continue;
    if (levels_[i].enabled)
      diag_.bound_switches += bound_tasks_[i]->update_active_set(t, known ? qdd_free_ : no_motion_);
    write_level(static_cast<int>(i), t);  // the rows as the active set now has them
  }
}

// Level i's rows of J, J̇ (zero while switched off), its x_d, ẋ_d, ẍ_d (the
// task's own for a bound task, blended after set_enabled()) and x̃, from the
// task's last update.
void TrackingController::write_level(int i, double t) {
  const StackLayout& L = decomposition_->layout();
  const int o = L.offsets[i], mi = L.dims[i];
  const Task& task = *stack_[i].task;
  const LevelState& level = levels_[i];
  if (level.enabled) {
    J_.middleRows(o, mi) = task.jacobian();
    Jdot_.middleRows(o, mi) = task.jacobian_dot();
  } else {  // switched off: no degrees of freedom, no error
    J_.middleRows(o, mi).setZero();
    Jdot_.middleRows(o, mi).setZero();
  }
  auto xd = diag_.x_desired.segment(o, mi), xd_dot = diag_.xd_desired.segment(o, mi),
       xd_ddot = diag_.xdd_desired.segment(o, mi);
  if (bound_tasks_[i])
    bound_tasks_[i]->hold_reference(t, xd, xd_dot, xd_ddot);
  else
    stack_[i].reference->evaluate(t, xd, xd_dot, xd_ddot);
  if (level.start_pending || level.blending) apply_enable_blend(i, t);
  if (level.enabled)
    task.difference(diag_.x.segment(o, mi), xd, diag_.error.segment(o, mi));
  else
    diag_.error.segment(o, mi).setZero();
}

// δ(t) = w(τ) (δ₀ + δ̇₀ (t − t_e)) added to the reference of a level switched
// on (set_enabled()), with w = 1 − s(τ), s the smooth step 10τ³ − 15τ⁴ + 6τ⁵:
// w(0) = 1, w′(0) = w″(0) = 0,
// so δ(t_e) = δ₀, δ̇(t_e) = δ̇₀, and w(1) = w′(1) = w″(1) = 0.
void TrackingController::apply_enable_blend(int i, double t) {
  LevelState& level = levels_[i];
  const StackLayout& L = decomposition_->layout();
  const int o = L.offsets[i], mi = L.dims[i];
  auto x = diag_.x.segment(o, mi), xd = diag_.x_desired.segment(o, mi);
  auto xd_dot = diag_.xd_desired.segment(o, mi), xd_ddot = diag_.xdd_desired.segment(o, mi);
  auto offset = blend_offset_.segment(o, mi), rate = blend_rate_.segment(o, mi);
  if (level.start_pending) {
    level.start_pending = false;
    level.blending = true;
    level.blend_start = t;
    stack_[i].task->difference(x, xd, offset);
    rate.noalias() = J_.middleRows(o, mi) * model_->qd();
    rate -= xd_dot;
  }
  const double T = enable_blend_time_, tau = (t - level.blend_start) / T;
  if (tau >= 1.0) {
    level.blending = false;
    return;
  }
  const SmoothStep step = smooth_step(tau);  // w = 1 − s(τ)
  const double w = 1.0 - step.s, w1 = -step.ds / T, w2 = -step.dds / (T * T);
  const double elapsed = t - level.blend_start;
  for (int a = 0; a < mi; ++a) {
    const double u = offset(a) + rate(a) * elapsed;
    xd(a) += w * u;
    xd_dot(a) += w1 * u + w * rate(a);
    xd_ddot(a) += w2 * u + 2.0 * w1 * rate(a);
  }
}

UpdateStatus TrackingController::set_gains(int level, const TaskGains& gains) {
  if (level < 0 || level >= static_cast<int>(stack_.size())) return UpdateStatus::invalid_level;
  const int mi = decomposition_->layout().dims[level];
  const bool from_lambda = gains.damping.size() == 0;
  if (gains.stiffness.rows() != mi || gains.stiffness.cols() != mi ||
      (!from_lambda && (gains.damping.rows() != mi || gains.damping.cols() != mi)))
    return UpdateStatus::wrong_size;
  Eigen::LLT<Eigen::MatrixXd>& llt = gain_check_[level];
  if (!spd_in_place(gains.stiffness, llt) || (!from_lambda && !spd_in_place(gains.damping, llt)))
    return UpdateStatus::not_positive_definite;
  if (!(gains.max_feedback_velocity > 0.0) ||
      (from_lambda && (!(gains.damping_factor > 0.0) || !std::isfinite(gains.damping_factor))))
    return UpdateStatus::invalid_value;
  if (tracking_law_->unsupported(!from_lambda, gains.max_feedback_velocity))
    return UpdateStatus::invalid_value;
  tracking_law_->set_gains(level, gains.stiffness, gains.damping, gains.damping_factor,
                           gains.max_feedback_velocity);
  TaskGains& kept = stack_[level].gains;
  kept.stiffness = gains.stiffness;
  kept.damping = gains.damping;
  kept.damping_factor = gains.damping_factor;
  kept.max_feedback_velocity = gains.max_feedback_velocity;
  return UpdateStatus::ok;
}

UpdateStatus TrackingController::set_enabled(int level, bool on) {
  if (level < 0 || level >= static_cast<int>(stack_.size())) return UpdateStatus::invalid_level;
  LevelState& s = levels_[level];
  // a bound task's reference is its own: it needs no blend, and starts afresh
  if (on && !s.enabled) s.start_pending = !bound_tasks_[level];
  if (!on) {
    s.start_pending = s.blending = false;
    if (bound_tasks_[level]) bound_tasks_[level]->reset_active_set();
  }
  s.enabled = on;
  return UpdateStatus::ok;
}

UpdateStatus TrackingController::set_reference(int level, std::shared_ptr<Reference> reference) {
  if (level < 0 || level >= static_cast<int>(stack_.size()) || bound_tasks_[level])
    return UpdateStatus::invalid_level;
  if (!reference || reference->dim() != stack_[level].task->dim()) return UpdateStatus::wrong_size;
  stack_[level].reference = std::move(reference);
  return UpdateStatus::ok;
}

bool TrackingController::enabled(int level) const {
  return level >= 0 && level < static_cast<int>(levels_.size()) && levels_[level].enabled;
}

void TrackingController::configure(TorqueLimitMode mode, const Eigen::VectorXd& limits,
                                   double enable_blend_time) {
  const int n = model_->dof();
  if (limits.size() != 0 && limits.size() != n)
    throw std::invalid_argument("controller '" + name_ + "': " + std::to_string(limits.size()) +
                                " torque limits for " + std::to_string(n) + " joints");
  if (!(enable_blend_time > 0.0) || !std::isfinite(enable_blend_time))
    throw std::invalid_argument("controller '" + name_ + "': enable_blend_time must be > 0");
  if (mode == TorqueLimitMode::scale && !tracking_law_->has_task_shares())
    throw std::invalid_argument("controller '" + name_ + "': law '" + tracking_law_->name() +
                                "' has no per-task torque shares to scale; use torque limit mode "
                                "clip");
  torque_limiter_ = std::make_unique<TorqueLimiter>(
      limits.size() == 0 ? model_->effort_limit() : limits, mode, decomposition_->layout());
  enable_blend_time_ = enable_blend_time;
}

namespace {

// The two factories differ only in the decomposition and its one parameter.
template <class Decomposition>
std::unique_ptr<TrackingController> make_tracker(const char* factory, const char* name,
                                                 std::shared_ptr<RobotModel> model,
                                                 std::vector<StackEntry> stack,
                                                 const ControllerSettings& settings,
                                                 double ControllerSettings::*parameter) {
  if (!model) throw std::invalid_argument(std::string(factory) + ": no robot model");
  auto dec = std::make_unique<Decomposition>(model->dof(), StackLayout(dims_of(stack)),
                                             settings.*parameter);
  auto controller = std::make_unique<TrackingController>(name, std::move(model), std::move(stack),
                                                         std::move(dec), settings.law);
  controller->configure(settings.torque_limit_mode, settings.torque_limits,
                        settings.enable_blend_time);
  return controller;
}

}  // namespace

std::unique_ptr<TrackingController> make_hierarchical_tracker(std::shared_ptr<RobotModel> model,
                                                              std::vector<StackEntry> stack,
                                                              const ControllerSettings& settings) {
  return make_tracker<Hierarchy>("make_hierarchical_tracker", "hierarchical", std::move(model),
                                 std::move(stack), settings, &ControllerSettings::svd_threshold);
}

std::unique_ptr<TrackingController> make_inverse_tracker(std::shared_ptr<RobotModel> model,
                                                         std::vector<StackEntry> stack,
                                                         const ControllerSettings& settings) {
  // [13] inverts J̄: an inactive bound row (J_a = 0) would make it singular
  for (const StackEntry& e : stack)
    if (e.task && dynamic_cast<const BoundTask*>(e.task.get()))
      throw std::invalid_argument("make_inverse_tracker: task '" + e.task->name() +
                                  "' is a bound task; the [13] baseline inverts the extended "
                                  "Jacobian, which its inactive rows (J = 0) make singular");
  return make_tracker<InverseExtendedJacobian>("make_inverse_tracker", "dietrich_ott",
                                               std::move(model), std::move(stack), settings,
                                               &ControllerSettings::singular_tolerance);
}

namespace {

// A baseline: its decomposition and its law (from the checked gains).
std::unique_ptr<TrackingController> make_baseline(
    const char* name, std::shared_ptr<RobotModel> model, std::vector<StackEntry> stack,
    const ControllerSettings& settings,
    std::unique_ptr<TaskSpaceDecomposition> (*decomposition)(int dof, StackLayout layout,
                                                             const ControllerSettings&),
    TrackingController::LawFactory law) {
  if (!model) throw std::invalid_argument(std::string("make_controller: no robot model"));
  auto dec = decomposition(model->dof(), StackLayout(dims_of(stack)), settings);
  auto controller = std::make_unique<TrackingController>(name, std::move(model), std::move(stack),
                                                         std::move(dec), law, settings);
  controller->configure(settings.torque_limit_mode, settings.torque_limits,
                        settings.enable_blend_time);
  return controller;
}

// the damped hierarchy, with its derivatives for (20)/(22), without them for
// the null-space law (which uses J̄^# alone)
template <bool Derivatives>
std::unique_ptr<TaskSpaceDecomposition> damped_decomposition(int dof, StackLayout layout,
                                                             const ControllerSettings& s) {
  if (!(s.svd_threshold > 0.0))
    throw std::invalid_argument("the damped controllers damp below svd_threshold: it must be > 0");
  return std::make_unique<DampedHierarchy>(dof, std::move(layout), s.svd_threshold, s.damping,
                                           Derivatives);
}

std::unique_ptr<TaskSpaceDecomposition> task_jacobians(int dof, StackLayout layout,
                                                       const ControllerSettings& s) {
  return std::make_unique<TaskJacobians>(dof, std::move(layout), s.svd_threshold);
}

std::unique_ptr<StackLaw> proposed_law(int dof, const StackLayout& layout,
                                       const std::vector<LawGains>& gains,
                                       const ControllerSettings& s) {
  return std::make_unique<TrackingLaw>(dof, layout, gains, s.law);
}

std::unique_ptr<StackLaw> nullspace_law(int dof, const StackLayout& layout,
                                        const std::vector<LawGains>& gains,
                                        const ControllerSettings&) {
  return std::make_unique<NullSpaceProjectionLaw>(dof, layout, gains);
}

std::unique_ptr<StackLaw> weighted_law(int dof, const StackLayout& layout,
                                       const std::vector<LawGains>& gains,
                                       const ControllerSettings& s) {
  return std::make_unique<WeightedTasksLaw>(
      dof, layout, gains,
      s.task_weights.empty() ? default_task_weights(layout.count()) : s.task_weights,
      s.regularization);
}

}  // namespace

const std::vector<std::string>& controller_kinds() {
  static const std::vector<std::string> names{"hierarchical", "dietrich_ott", "hierarchical_damped",
                                              "nullspace_dls", "soft_weighted"};
  return names;
}

std::unique_ptr<TrackingController> make_controller(const std::string& name,
                                                    std::shared_ptr<RobotModel> model,
                                                    std::vector<StackEntry> stack,
                                                    const ControllerSettings& settings) {
  if (name == "hierarchical")
    return make_hierarchical_tracker(std::move(model), std::move(stack), settings);
  if (name == "dietrich_ott")
    return make_inverse_tracker(std::move(model), std::move(stack), settings);
  if (name == "hierarchical_damped")
    return make_baseline("hierarchical_damped", std::move(model), std::move(stack), settings,
                         damped_decomposition<true>, proposed_law);
  if (name == "nullspace_dls")
    return make_baseline("nullspace_dls", std::move(model), std::move(stack), settings,
                         damped_decomposition<false>, nullspace_law);
  if (name == "soft_weighted")
    return make_baseline("soft_weighted", std::move(model), std::move(stack), settings,
                         task_jacobians, weighted_law);
  const std::vector<std::string>& kinds = controller_kinds();
  std::string expected;
  for (std::size_t k = 0; k < kinds.size(); ++k)
    expected += (k == 0 ? "'" : k + 1 < kinds.size() ? ", '" : " or '") + kinds[k] + "'";
  throw std::invalid_argument("unknown controller '" + name + "' (expected " + expected + ")");
}

}  // namespace hitrack
