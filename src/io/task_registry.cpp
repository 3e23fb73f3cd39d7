#include "task_registry.hpp"

#include <array>
#include <cmath>
#include <stdexcept>
#include <utility>

#include "hitrack/tasks/bound_task.hpp"
#include "hitrack/tasks/circle_tasks.hpp"
#include "hitrack/tasks/euler_task.hpp"
#include "hitrack/tasks/gate_rules.hpp"
#include "hitrack/tasks/gated_task.hpp"
#include "hitrack/tasks/joint_task.hpp"
#include "hitrack/tasks/position_task.hpp"

namespace hitrack::detail {

namespace {

// Reports a constructor's std::invalid_argument at the task's key path.
template <typename Build>
std::unique_ptr<Task> reporting(const YamlValue& params, Build&& build) {
  try {
    return build();
  } catch (const std::invalid_argument& e) {
    params.fail(e.what());
  }
}

// `components`: world axes as names (x, y, z) or indices (0, 1, 2).
std::vector<int> read_components(const YamlValue& list) {
  list.require_sequence(-1, "a list of axes (x, y, z)");
  std::vector<int> axes;
  for (int i = 0; i < list.size(); ++i) {
    const YamlValue item = list.element(i);
    const std::string s = item.text();
    if (s == "x" || s == "0")
      axes.push_back(0);
    else if (s == "y" || s == "1")
      axes.push_back(1);
    else if (s == "z" || s == "2")
      axes.push_back(2);
    else
      item.fail("expected an axis x, y or z (or 0, 1, 2), got " + item.describe());
  }
  return axes;
}

// `frame`: a frame of the model (the message lists the known ones).
std::string read_frame(const YamlValue& params, const RobotModel& model) {
  const std::string frame = params.get("frame").text();
  if (!model.has_frame(frame)) {
    std::vector<std::string> known;
    for (int i = 0; i < model.frame_count(); ++i) known.push_back(model.frame_name(i));
    params.get("frame").fail("unknown frame '" + frame + "' (the model has " + quoted_list(known) +
                             ")");
  }
  return frame;
}

std::unique_ptr<Task> build_position(const std::string& name, const YamlValue& params,
                                     RobotModel& model, const TaskBuildContext&) {
  const std::string frame = read_frame(params, model);
  std::vector<int> components{0, 1, 2};
  if (auto c = params.find("components")) components = read_components(*c);
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();
  if (auto o = params.find("offset")) offset = o->vector(3);
  return reporting(params, [&] {
    return std::make_unique<PositionTask>(name, model, frame, components, offset);
  });
}

std::unique_ptr<Task> build_joint(const std::string& name, const YamlValue& params,
                                  RobotModel& model, const TaskBuildContext&) {
  if (auto j = params.find("joints")) {
    std::vector<int> joints = read_joint_list(*j, model);
    return reporting(params, [&] { return std::make_unique<JointTask>(name, model, joints); });
  }
  return reporting(params, [&] { return std::make_unique<JointTask>(name, model); });
}

EulerSequence read_sequence(const YamlValue& v) {
  try {
    return euler_sequence_from_string(v.text());
  } catch (const std::invalid_argument& e) {
    v.fail(e.what());
  }
}

// x = φ(R₀ᵀ R_frame), a chart of SO(3) (euler_task.hpp)
std::unique_ptr<Task> build_euler(const std::string& name, const YamlValue& params,
                                  RobotModel& model, const TaskBuildContext&) {
  const std::string frame = read_frame(params, model);
  const EulerSequence sequence = read_sequence(params.get("sequence"));
  Eigen::Matrix3d reference = Eigen::Matrix3d::Identity();
  if (auto r = params.find("reference_orientation")) reference = r->matrix(3, 3);
  double band = kDefaultEulerSingularBand;
  if (auto b = params.find("singular_band")) band = b->positive_number();
  return reporting(params, [&] {
    return std::make_unique<EulerTask>(name, model, frame, sequence, reference, band);
  });
}

// x₃ = s ((p_x − p_x0)² + (p_y − p_y0)²); `scale` s or `unit_gradient_radius` r
// (s = 1/(2r): on the circle of radius r, J is the unit radial row, far from
// the SVD threshold ε; circle_tasks.hpp)
std::unique_ptr<Task> build_circle_radius(const std::string& name, const YamlValue& params,
                                          RobotModel& model, const TaskBuildContext&) {
  const std::string frame = read_frame(params, model);
  const Eigen::Vector2d centre = params.get("centre").vector(2);
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();
  if (auto o = params.find("offset")) offset = o->vector(3);
  if (params.has("scale") && params.has("unit_gradient_radius"))
    params.fail("expected either 'scale' or 'unit_gradient_radius' (scale = 1/(2 r)), got both");
  double scale = 1.0;
  if (auto s = params.find("scale")) scale = s->positive_number();
  if (auto r = params.find("unit_gradient_radius"))
    scale = CircleRadiusTask::unit_gradient_scale(r->positive_number());
  return reporting(params, [&] {
    return std::make_unique<CircleRadiusTask>(name, model, frame, centre, scale, offset);
  });
}

std::unique_ptr<Task> build_circle_coordinates(const std::string& name, const YamlValue& params,
                                               RobotModel& model, std::vector<int> axes) {
  const std::string frame = read_frame(params, model);
  const Eigen::Vector2d centre = params.get("centre").vector(2);
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();
  if (auto o = params.find("offset")) offset = o->vector(3);
  return reporting(params, [&] {
    return std::make_unique<CircleCoordinateTask>(name, model, frame, centre, axes, offset);
  });
}

std::shared_ptr<const GateRule> read_gate_rule(const YamlValue& v, const Task& signal) {
  v.require_map("a gate rule (a map with type and its parameters)");
  const YamlValue type = v.get("type");
  const std::string kind = type.text();
  try {
    if (kind == "euler_singularity") {
      v.allow_keys({"type", "sequence", "margin"});
      EulerSequence sequence;
      if (auto s = v.find("sequence")) {
        sequence = read_sequence(*s);
      } else if (const auto* chart = dynamic_cast<const EulerTask*>(&signal)) {
        sequence = chart->sequence();  // default: the chart the gate reads
      } else {
        v.fail("expected 'sequence' (the signal task is not an euler task)");
      }
      double margin = EulerSingularityGate::kDefaultMargin;
      if (auto m = v.find("margin")) margin = m->number();
      return std::make_shared<EulerSingularityGate>(sequence, margin);
    }
    if (kind == "circle_quadrant") {
      v.allow_keys({"type", "thetas"});
      std::array<double, 4> thetas = CircleQuadrantGate::default_thetas();
      if (auto t = v.find("thetas")) {
        const Eigen::VectorXd values = t->vector(4);
        for (int k = 0; k < 4; ++k) thetas[k] = values[k];
      }
      return std::make_shared<CircleQuadrantGate>(thetas);
    }
  } catch (const std::invalid_argument& e) {
    v.fail(e.what());
  }
  type.fail("unknown gate rule '" + kind + "' (expected 'euler_singularity' or 'circle_quadrant')");
}

// β x_inner with β from a rule (gated_task.hpp). The gate reads the desired
// signal by default: the reference `signal_reference` of the signal task (the
// inner task unless `signal_task` is given), e.g. mapped from q_d. That
// reference must not be derived from this gated task itself.
std::unique_ptr<Task> build_gated(const std::string& name, const YamlValue& params,
                                  RobotModel& model, const TaskBuildContext& context) {
  std::unique_ptr<Task> inner = context.task(name + ".inner", params.get("inner"));
  std::unique_ptr<Task> signal_task;
  if (auto s = params.find("signal_task")) signal_task = context.task(name + ".signal", *s);
  const Task& signal = signal_task ? *signal_task : *inner;
  std::shared_ptr<const GateRule> rule = read_gate_rule(params.get("rule"), signal);
  GateSource source = GateSource::desired;
  if (auto s = params.find("source")) {
    try {
      source = gate_source_from_string(s->text());
    } catch (const std::invalid_argument& e) {
      s->fail(e.what());
    }
  }
  std::shared_ptr<Reference> desired;
  if (source != GateSource::current) {
    if (!params.has("signal_reference"))
      params.fail(
          "expected 'signal_reference' (a reference of the signal chart, e.g. {mapped: "
          "qd}) for gate source '" +
          std::string(to_string(source)) + "'");
    desired = context.reference(params.get("signal_reference"), signal);
  } else if (auto r = params.find("signal_reference")) {
    r->fail("a gate with source 'current' reads no reference; remove 'signal_reference'");
  }
  // the current-signal task is only handed over where the gate reads it
  if (source == GateSource::desired) signal_task.reset();
  (void)model;
  return reporting(params, [&] {
    return std::make_unique<GatedTask>(name, std::move(inner), rule, source, desired,
                                       std::move(signal_task));
  });
}

// The activation rule's parameters (BoundSettings), each optional: the keys
// and the fields they set, in one table.
constexpr std::pair<const char*, double BoundSettings::*> kBoundSettingFields[] = {
    {"stop_margin", &BoundSettings::stop_margin},
    {"braking_acceleration", &BoundSettings::braking_acceleration},
    {"release_acceleration", &BoundSettings::release_acceleration},
    {"release_velocity", &BoundSettings::release_velocity},
    {"min_braking_time", &BoundSettings::min_braking_time},
    {"max_braking_time", &BoundSettings::max_braking_time}};

BoundSettings read_bound_settings(const YamlValue& params) {
  BoundSettings s;
  for (const auto& [key, field] : kBoundSettingFields)
    if (auto v = params.find(key)) s.*field = v->number();
  return s;
}

// `lower` / `upper`: a list (.inf / -.inf: none), or, for joint limits (where
// `joints` is given), `urdf` (the default): the model's limits of those joints.
Eigen::VectorXd read_bounds(const YamlValue& params, const char* key, int rows,
                            const std::vector<int>* joints, const Eigen::VectorXd& urdf) {
  auto v = params.find(key);
  const bool from_urdf = joints && (!v || !v->is_sequence());
  if (!v && !joints)
    params.fail(std::string("expected '") + key + "' (a list of " + std::to_string(rows) +
                " numbers, .inf for none)");
  if (v && from_urdf && v->text() != "urdf")
    v->fail("expected 'urdf' or a list of " + std::to_string(rows) + " numbers");
  Eigen::VectorXd b(rows);
  if (from_urdf) {
    for (int a = 0; a < rows; ++a) b(a) = urdf((*joints)[a]);
    return b;
  }
  v->require_sequence(rows, "a list of " + std::to_string(rows) + " bounds (.inf for none)");
  for (int a = 0; a < rows; ++a) b(a) = v->element(a).number_or_infinity();
  return b;
}

std::unique_ptr<Task> build_bounds(const std::string& name, const YamlValue& params,
                                   RobotModel& model, const TaskBuildContext& context) {
  std::unique_ptr<Task> inner = context.task(name + ".inner", params.get("inner"));
  const int rows = inner->dim();
  Eigen::VectorXd lower = read_bounds(params, "lower", rows, nullptr, model.position_lower());
  Eigen::VectorXd upper = read_bounds(params, "upper", rows, nullptr, model.position_upper());
  return reporting(params, [&] {
    return std::make_unique<BoundTask>(name, std::move(inner), lower, upper,
                                       read_bound_settings(params));
  });
}

// joint_limits: bounds on q_j for the listed joints (default: every joint
// with a finite limit), at the URDF limits unless `lower`/`upper` say otherwise.
std::unique_ptr<Task> build_joint_limits(const std::string& name, const YamlValue& params,
                                         RobotModel& model, const TaskBuildContext&) {
  std::vector<int> joints;
  if (auto j = params.find("joints")) {
    joints = read_joint_list(*j, model);
  } else {
    for (int k = 0; k < model.dof(); ++k)
      if (std::isfinite(model.position_lower()(k)) || std::isfinite(model.position_upper()(k)))
        joints.push_back(k);
    if (joints.empty()) params.fail("the model has no joint with a finite position limit");
  }
  const int rows = static_cast<int>(joints.size());
  Eigen::VectorXd lower = read_bounds(params, "lower", rows, &joints, model.position_lower());
  Eigen::VectorXd upper = read_bounds(params, "upper", rows, &joints, model.position_upper());
  return reporting(params, [&] {
    return std::make_unique<BoundTask>(name, std::make_unique<JointTask>(name, model, joints),
                                       lower, upper, read_bound_settings(params));
  });
}

std::vector<std::string> with_bound_settings(std::vector<std::string> keys) {
  for (const auto& field : kBoundSettingFields) keys.push_back(field.first);
  return keys;
}

}  // namespace

std::unique_ptr<Task> build_task(const std::string& name, const YamlValue& entry, RobotModel& model,
                                 const TaskBuildContext& context,
                                 const std::vector<std::string>& other_keys) {
  entry.require_map("a task (a map with type and its parameters)");
  const YamlValue type_node = entry.get("type");
  const std::string type = type_node.text();
  const auto& types = task_types();
  auto it = types.find(type);
  if (it == types.end()) {
    std::vector<std::string> known;
    for (const auto& kv : types) known.push_back(kv.first);
    type_node.fail("unknown task type '" + type + "' (known types: " + quoted_list(known) + ")");
  }
  std::vector<std::string> allowed = other_keys;
  allowed.push_back("type");
  allowed.insert(allowed.end(), it->second.parameter_keys.begin(), it->second.parameter_keys.end());
  entry.allow_keys(allowed);
  return it->second.build(name, entry, model, context);
}

std::vector<int> read_joint_list(const YamlValue& list, const RobotModel& model) {
  list.require_sequence(-1, "a list of joint indices (0-based) or joint names");
  std::vector<int> joints;
  for (int i = 0; i < list.size(); ++i) {
    const YamlValue item = list.element(i);
    const std::string s = item.text();
    int index = -1;
    for (int j = 0; j < model.dof(); ++j)
      if (model.joint_names()[j] == s) index = j;
    if (index < 0) {
      try {
        index = item.integer();
      } catch (const std::exception&) {
        item.fail("expected a joint index 0.." + std::to_string(model.dof() - 1) +
                  " or a joint name (" + quoted_list(model.joint_names()) + "), got " +
                  item.describe());
      }
      if (index < 0 || index >= model.dof())
        item.fail("expected a joint index 0.." + std::to_string(model.dof() - 1) + ", got " +
                  item.describe());
    }
    for (int previous : joints)
      if (previous == index) item.fail("joint " + item.describe() + " is listed twice");
    joints.push_back(index);
  }
  return joints;
}

const std::vector<std::string>& common_task_keys() {
  static const std::vector<std::string> keys{"name", "type", "reference", "gains", "enabled"};
  return keys;
}

const std::map<std::string, TaskType>& task_types() {
  static const std::map<std::string, TaskType> types{
      {"position", {{"frame", "components", "offset"}, &build_position}},
      {"joint", {{"joints"}, &build_joint}},
      {"euler", {{"frame", "sequence", "reference_orientation", "singular_band"}, &build_euler}},
      {"circle_radius",
       {{"frame", "centre", "offset", "scale", "unit_gradient_radius"}, &build_circle_radius}},
      {"circle_x",
       {{"frame", "centre", "offset"},
        [](const std::string& n, const YamlValue& p, RobotModel& m, const TaskBuildContext&) {
          return build_circle_coordinates(n, p, m, {0});
        }}},
      {"circle_y",
       {{"frame", "centre", "offset"},
        [](const std::string& n, const YamlValue& p, RobotModel& m, const TaskBuildContext&) {
          return build_circle_coordinates(n, p, m, {1});
        }}},
      {"circle_xy",
       {{"frame", "centre", "offset"},
        [](const std::string& n, const YamlValue& p, RobotModel& m, const TaskBuildContext&) {
          return build_circle_coordinates(n, p, m, {0, 1});
        }}},
      {"gated", {{"inner", "rule", "source", "signal_task", "signal_reference"}, &build_gated}},
      {"bounds", {with_bound_settings({"inner", "lower", "upper"}), &build_bounds}},
      {"joint_limits", {with_bound_settings({"joints", "lower", "upper"}), &build_joint_limits}},
  };
  return types;
}

}  // namespace hitrack::detail
