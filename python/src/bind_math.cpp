// The numerical building blocks: the truncated Moore-Penrose inverse and
// Euler-angle charts.
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "hitrack/math/euler_angles.hpp"
#include "hitrack/math/truncated_pinv.hpp"

namespace hitrack::python {

void bind_math(py::module_& m) {
  m.def(
      "truncated_pinv",
      [](const Eigen::Ref<const Eigen::MatrixXd>& B, double epsilon,
         std::optional<Eigen::MatrixXd> B_dot) {
        if (B.rows() < 1 || B.cols() < 1) throw py::value_error("truncated_pinv: B is empty");
        if (!(epsilon >= 0.0)) throw py::value_error("truncated_pinv: epsilon must be >= 0");
        if (B_dot && (B_dot->rows() != B.rows() || B_dot->cols() != B.cols()))
          throw py::value_error("truncated_pinv: B_dot must have the shape of B");
        TruncatedPinv pinv(static_cast<int>(B.rows()), static_cast<int>(B.cols()));
        Eigen::MatrixXd out(B.cols(), B.rows());
        const int rank = pinv.compute(B, epsilon, out);
        py::object derivative = py::none();
        if (B_dot) {
          Eigen::MatrixXd d(B.cols(), B.rows());
          pinv.derivative(*B_dot, d);
          derivative = py::cast(std::move(d));
        }
        return py::make_tuple(std::move(out), rank, Eigen::VectorXd(pinv.singular_values()),
                              derivative);
      },
      py::arg("B"), py::arg("epsilon"), py::arg("B_dot") = py::none(),
      "B^+_eps with singular values <= epsilon dropped (as zero), and, given Bdot, its exact "
      "time derivative at the retained rank. Returns (pinv, rank, singular_values, pinv_dot "
      "or None).");

  m.def("rotation_from_euler", &rotation_from_euler, py::arg("sequence"), py::arg("angles"),
        "R(phi) for the sequence's axes (intrinsic).");
  m.def("euler_from_rotation", &euler_from_rotation, py::arg("sequence"), py::arg("rotation"),
        "The principal angles of a rotation matrix.");
  m.def("euler_singularity_distance", &euler_singularity_distance, py::arg("sequence"),
        py::arg("angles"), "Distance (rad) of the second angle from the chart's singularity.");
  m.def("wrap_angle", &wrap_angle, py::arg("angle"), "The angle in (-pi, pi].");
}

}  // namespace hitrack::python
