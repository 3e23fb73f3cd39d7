#include "run_log.hpp"

#include <cmath>
#include <limits>

#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include "hitrack/tasks/gated_task.hpp"

namespace hitrack::python {

namespace py = pybind11;

RunLog::RunLog(int log_every) : every_(log_every) {
  if (log_every < 1) throw py::value_error("log_every must be >= 1");
}

void RunLog::record(double t, const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                    const TrackingController& controller) {
  const ControllerDiagnostics& d = controller.diagnostics();
  if (n_ < 0) {  // the layout, from the first step
    n_ = controller.model().dof();
    m_ = controller.layout().total;
    r_ = controller.layout().count();
    task_dims_ = controller.layout().dims;
    joint_names_ = controller.model().joint_names();
    for (const StackEntry& e : controller.stack()) task_names_.push_back(e.task->name());
  }
  row_.clear();
  row_.push_back(t);
  row_.insert(row_.end(), q.data(), q.data() + n_);
  row_.insert(row_.end(), qd.data(), qd.data() + n_);
  row_.insert(row_.end(), d.tau.data(), d.tau.data() + n_);
  row_.insert(row_.end(), d.x.data(), d.x.data() + m_);
  row_.insert(row_.end(), d.x_desired.data(), d.x_desired.data() + m_);
  row_.insert(row_.end(), d.error.data(), d.error.data() + m_);
  const StackLayout& layout = controller.layout();
  for (int i = 0; i < r_; ++i)
    row_.push_back(d.error.segment(layout.offsets[i], layout.dims[i]).norm());
  for (int i = 0; i < r_; ++i) row_.push_back(d.ranks[i]);
  for (int i = 0; i < r_; ++i) {
    const auto* gated = dynamic_cast<const GatedTask*>(controller.stack()[i].task.get());
    row_.push_back(gated ? gated->coefficient() : std::numeric_limits<double>::quiet_NaN());
  }
  row_.push_back(d.s.norm());
  row_.push_back(static_cast<double>(static_cast<int>(d.status)));
  last_appended_ = false;
  if (seen_++ % every_ == 0) append_row();
}

void RunLog::append_row() {
  rows_.insert(rows_.end(), row_.begin(), row_.end());
  last_appended_ = true;
}

py::dict RunLog::arrays() const {
  py::dict out;
  const long width = static_cast<long>(row_.size());
  // the last step is kept even when it is not a multiple of log_every
  std::vector<double> all = rows_;
  if (!last_appended_) all.insert(all.end(), row_.begin(), row_.end());
  const long rows = width > 0 ? static_cast<long>(all.size()) / width : 0;
  long column = 0;
  // columns [column, column + count) as an (N, count) array (or (N,) for count 0)
  auto take = [&](const char* name, long count, bool vector, bool integer) {
    if (vector) {
      py::array_t<double> a(rows);
      auto v = a.mutable_unchecked<1>();
      for (long k = 0; k < rows; ++k) v(k) = all[k * width + column];
      out[name] = integer ? py::object(a.attr("astype")("int32")) : py::object(a);
      column += 1;
      return;
    }
    py::array_t<double> a({rows, count});
    auto v = a.mutable_unchecked<2>();
    for (long k = 0; k < rows; ++k)
      for (long j = 0; j < count; ++j) v(k, j) = all[k * width + column + j];
    out[name] = integer ? py::object(a.attr("astype")("int32")) : py::object(a);
    column += count;
  };
  const long n = std::max(n_, 0), m = m_, r = r_;
  if (width == 0) {  // nothing was recorded
    for (const char* name : {"t", "s_norm", "status"}) out[name] = py::array_t<double>(0);
    out["task_names"] = task_names_;
    return out;
  }
  take("t", 1, true, false);
  take("q", n, false, false);
  take("qd", n, false, false);
  take("tau", n, false, false);
  take("x", m, false, false);
  take("x_desired", m, false, false);
  take("error", m, false, false);
  take("error_norm", r, false, false);
  take("ranks", r, false, true);
  take("gate", r, false, false);
  take("s_norm", 1, true, false);
  take("status", 1, true, true);
  out["task_names"] = task_names_;
  out["task_dims"] = task_dims_;
  out["joint_names"] = joint_names_;
  return out;
}

}  // namespace hitrack::python
