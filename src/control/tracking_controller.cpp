#include <cmath>
#include <stdexcept>

#include <Eigen/Eigenvalues>

#include "hitrack/baselines/inverse_extended_jacobian.hpp"
#include "hitrack/controller.hpp"
#include "hitrack/hierarchy.hpp"

namespace hitrack {

const char* to_string(StepStatus status) {
  switch (status) {
    case StepStatus::ok:
      return "ok";
    case StepStatus::degraded:
      return "degraded";
    case StepStatus::singular:
      return "singular";
    case StepStatus::non_finite_input:
      return "non_finite_input";
    case StepStatus::non_finite_output:
      return "non_finite_output";
  }
  return "unknown";
}

const char* to_string(ControlLaw law) {
  return law == ControlLaw::Decoupled ? "decoupled" : "feedforward";
}

TaskGains TaskGains::defaults(int dim) {
  TaskGains g;
  g.stiffness = 100.0 * Eigen::MatrixXd::Identity(dim, dim);
  g.damping_factor = 5.0;
  return g;
}

namespace {

bool positive_definite(const Eigen::MatrixXd& A) {
  if (!A.allFinite() || !A.isApprox(A.transpose(), 1e-12)) return false;
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(A, Eigen::EigenvaluesOnly);
  return es.eigenvalues().minCoeff() > 0.0;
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
  if (!model_) throw std::invalid_argument("controller '" + name_ + "': no robot model");
  if (stack_.empty()) throw std::invalid_argument("controller '" + name_ + "': the stack is empty");
  if (!decomposition_) throw std::invalid_argument("controller '" + name_ + "': no decomposition");
  const int n = model_->dof();
  const StackLayout& L = decomposition_->layout();
  if (decomposition_->dof() != n || L.count() != static_cast<int>(stack_.size()))
    throw std::invalid_argument("controller '" + name_ +
                                "': decomposition sized for another stack");
  const int m = L.total;
  Kp_.setZero(m, m);
  Dp_fixed_.setZero(m, m);
  for (std::size_t i = 0; i < stack_.size(); ++i) {
    const StackEntry& e = stack_[i];
    const std::string where =
        "task '" + e.task->name() + "' (stack level " + std::to_string(i + 1) + ")";
    const int mi = e.task->dim(), o = L.offsets[i];
    if (mi != L.dims[i]) throw std::invalid_argument(where + ": dimension differs from the layout");
    if (e.task->dof() != n)
      throw std::invalid_argument(where + ": built for " + std::to_string(e.task->dof()) +
                                  " joints, the model has " + std::to_string(n));
    if (!e.reference) throw std::invalid_argument(where + ": no reference");
    if (e.reference->dim() != mi)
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
    Kp_.block(o, o, mi, mi) = e.gains.stiffness;
    const bool from_lambda = e.gains.damping.size() == 0;
    damping_from_lambda_.push_back(from_lambda);
    if (from_lambda) {
      if (!(e.gains.damping_factor > 0.0) || !std::isfinite(e.gains.damping_factor))
        throw std::invalid_argument(where + ": damping factor must be > 0");
    } else {
      if (e.gains.damping.rows() != mi || e.gains.damping.cols() != mi)
        throw std::invalid_argument(where + ": damping D' must be " + std::to_string(mi) + "x" +
                                    std::to_string(mi));
      if (!positive_definite(e.gains.damping))
        throw std::invalid_argument(where + ": damping D' must be symmetric positive definite");
      Dp_fixed_.block(o, o, mi, mi) = e.gains.damping;
    }
  }
  if (m < n)
    warnings_.push_back("total task dimension m = " + std::to_string(m) +
                        " is less than the number of joints n = " + std::to_string(n) +
                        " (Assumption 1): " + std::to_string(n - m) +
                        " DoF are left uncontrolled; consider a joint task x_r = q last");

  J_.setZero(m, n);
  Jdot_.setZero(m, n);
  for (Eigen::MatrixXd* A : {&Lambda_, &Gamma_, &Gamma_d_, &K_, &Kdot_, &D_, &mm_, &mm2_})
    A->setZero(m, m);
  nm_.setZero(n, m);
  nn_.setZero(n, n);
  for (Eigen::VectorXd* v : {&w_, &wdot_, &vd_, &vd_dot_, &vr_dot_, &xtilde_dot_, &f_, &mv_})
    v->setZero(m);
  tau_last_.setZero(n);
  for (Eigen::VectorXd* v : {&diag_.x, &diag_.x_desired, &diag_.xd_desired, &diag_.xdd_desired,
                             &diag_.error, &diag_.v, &diag_.v_r, &diag_.s})
    v->setZero(m);
  diag_.tau.setZero(n);
  diag_.ranks.assign(stack_.size(), 0);
  diag_.smallest_retained.assign(stack_.size(), 0.0);
  diag_.largest_discarded.assign(stack_.size(), 0.0);
}

StepStatus TrackingController::step(double t, const Eigen::Ref<const Eigen::VectorXd>& q,
                                    const Eigen::Ref<const Eigen::VectorXd>& qd,
                                    Eigen::Ref<Eigen::VectorXd> tau) {
  auto finish = [&](StepStatus s) {
    diag_.status = s;
    if (usable(s)) tau_last_ = diag_.tau;
    tau = tau_last_;
    return s;
  };
  if (!q.allFinite() || !qd.allFinite() || !std::isfinite(t))
    return finish(StepStatus::non_finite_input);

  // model → tasks and references
  model_->update(q, qd);
  const StackLayout& L = decomposition_->layout();
  for (std::size_t i = 0; i < stack_.size(); ++i) {
    const int o = L.offsets[i], mi = L.dims[i];
    Task& task = *stack_[i].task;
    task.update(*model_, t);
    diag_.x.segment(o, mi) = task.value();
    J_.middleRows(o, mi) = task.jacobian();
    Jdot_.middleRows(o, mi) = task.jacobian_dot();
    stack_[i].reference->evaluate(t, diag_.x_desired.segment(o, mi),
                                  diag_.xd_desired.segment(o, mi),
                                  diag_.xdd_desired.segment(o, mi));
    task.difference(diag_.x.segment(o, mi), diag_.x_desired.segment(o, mi),
                    diag_.error.segment(o, mi));
  }
  if (!diag_.x_desired.allFinite() || !diag_.xd_desired.allFinite() ||
      !diag_.xdd_desired.allFinite())
    return finish(StepStatus::non_finite_input);

  // tasks → decomposition (Ṁ = C + Cᵀ)
  nn_ = model_->coriolis();
  nn_ += model_->coriolis().transpose();
  const bool exists = decomposition_->compute(model_->inertia(), nn_, J_, Jdot_);
  const StackDecomposition& d = decomposition_->result();
  diag_.ranks = d.ranks;
  diag_.smallest_retained = d.smallest_retained;
  diag_.largest_discarded = d.largest_discarded;
  diag_.total_rank = d.total_rank;
  if (!exists) return finish(StepStatus::singular);

  // decomposition → law
  evaluate_law();
  if (!diag_.tau.allFinite()) return finish(StepStatus::non_finite_output);
  return finish(d.total_rank < model_->dof() ? StepStatus::degraded : StepStatus::ok);
}

void TrackingController::evaluate_law() {
  const StackDecomposition& d = decomposition_->result();
  const StackLayout& L = decomposition_->layout();
  const Eigen::MatrixXd& M = model_->inertia();
  const Eigen::MatrixXd& C = model_->coriolis();
  const Eigen::VectorXd& qd = model_->qd();
  const Eigen::VectorXd& xd_d = diag_.xd_desired;
  const Eigen::VectorXd& x_err = diag_.error;

  // Λ = J̄⁺ᵀ M J̄⁺,  Γ = J̄⁺ᵀ (C J̄⁺ + M d(J̄⁺)),  Γ_d its diagonal blocks   (16)–(18)
  nm_.noalias() = M * d.jbar_pinv;
  Lambda_.noalias() = d.jbar_pinv.transpose() * nm_;
  nm_.noalias() = C * d.jbar_pinv;
  nm_.noalias() += M * d.jbar_pinv_dot;
  Gamma_.noalias() = d.jbar_pinv.transpose() * nm_;
  Gamma_d_.setZero();
  D_.setZero();  // D′ first, projected below
  for (int i = 0; i < L.count(); ++i) {
    const int o = L.offsets[i], mi = L.dims[i];
    Gamma_d_.block(o, o, mi, mi) = Gamma_.block(o, o, mi, mi);
    if (damping_from_lambda_[i])
      D_.block(o, o, mi, mi) = stack_[i].gains.damping_factor * Lambda_.block(o, o, mi, mi);
    else
      D_.block(o, o, mi, mi) = Dp_fixed_.block(o, o, mi, mi);
  }

  // v = J̄ q̇;  w = T⁻¹ ẋ_d;  v_d = Π w;  K = Π K′ Π;  v_r = v_d − K x̃;  s = v − v_r
  diag_.v.noalias() = d.jbar * qd;
  w_ = xd_d;
  d.T.triangularView<Eigen::UnitLower>().solveInPlace(w_);
  vd_.noalias() = d.Pi * w_;
  mm_.noalias() = Kp_ * d.Pi;
  K_.noalias() = d.Pi * mm_;
  diag_.v_r = vd_;
  diag_.v_r.noalias() -= K_ * x_err;
  diag_.s = diag_.v - diag_.v_r;

  // v̇_r = Π̇ w + Π T⁻¹(ẍ_d − Ṫ w) − K̇ x̃ − K (J q̇ − ẋ_d)
  wdot_ = diag_.xdd_desired;
  wdot_.noalias() -= d.T_dot * w_;
  d.T.triangularView<Eigen::UnitLower>().solveInPlace(wdot_);
  vd_dot_.noalias() = d.Pi_dot * w_;
  vd_dot_.noalias() += d.Pi * wdot_;
  Kdot_.noalias() = d.Pi_dot * mm_;  // Π̇ K′ Π
  mm2_.noalias() = Kp_ * d.Pi_dot;
  Kdot_.noalias() += d.Pi * mm2_;  // + Π K′ Π̇
  xtilde_dot_.noalias() = J_ * qd;
  xtilde_dot_ -= xd_d;
  vr_dot_ = vd_dot_;
  vr_dot_.noalias() -= Kdot_ * x_err;
  vr_dot_.noalias() -= K_ * xtilde_dot_;

  // D = Π D′ Π
  mm2_.noalias() = D_ * d.Pi;
  D_.noalias() = d.Pi * mm2_;

  // f = Λ v̇_r + Γ_d v_r + Γ_s v − D s   (20)   or   Λ v̇_r + Γ v_r − D s   (22)
  f_.noalias() = Lambda_ * vr_dot_;
  if (law_ == ControlLaw::Decoupled) {
    f_.noalias() += Gamma_d_ * diag_.v_r;
    mv_ = diag_.v;
    f_.noalias() += Gamma_ * mv_;
    f_.noalias() -= Gamma_d_ * mv_;
  } else {
    f_.noalias() += Gamma_ * diag_.v_r;
  }
  f_.noalias() -= D_ * diag_.s;
  diag_.tau = model_->gravity();
  diag_.tau.noalias() += d.jbar.transpose() * f_;
}

std::unique_ptr<TrackingController> make_hierarchical_tracker(std::shared_ptr<RobotModel> model,
                                                              std::vector<StackEntry> stack,
                                                              const ControllerSettings& settings) {
  if (!model) throw std::invalid_argument("make_hierarchical_tracker: no robot model");
  auto dec = std::make_unique<Hierarchy>(model->dof(), StackLayout(dims_of(stack)),
                                         settings.svd_threshold);
  return std::make_unique<TrackingController>("hierarchical", std::move(model), std::move(stack),
                                              std::move(dec), settings.law);
}

std::unique_ptr<TrackingController> make_inverse_tracker(std::shared_ptr<RobotModel> model,
                                                         std::vector<StackEntry> stack,
                                                         const ControllerSettings& settings) {
  if (!model) throw std::invalid_argument("make_inverse_tracker: no robot model");
  auto dec = std::make_unique<InverseExtendedJacobian>(model->dof(), StackLayout(dims_of(stack)),
                                                       settings.singular_tolerance);
  return std::make_unique<TrackingController>("dietrich_ott", std::move(model), std::move(stack),
                                              std::move(dec), settings.law);
}

std::unique_ptr<TrackingController> make_controller(const std::string& name,
                                                    std::shared_ptr<RobotModel> model,
                                                    std::vector<StackEntry> stack,
                                                    const ControllerSettings& settings) {
  if (name == "hierarchical")
    return make_hierarchical_tracker(std::move(model), std::move(stack), settings);
  if (name == "dietrich_ott")
    return make_inverse_tracker(std::move(model), std::move(stack), settings);
  throw std::invalid_argument("unknown controller '" + name +
                              "' (expected 'hierarchical' or 'dietrich_ott')");
}

}  // namespace hitrack
