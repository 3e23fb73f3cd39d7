#include "hitrack/tools/model_check.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <random>
#include <set>
#include <sstream>
#include <stdexcept>

#include <console_bridge/console.h>
#include <urdf_parser/urdf_parser.h>
#include <nlohmann/json.hpp>

#include "hitrack/common/join_names.hpp"
#include "hitrack/model/kdl_model.hpp"
#include "hitrack/model/native_model.hpp"
#include "hitrack/sim/mujoco_model.hpp"

namespace hitrack {

namespace {

std::string fmt(const char* format, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}
std::string g3(double v) { return fmt("%.3g", v); }
std::string g15(double v) { return fmt("%.15g", v); }

std::string vector_text(const Eigen::VectorXd& v) {
  std::string s = "[";
  for (int i = 0; i < v.size(); ++i) s += (i ? ", " : "") + fmt("%.6f", v(i));
  return s + "]";
}

double rel(double diff, double a, double b, double floor) { return diff / std::max({a, b, floor}); }

// The entry of A − B with the largest magnitude.
void largest_entry(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b, Eigen::Index& r,
                   Eigen::Index& c) {
  (a - b).cwiseAbs().maxCoeff(&r, &c);
}

// Links whose <inertia> has products of inertia (off-diagonal terms): MuJoCo
// 2.2.2 diagonalises those itself, to about 1e-7 relative accuracy.
std::set<std::string> links_with_full_inertia(const std::string& path) {
  std::set<std::string> out;
  class Quiet : public console_bridge::OutputHandler {
    void log(const std::string&, console_bridge::LogLevel, const char*, int) override {}
  } quiet;
  console_bridge::useOutputHandler(&quiet);
  urdf::ModelInterfaceSharedPtr model;
  try {
    model = urdf::parseURDFFile(path);
  } catch (...) {
  }
  console_bridge::restorePreviousOutputHandler();
  if (!model) return out;
  for (const auto& [name, link] : model->links_)
    if (link->inertial &&
        (link->inertial->ixy != 0 || link->inertial->ixz != 0 || link->inertial->iyz != 0))
      out.insert(name);
  return out;
}

const char* kRowNames[6] = {"vx", "vy", "vz", "wx", "wy", "wz"};

}  // namespace

bool ModelCheckReport::passed() const {
  for (const QuantityCheck& q : quantities)
    if (!q.passed || !q.native_passed) return false;
  return true;
}

const QuantityCheck& ModelCheckReport::quantity(const std::string& name) const {
  for (const QuantityCheck& q : quantities)
    if (q.name == name) return q;
  throw std::invalid_argument("ModelCheckReport: no quantity '" + name + "'");
}

ModelCheckReport check_model(const ModelCheckOptions& o) {
  if (o.samples < 1)
    throw std::invalid_argument("model-check: --samples must be at least 1, got " +
                                std::to_string(o.samples));
  if (!(o.tolerance > 0))
    throw std::invalid_argument("model-check: the tolerance must be positive");
  if (!(o.velocity_range >= 0) || !std::isfinite(o.velocity_range))
    throw std::invalid_argument("model-check: the velocity range must be finite and >= 0");

  KdlModel kdl(o.urdf_path, o.base, o.tip, o.gravity);
  MujocoModelEvaluator mj(o.urdf_path, kdl.joint_names(), o.base, o.gravity);
  if (!mj.has_body(o.tip))
    throw std::invalid_argument(o.urdf_path + ": MuJoCo's model of the URDF has no body '" + o.tip +
                                "' for the tip");
  const int n = kdl.dof();
  const int tip = kdl.find_frame(o.tip);
  kdl.request_frame(tip);
  NativeModel native(o.urdf_path, o.base, o.tip, o.gravity);
  const int native_tip = native.find_frame(o.tip);
  native.request_frame(native_tip);
  std::vector<int> chain_frames;
  for (const std::string& l : kdl.chain_links()) {
    chain_frames.push_back(kdl.find_frame(l));
    kdl.request_frame(chain_frames.back());
  }

  ModelCheckReport report;
  report.urdf = o.urdf_path;
  report.base = o.base;
  report.tip = o.tip;
  report.joints = kdl.joint_names();
  report.samples = o.samples;
  report.seed = o.seed;
  report.tolerance = o.tolerance;
  report.velocity_range = o.velocity_range;
  report.urdf_compiler_attributes = mj.urdf_compiler_attributes();

  // scales for the floors of the relative errors
  kdl.update(Eigen::VectorXd::Zero(n), Eigen::VectorXd::Zero(n));
  double length = 0;
  for (std::size_t k = 1; k < chain_frames.size(); ++k)
    length += (kdl.frame(chain_frames[k]).pose.translation() -
               kdl.frame(chain_frames[k - 1]).pose.translation())
                  .norm();
  if (!(length > 0)) length = 1.0;
  const double mass = std::max(mj.moving_mass(), 1e-6);
  const double v = o.velocity_range;
  const double floor_inertia = 1e-6 * mass * length * length;
  const double floor_torque = 1e-6 * mass * length * (o.gravity.norm() + length * v * v);
  const double floor_length = 1e-6 * length;
  const double floor_jacobian = 1e-6 * std::max(length, 1.0);

  auto make = [&](const std::string& name, const std::string& description) {
    QuantityCheck q;
    q.name = name;
    q.description = description;
    return q;
  };
  std::vector<QuantityCheck> checks = {
      make("M", "joint-space inertia M(q)"), make("bias", "C(q, qd) qd + g(q)"),
      make("gravity", "gravity torque g(q)"), make("tip_pose", "pose of '" + o.tip + "'"),
      make("tip_jacobian", "Jacobian of '" + o.tip + "'")};
  auto record = [&](QuantityCheck& c, int sample, double r, double a, const Eigen::VectorXd& q,
                    const Eigen::VectorXd& qd, const std::function<std::string()>& entry) {
    c.max_abs_error = std::max(c.max_abs_error, a);
    if (c.worst_sample < 0 || r > c.max_rel_error || std::isnan(r)) {
      c.max_rel_error = r;
      c.worst_sample = sample;
      c.worst_q = q;
      c.worst_qd = qd;
      c.worst_entry = entry();
    }
  };

  std::mt19937_64 rng(o.seed);
  Eigen::VectorXd q(n), qd(n);
  for (int sample = 0; sample < o.samples; ++sample) {
    for (int i = 0; i < n; ++i) {
      double lo = kdl.position_lower()(i), hi = kdl.position_upper()(i);
      if (!std::isfinite(lo)) lo = -M_PI;
      if (!std::isfinite(hi)) hi = M_PI;
      q(i) = std::uniform_real_distribution<double>(lo, hi)(rng);
      qd(i) = std::uniform_real_distribution<double>(-v, v)(rng);
    }
    kdl.update(q, qd);
    native.update(q, qd);
    mj.evaluate(q, qd);

    // M
    {
      const Eigen::MatrixXd& A = kdl.inertia();
      const Eigen::MatrixXd& B = mj.inertia();
      const double d = (A - B).norm();
      record(checks[0], sample, rel(d, A.norm(), B.norm(), floor_inertia), d, q, qd, [&] {
        Eigen::Index r, c;
        largest_entry(A, B, r, c);
        return "M(" + report.joints[r] + ", " + report.joints[c] + "): URDF/KDL " + g15(A(r, c)) +
               ", MuJoCo " + g15(B(r, c));
      });
    }
    // C q̇ + g and g
    const Eigen::VectorXd bias = kdl.coriolis() * qd + kdl.gravity();
    for (int k : {1, 2}) {
      const Eigen::VectorXd A = k == 1 ? bias : kdl.gravity();
      const Eigen::VectorXd B = k == 1 ? mj.bias() : mj.gravity();
      const double d = (A - B).norm();
      record(checks[k], sample, rel(d, A.norm(), B.norm(), floor_torque), d, q, qd, [&] {
        Eigen::Index r, c;
        largest_entry(A, B, r, c);
        return std::string(k == 1 ? "C qd + g" : "g") + " at " + report.joints[r] + ": URDF/KDL " +
               g15(A(r)) + " N m, MuJoCo " + g15(B(r)) + " N m";
      });
    }
    // tip pose and Jacobian
    Eigen::Isometry3d pose;
    Matrix6Xd J;
    mj.body_kinematics(o.tip, pose, J);
    const FrameKinematics& f = kdl.frame(tip);
    {
      const Eigen::Vector3d pa = f.pose.translation(), pb = pose.translation();
      const double dp = (pa - pb).norm();
      const double angle = Eigen::AngleAxisd(f.pose.linear().transpose() * pose.linear()).angle();
      const double r = std::max(rel(dp, pa.norm(), pb.norm(), floor_length), angle);
      record(checks[3], sample, r, std::max(dp, angle), q, qd, [&] {
        return "position URDF/KDL " + vector_text(pa) + " m, MuJoCo " + vector_text(pb) + " m (" +
               g3(dp) + " m apart); orientations " + g3(angle) + " rad apart";
      });
    }
    {
      const double d = (f.jacobian - J).norm();
      record(checks[4], sample, rel(d, f.jacobian.norm(), J.norm(), floor_jacobian), d, q, qd, [&] {
        Eigen::Index r, c;
        largest_entry(f.jacobian, J, r, c);
        return std::string("J(") + kRowNames[r] + ", " + report.joints[c] + "): URDF/KDL " +
               g15(f.jacobian(r, c)) + ", MuJoCo " + g15(J(r, c));
      });
    }
    // the native backend against MuJoCo, with the same measures
    {
      auto worse = [](QuantityCheck& c, double r) {
        if (!(r <= c.native_max_rel_error)) c.native_max_rel_error = r;  // NaN sticks
      };
      const Eigen::MatrixXd& A = native.inertia();
      worse(checks[0],
            rel((A - mj.inertia()).norm(), A.norm(), mj.inertia().norm(), floor_inertia));
      const Eigen::VectorXd native_bias = native.coriolis() * qd + native.gravity();
      worse(checks[1], rel((native_bias - mj.bias()).norm(), native_bias.norm(), mj.bias().norm(),
                           floor_torque));
      worse(checks[2], rel((native.gravity() - mj.gravity()).norm(), native.gravity().norm(),
                           mj.gravity().norm(), floor_torque));
      const FrameKinematics& nf = native.frame(native_tip);
      const Eigen::Vector3d pa = nf.pose.translation(), pb = pose.translation();
      const double angle = Eigen::AngleAxisd(nf.pose.linear().transpose() * pose.linear()).angle();
      worse(checks[3], std::max(rel((pa - pb).norm(), pa.norm(), pb.norm(), floor_length), angle));
      worse(checks[4], rel((nf.jacobian - J).norm(), nf.jacobian.norm(), J.norm(), floor_jacobian));
    }
  }
  for (QuantityCheck& c : checks) {
    c.passed = c.max_rel_error <= o.tolerance;  // NaN fails
    c.native_passed = c.native_max_rel_error <= o.tolerance;
  }
  report.quantities = checks;

  // ---- what disagrees
  if (!report.passed()) {
    for (const QuantityCheck& q : report.quantities)
      if (q.passed && !q.native_passed)
        report.explanations.push_back(
            "the native backend differs from MuJoCo on " + q.description +
            " (largest relative error " + g3(q.native_max_rel_error) +
            ") while URDF/KDL agrees with MuJoCo: a defect of NativeModel, not of the URDF");
    kdl.update(Eigen::VectorXd::Zero(n), Eigen::VectorXd::Zero(n));
    mj.evaluate(Eigen::VectorXd::Zero(n), Eigen::VectorXd::Zero(n));
    const std::set<std::string> full = links_with_full_inertia(o.urdf_path);
    bool small_full_only = true;
    for (const LinkInertia& a : kdl.link_inertias()) {
      if (!mj.has_body(a.link)) {
        report.explanations.push_back("link '" + a.link +
                                      "' has no body in MuJoCo's model of the URDF");
        continue;
      }
      const LinkInertia b = mj.body_inertia(a.link);
      InertiaDifference d;
      d.link = a.link;
      d.mass_urdf = a.mass;
      d.mass_mujoco = b.mass;
      d.com_difference = (a.com - b.com).norm();
      d.inertia_rel_difference =
          (a.inertia_com - b.inertia_com).norm() / std::max(a.inertia_com.norm(), 1e-300);
      const double mass_rel = std::abs(a.mass - b.mass) / std::max(a.mass, 1e-300);
      const double com_rel = d.com_difference / std::max(length, 1e-300);
      if (std::max({mass_rel, com_rel, d.inertia_rel_difference}) <= o.tolerance) continue;
      report.inertia_differences.push_back(d);
      std::string s = "link '" + a.link + "': MuJoCo's rigid-body inertia differs from the URDF's:";
      if (mass_rel > o.tolerance)
        s += " mass " + g15(a.mass) + " kg in the URDF, " + g15(b.mass) + " kg in MuJoCo;";
      if (com_rel > o.tolerance)
        s += " centre of mass " + vector_text(a.com) + " m vs " + vector_text(b.com) + " m;";
      if (d.inertia_rel_difference > o.tolerance)
        s += " inertia about the centre of mass differs by " + g3(d.inertia_rel_difference) +
             " (relative)";
      if (s.back() == ';') s.pop_back();
      const bool small_full = mass_rel <= o.tolerance && com_rel <= o.tolerance &&
                              d.inertia_rel_difference < 1e-5 && full.count(a.link);
      if (small_full)
        s += ". Its <inertia> has products of inertia (ixy, ixz, iyz), which MuJoCo 2.2.2 "
             "diagonalises itself to only about 1e-7 relative accuracy: write the inertia in its "
             "principal axes (<inertial><origin rpy=...> and a diagonal <inertia>)";
      else
        small_full_only = false;
      report.explanations.push_back(s);
    }
    if (!report.inertia_differences.empty() && !report.urdf_compiler_attributes.empty() &&
        !small_full_only)
      report.explanations.push_back(
          "the URDF's own <mujoco><compiler> sets " + join_names(report.urdf_compiler_attributes) +
          "; MuJoCo applies these, and some (balanceinertia, inertiafromgeom, settotalmass, "
          "boundmass, boundinertia) change masses and inertias");
    const QuantityCheck& M = report.quantity("M");
    const QuantityCheck& bias_q = report.quantity("bias");
    const QuantityCheck& g = report.quantity("gravity");
    const QuantityCheck& pose_q = report.quantity("tip_pose");
    const QuantityCheck& jac = report.quantity("tip_jacobian");
    if (!pose_q.passed || !jac.passed)
      report.explanations.push_back(
          "the kinematics differ (tip " + std::string(!pose_q.passed ? "pose" : "Jacobian") +
          "): the two readings place the joints differently; check the joints' <origin xyz rpy> "
          "and <axis>, e.g. " +
          (!pose_q.passed ? pose_q.worst_entry : jac.worst_entry));
    else if (report.inertia_differences.empty()) {
      if (!M.passed)
        report.explanations.push_back(
            "M differs although the kinematics and every link's mass and inertia agree; "
            "largest difference at the worst state: " +
            M.worst_entry);
      if (M.passed && !g.passed)
        report.explanations.push_back(
            "g differs while M agrees: the gravity vectors disagree (is the base tilted?); " +
            g.worst_entry);
      if (M.passed && g.passed && !bias_q.passed)
        report.explanations.push_back("the velocity terms C qd differ while M and g agree; " +
                                      bias_q.worst_entry);
    }
    if (report.explanations.empty())
      report.explanations.push_back("largest difference at the worst state: " + M.worst_entry);
  }
  return report;
}

std::string format_text(const ModelCheckReport& r) {
  std::ostringstream s;
  s << "model-check " << r.urdf << ": chain '" << r.base << "' -> '" << r.tip << "', "
    << r.joints.size() << " joints (" << join_names(r.joints) << ")\n";
  s << "URDF/KDL model vs MuJoCo's reading of the same URDF, on " << r.samples
    << " random states inside the joint limits (seed " << r.seed << ", |qd| <= " << r.velocity_range
    << ")\n";
  s << "relative error = |KDL - MuJoCo| / max(|KDL|, |MuJoCo|, 1e-6 x robot scale)\n\n";
  char line[200];
  std::snprintf(line, sizeof line, "  %-26s %15s %15s %8s  %-4s %15s  %s\n", "quantity",
                "max rel. error", "max abs. error", "worst", "", "native rel. err", "");
  s << line;
  for (const QuantityCheck& q : r.quantities) {
    std::snprintf(line, sizeof line, "  %-26s %15.3e %15.3e %8d  %-4s %15.3e  %s\n",
                  q.description.c_str(), q.max_rel_error, q.max_abs_error, q.worst_sample,
                  q.passed ? "ok" : "FAIL", q.native_max_rel_error,
                  q.native_passed ? "ok" : "FAIL");
    s << line;
  }
  s << "(native rel. err: the native spatial-algebra backend against MuJoCo, same measure)\n";
  s << "\nworst states:\n";
  for (const QuantityCheck& q : r.quantities) {
    s << "  " << q.description << ": sample " << q.worst_sample
      << ", q = " << vector_text(q.worst_q) << ", qd = " << vector_text(q.worst_qd) << "\n    "
      << q.worst_entry << "\n";
  }
  s << "\n";
  if (r.passed()) {
    s << "PASS: every relative error <= " << g3(r.tolerance) << "\n";
  } else {
    std::vector<std::string> failed;
    for (const QuantityCheck& q : r.quantities) {
      if (!q.passed) failed.push_back(q.description);
      if (q.passed && !q.native_passed) failed.push_back(q.description + " (native backend)");
    }
    s << "FAIL: " << join_names(failed, "; ") << " above the tolerance " << g3(r.tolerance) << "\n";
    s << "what disagrees:\n";
    for (const std::string& e : r.explanations) s << "  - " << e << "\n";
  }
  return s.str();
}

std::string format_json(const ModelCheckReport& r) {
  using nlohmann::json;
  auto vec = [](const Eigen::VectorXd& v) {
    return json(std::vector<double>(v.data(), v.data() + v.size()));
  };
  json quantities = json::object();
  for (const QuantityCheck& q : r.quantities)
    quantities[q.name] = {{"description", q.description},
                          {"max_rel_error", q.max_rel_error},
                          {"max_abs_error", q.max_abs_error},
                          {"passed", q.passed},
                          {"native_max_rel_error", q.native_max_rel_error},
                          {"native_passed", q.native_passed},
                          {"worst_sample", q.worst_sample},
                          {"worst_state", {{"q", vec(q.worst_q)}, {"qd", vec(q.worst_qd)}}},
                          {"worst_entry", q.worst_entry}};
  json inertia = json::array();
  for (const InertiaDifference& d : r.inertia_differences)
    inertia.push_back({{"link", d.link},
                       {"mass_urdf", d.mass_urdf},
                       {"mass_mujoco", d.mass_mujoco},
                       {"com_difference", d.com_difference},
                       {"inertia_rel_difference", d.inertia_rel_difference}});
  const json doc = {{"urdf", r.urdf},
                    {"base", r.base},
                    {"tip", r.tip},
                    {"joints", r.joints},
                    {"samples", r.samples},
                    {"seed", r.seed},
                    {"tolerance", r.tolerance},
                    {"velocity_range", r.velocity_range},
                    {"passed", r.passed()},
                    {"quantities", quantities},
                    {"inertia_differences", inertia},
                    {"urdf_compiler_attributes", r.urdf_compiler_attributes},
                    {"explanations", r.explanations}};
  return doc.dump(2) + "\n";
}

}  // namespace hitrack
