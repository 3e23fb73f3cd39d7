#include "hitrack/io/scenario.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <set>

#include <Eigen/Cholesky>

#include "hitrack/common/enum_names.hpp"
#include "hitrack/common/text_file.hpp"
#include "hitrack/model/kdl_model.hpp"
#include "hitrack/model/native_model.hpp"
#include "hitrack/reference/mapped_joint_trajectory.hpp"
#include "hitrack/reference/reference.hpp"
#include "hitrack/reference/task_mapped_reference.hpp"
#include "hitrack/sim/model_plant.hpp"
#include "hitrack/sim/mujoco_plant.hpp"
#include "hitrack/tasks/bound_task.hpp"
#include "hitrack/tasks/gated_task.hpp"
#include "hitrack/tasks/joint_task.hpp"
#include "task_registry.hpp"
#include "yaml_value.hpp"

namespace hitrack {

namespace fs = std::filesystem;
using detail::quoted_list;
using detail::YamlValue;

ScenarioError::ScenarioError(std::string file, std::string key_path, std::string message)
    : std::runtime_error(file + ": " + (key_path.empty() ? std::string() : key_path + ": ") +
                         message),
      file_(std::move(file)),
      key_path_(std::move(key_path)),
      message_(std::move(message)) {}

namespace {
constexpr EnumName<PlantKind> kPlantNames[] = {{PlantKind::Model, "model"},
                                               {PlantKind::Mujoco, "mujoco"}};
// the plant layer names its integrators (to_string(Integrator))
const EnumName<Integrator> kIntegratorNames[] = {{Integrator::Euler, to_string(Integrator::Euler)},
                                                 {Integrator::RK4, to_string(Integrator::RK4)}};

// The value a YAML text names in `names`, or fail("expected 'a' or 'b', got ...").
template <class E, std::size_t N>
E parse_enum(const YamlValue& v, const EnumName<E> (&names)[N]) {
  if (auto value = enum_from_name(v.text(), names)) return *value;
  v.fail("expected " + enum_name_list(names) + ", got " + v.describe());
}
}  // namespace

const char* to_string(PlantKind plant) { return enum_name(plant, kPlantNames); }

int Scenario::task_dimension() const {
  int m = 0;
  for (const StackEntry& e : stack) m += e.task->dim();
  return m;
}

const std::vector<std::string>& controller_names() { return controller_kinds(); }

namespace {

// ------------------------------------------------------------------ robot

PlanarLink read_planar_link(const YamlValue& v) {
  v.require_map("a link (a map with length, mass, com, inertia)");
  v.allow_keys({"length", "mass", "com", "inertia"});
  PlanarLink link;
  link.length = v.get("length").positive_number();
  link.mass = v.get("mass").positive_number();
  // the centre of mass: a distance along the link, or (along, across)
  const YamlValue com = v.get("com");
  if (com.is_sequence()) {
    const Eigen::VectorXd c = com.vector(2);
    link.com_x = c[0];
    link.com_y = c[1];
  } else {
    link.com_x = com.number();
    link.com_y = 0.0;
  }
  const YamlValue inertia = v.get("inertia");
  link.inertia_zz = inertia.number();
  if (link.inertia_zz < 0) inertia.fail("expected an inertia >= 0, got " + inertia.describe());
  return link;
}

void read_robot(const YamlValue& v, const fs::path& base_directory, Scenario& s) {
  v.require_map("a robot (a map with 'planar' or 'urdf')");
  const std::string kind = v.one_of({"planar", "urdf"});
  if (kind == "planar") {
    v.allow_keys({"planar"});
    const YamlValue p = v.get("planar");
    p.require_map("a planar arm (a map with links and gravity)");
    p.allow_keys({"links", "gravity"});
    const YamlValue links = p.get("links");
    links.require_sequence(-1, "a list of links");
    if (links.size() < 1) links.fail("expected at least one link, got an empty list");
    PlanarArmParameters parameters;
    for (int i = 0; i < links.size(); ++i)
      parameters.links.push_back(read_planar_link(links.element(i)));
    if (auto g = p.find("gravity")) {
      parameters.gravity = g->number();
      if (parameters.gravity < 0)
        g->fail("expected the gravity magnitude (>= 0, acting along -y), got " + g->describe());
    }
    try {
      s.model = std::make_shared<PlanarArm>(parameters);
    } catch (const std::invalid_argument& e) {
      p.fail(e.what());
    }
    s.robot.kind = RobotDescription::Kind::Planar;
    s.robot.planar = parameters;
    return;
  }
  v.allow_keys({"urdf", "base", "tip", "gravity", "backend"});
  const YamlValue urdf = v.get("urdf");
  fs::path path = urdf.text();
  if (path.is_relative()) path = base_directory / path;
  std::error_code ec;
  if (!fs::is_regular_file(path, ec))
    urdf.fail("expected a URDF file, but '" + path.string() + "' " +
              (fs::exists(path, ec) ? "is not a regular file" : "does not exist"));
  s.robot.kind = RobotDescription::Kind::Urdf;
  s.robot.urdf_path = fs::weakly_canonical(path, ec).string();
  s.robot.base = v.get("base").text();
  s.robot.tip = v.get("tip").text();
  if (auto g = v.find("gravity")) s.robot.gravity = g->vector(3);
  // the native spatial-algebra backend is the default (same results as KDL to
  // ~1e-14 and cheaper: docs/performance.md); KDL stays available as the reference
  if (auto b = v.find("backend")) {
    s.robot.backend = b->text();
    if (s.robot.backend != "native" && s.robot.backend != "kdl")
      b->fail("expected 'native' or 'kdl', got '" + s.robot.backend + "'");
  }
  try {
    if (s.robot.backend == "kdl")
      s.model =
          std::make_shared<KdlModel>(s.robot.urdf_path, s.robot.base, s.robot.tip, s.robot.gravity);
    else
      s.model = std::make_shared<NativeModel>(s.robot.urdf_path, s.robot.base, s.robot.tip,
                                              s.robot.gravity);
  } catch (const std::exception& e) {
    // the model's message names the file and what is wrong in it
    v.fail(e.what());
  }
}

// ------------------------------------------------------------------ trajectories

std::shared_ptr<WaypointTrajectory> read_waypoints(const YamlValue& v, int dim,
                                                   const std::string& dim_meaning) {
  v.require_map("a trajectory (a map with times and waypoints)");
  v.allow_keys({"times", "waypoints"});
  const YamlValue times_node = v.get("times");
  const YamlValue points_node = v.get("waypoints");
  const Eigen::VectorXd t = times_node.vector();
  points_node.require_sequence(static_cast<int>(t.size()), "a list of waypoints (one per time)");
  for (int k = 1; k < t.size(); ++k)
    if (!(t[k] > t[k - 1]))
      times_node.element(k).fail("expected times that strictly increase, got " +
                                 std::to_string(t[k]) + " after " + std::to_string(t[k - 1]));
  std::vector<double> times(t.data(), t.data() + t.size());
  std::vector<Eigen::VectorXd> points;
  for (int k = 0; k < points_node.size(); ++k) {
    const YamlValue p = points_node.element(k);
    if (!p.is_sequence() || p.size() != dim)
      p.fail("expected a list of " + std::to_string(dim) + " numbers (" + dim_meaning + "), got " +
             p.describe());
    points.push_back(p.vector(dim));
  }
  try {
    return std::make_shared<WaypointTrajectory>(std::move(times), std::move(points));
  } catch (const std::invalid_argument& e) {
    v.fail(e.what());
  }
}

std::shared_ptr<Reference> find_trajectory(const YamlValue& name_node, const Scenario& s) {
  const std::string name = name_node.text();
  auto it = s.joint_trajectories.find(name);
  if (it == s.joint_trajectories.end()) {
    std::vector<std::string> known;
    for (const auto& kv : s.joint_trajectories) known.push_back(kv.first);
    name_node.fail("unknown trajectory '" + name + "' (declared under 'trajectories': " +
                   (known.empty() ? std::string("none") : quoted_list(known)) + ")");
  }
  return it->second;
}

// ------------------------------------------------------------------ frame trajectories

Eigen::Matrix3d read_rotation(const YamlValue& v) {
  const Eigen::Matrix3d r = v.matrix(3, 3);
  if ((r.transpose() * r - Eigen::Matrix3d::Identity()).norm() > 1e-6 ||
      std::abs(r.determinant() - 1.0) > 1e-6)
    v.fail("expected a rotation matrix (orthonormal within 1e-6, determinant +1)");
  // re-orthonormalise the rounding of the file's digits
  Eigen::Quaterniond quaternion(r);
  return quaternion.normalized().toRotationMatrix();
}

// orientation: {start: 3x3, rotations: [{axis, angle, start, end}, ...]}
// position: {point: [x, y, z]} or {circle: {centre, radius, start_angle, start,
// angular_speed, ramp}}
std::shared_ptr<FrameTrajectory> read_frame_trajectory(const YamlValue& v) {
  v.require_map("a frame trajectory (a map with orientation and position)");
  v.allow_keys({"orientation", "position"});
  Eigen::Matrix3d start = Eigen::Matrix3d::Identity();
  std::vector<AxisRotation> rotations;
  if (auto o = v.find("orientation")) {
    o->require_map("an orientation path (a map with start and rotations)");
    o->allow_keys({"start", "rotations"});
    if (auto st = o->find("start")) start = read_rotation(*st);
    if (auto rs = o->find("rotations")) {
      rs->require_sequence(-1, "a list of rotations {axis, angle, start, end}");
      for (int k = 0; k < rs->size(); ++k) {
        const YamlValue r = rs->element(k);
        r.require_map("a rotation (a map with axis, angle, start, end)");
        r.allow_keys({"axis", "angle", "start", "end"});
        AxisRotation rotation;
        rotation.axis = r.get("axis").vector(3);
        if (!(rotation.axis.norm() > 1e-12))
          r.get("axis").fail("expected a nonzero axis, got [0, 0, 0]");
        rotation.angle = r.get("angle").number();
        rotation.start = r.get("start").number();
        rotation.end = r.get("end").number();
        if (!(rotation.end > rotation.start))
          r.get("end").fail("expected an end time after the start (" +
                            std::to_string(rotation.start) + " s), got " + r.get("end").describe());
        rotations.push_back(rotation);
      }
    }
  }
  const YamlValue p = v.get("position");
  p.require_map("a position path (a map with point or circle)");
  const std::string kind = p.one_of({"point", "circle"});
  p.allow_keys({kind});
  try {
    if (kind == "point")
      return std::make_shared<FrameTrajectory>(start, rotations, p.get("point").vector(3));
    const YamlValue c = p.get("circle");
    c.require_map("a circle (a map with centre, radius, start_angle, start, angular_speed, ramp)");
    c.allow_keys({"centre", "radius", "start_angle", "start", "angular_speed", "ramp"});
    CirclePath circle;
    circle.centre = c.get("centre").vector(3);
    circle.radius = c.get("radius").positive_number();
    if (auto a = c.find("start_angle")) circle.start_angle = a->number();
    if (auto t = c.find("start")) circle.start = t->number();
    circle.angular_speed = c.get("angular_speed").number();
    if (auto r = c.find("ramp")) {
      circle.ramp = r->number();
      if (circle.ramp < 0) r->fail("expected a ramp duration >= 0 s, got " + r->describe());
    }
    return std::make_shared<FrameTrajectory>(start, rotations, circle);
  } catch (const std::invalid_argument& e) {
    v.fail(e.what());
  }
}

std::shared_ptr<FrameTrajectory> find_frame_trajectory(const YamlValue& name_node,
                                                       const Scenario& s) {
  const std::string name = name_node.text();
  auto it = s.frame_trajectories.find(name);
  if (it == s.frame_trajectories.end()) {
    std::vector<std::string> known;
    for (const auto& kv : s.frame_trajectories) known.push_back(kv.first);
    name_node.fail("unknown frame trajectory '" + name +
                   "' (declared under 'frame_trajectories': " +
                   (known.empty() ? std::string("none") : quoted_list(known)) + ")");
  }
  return it->second;
}

// trajectories.NAME.ik: q_d by hierarchical inverse kinematics along a frame
// trajectory (ik_joint_trajectory.hpp), so that references mapped from it are
// compatible with the Cartesian motion and with each other (footnote 3)
void read_ik_trajectory(const std::string& name, const YamlValue& v, Scenario& s) {
  const int n = s.model->dof();
  v.require_map("an IK trajectory (a map with path, frame, seed, duration, ...)");
  v.allow_keys({"path", "frame", "seed", "posture", "start", "duration", "dt", "sample_interval",
                "gain", "posture_gain", "svd_threshold", "weighting"});
  std::shared_ptr<FrameTrajectory> path = find_frame_trajectory(v.get("path"), s);
  const YamlValue frame = v.get("frame");
  if (!s.model->has_frame(frame.text())) frame.fail("unknown frame '" + frame.text() + "'");
  auto joint_vector = [n](const YamlValue& x) {
    if (!x.is_sequence() || x.size() != n)
      x.fail("expected a list of " + std::to_string(n) + " numbers (one per joint), got " +
             x.describe());
    return x.vector(n);
  };
  const Eigen::VectorXd seed = joint_vector(v.get("seed"));
  const Eigen::VectorXd posture = v.has("posture") ? joint_vector(v.get("posture")) : seed;
  IkTrajectorySettings settings;
  if (auto t = v.find("start")) settings.start_time = t->number();
  settings.duration = v.get("duration").positive_number();
  if (auto x = v.find("dt")) settings.dt = x->positive_number();
  if (auto x = v.find("sample_interval")) settings.sample_interval = x->positive_number();
  if (auto x = v.find("gain")) settings.gain = x->positive_number();
  if (auto x = v.find("posture_gain")) {
    settings.posture_gain = x->number();
    if (settings.posture_gain < 0) x->fail("expected a gain >= 0, got " + x->describe());
  }
  if (auto x = v.find("svd_threshold")) settings.svd_threshold = x->positive_number();
  if (auto w = v.find("weighting")) {
    if (w->text() == "identity")
      settings.inertia_weighted = false;
    else if (w->text() == "inertia")
      settings.inertia_weighted = true;
    else
      w->fail("expected 'identity' (metric E) or 'inertia' (metric M), got " + w->describe());
  }
  IkTrajectoryResult result;
  try {
    result = generate_ik_trajectory(*s.model, frame.text(), *path, seed, posture, settings);
  } catch (const std::invalid_argument& e) {
    v.fail(e.what());
  }
  // a q_d that misses the path would make every mapped reference miss it too
  if (result.initial_position_error > 1e-6 || result.initial_orientation_error > 1e-6)
    v.get("seed").fail("the static IK from this seed does not reach the path at t = " +
                       std::to_string(settings.start_time) + " s (position error " +
                       std::to_string(result.initial_position_error) + " m, orientation error " +
                       std::to_string(result.initial_orientation_error) +
                       " rad); choose a seed closer to the start pose");
  s.joint_trajectories[name] = result.trajectory;
  s.joint_trajectory_start[name] = settings.start_time;
  s.ik_trajectories[name] = result;
}

// ------------------------------------------------------------------ references

// One evaluation of each joint trajectory per time step for all the references
// mapped from it on one model (mapped_joint_trajectory.hpp), by (trajectory, model).
using SharedJointTrajectories = std::map<std::pair<const Reference*, const RobotModel*>,
                                         std::shared_ptr<MappedJointTrajectory>>;

// Both nodes are {mapped: <name of a trajectory>} with the same name.
bool same_mapped_source(const YamlValue& a, const YamlValue& b) {
  auto source = [](const YamlValue& v) -> std::optional<std::string> {
    if (!v.is_map()) return std::nullopt;  // read_reference allows no other key
    const auto m = v.find("mapped");
    if (!m || !m->is_scalar()) return std::nullopt;
    return m->text();
  };
  const auto sa = source(a), sb = source(b);
  return sa && sb && *sa == *sb;
}

std::shared_ptr<Reference> read_reference(const YamlValue& v, const Task& task, const Scenario& s,
                                          SharedJointTrajectories& shared,
                                          std::string& description) {
  v.require_map("a reference (a map with constant, times/waypoints, mapped or trajectory)");
  const std::string kind = v.one_of({"constant", "waypoints", "mapped", "trajectory"});
  const int m = task.dim();
  const int n = s.model->dof();
  if (kind == "constant") {
    v.allow_keys({"constant"});
    description = "constant";
    return std::make_shared<ConstantReference>(v.get("constant").vector(m));
  }
  if (kind == "waypoints") {
    description = "waypoints";
    return read_waypoints(v, m, "the task dimension of '" + task.name() + "'");
  }
  if (kind == "mapped") {
    // x_d = f(q_d) through this task's own map: compatible with every other
    // reference mapped from the same q_d (Section III-B, footnote 3)
    v.allow_keys({"mapped"});
    const YamlValue source = v.get("mapped");
    std::shared_ptr<Reference> joint_reference;
    if (source.is_map()) {
      joint_reference = read_waypoints(source, n, "one per joint");
      description = "mapped from an inline joint trajectory";
    } else {
      joint_reference = find_trajectory(source, s);
      description = "mapped from trajectory '" + source.text() + "'";
    }
    try {
      std::shared_ptr<MappedJointTrajectory>& evaluation =
          shared[{joint_reference.get(), s.model.get()}];
      if (!evaluation)
        evaluation = std::make_shared<MappedJointTrajectory>(*s.model, joint_reference);
      return std::make_shared<TaskMappedReference>(evaluation, *s.model, task);
    } catch (const std::invalid_argument& e) {
      v.fail(e.what());
    }
  }
  v.allow_keys({"trajectory"});
  const YamlValue source = v.get("trajectory");
  std::shared_ptr<Reference> trajectory = find_trajectory(source, s);
  if (trajectory->dim() != m)
    source.fail("trajectory '" + source.text() + "' has dimension " +
                std::to_string(trajectory->dim()) + " but task '" + task.name() +
                "' has dimension " + std::to_string(m) +
                " (use 'mapped' to map a joint trajectory through the task)");
  description = "trajectory '" + source.text() + "'";
  return trajectory;
}

// ------------------------------------------------------------------ gains

// A gain given as a scalar (·E), a list (diagonal) or a list of lists (full);
// it must be symmetric positive definite.
Eigen::MatrixXd read_gain_matrix(const YamlValue& v, int m) {
  Eigen::MatrixXd g;
  if (v.is_scalar()) {
    g = v.positive_number() * Eigen::MatrixXd::Identity(m, m);
  } else if (v.is_sequence() && v.size() > 0 && v.element(0).is_sequence()) {
    g = v.matrix(m, m);
  } else if (v.is_sequence()) {
    if (v.size() != m)
      v.fail("expected a number, a list of " + std::to_string(m) + " diagonal entries or a " +
             std::to_string(m) + "x" + std::to_string(m) + " matrix, got " + v.describe());
    g = v.vector(m).asDiagonal();
  } else {
    v.fail("expected a number, a list of " + std::to_string(m) + " diagonal entries or a " +
           std::to_string(m) + "x" + std::to_string(m) + " matrix, got " + v.describe());
  }
  const double asym = (g - g.transpose()).cwiseAbs().maxCoeff();
  if (asym > 1e-12 * std::max(1.0, g.cwiseAbs().maxCoeff()))
    v.fail("expected a symmetric matrix, got one with |G - G^T| = " + std::to_string(asym));
  Eigen::LLT<Eigen::MatrixXd> llt(g);
  if (llt.info() != Eigen::Success) v.fail("expected a positive definite matrix");
  return g;
}

TaskGains read_gains(const std::optional<YamlValue>& v, int m) {
  TaskGains gains = TaskGains::defaults(m);
  if (!v) return gains;
  v->require_map(
      "gains (a map with stiffness, damping or damping_factor, and max_feedback_velocity)");
  v->allow_keys({"stiffness", "damping", "damping_factor", "max_feedback_velocity"});
  if (auto k = v->find("stiffness")) gains.stiffness = read_gain_matrix(*k, m);
  if (v->has("damping") && v->has("damping_factor"))
    v->fail(
        "expected either 'damping' (a matrix D') or 'damping_factor' (D' = factor * Lambda), "
        "got both");
  if (auto d = v->find("damping")) gains.damping = read_gain_matrix(*d, m);
  if (auto f = v->find("damping_factor")) {
    gains.damping = Eigen::MatrixXd();
    gains.damping_factor = f->positive_number();
  }
  if (auto b = v->find("max_feedback_velocity")) {
    gains.max_feedback_velocity = b->number_or_infinity();
    if (!(gains.max_feedback_velocity > 0))
      b->fail("expected a bound > 0 (or .inf for none), got " + b->describe());
  }
  return gains;
}

// ------------------------------------------------------------------ stack

void read_stack(const YamlValue& v, Scenario& s) {
  v.require_sequence(-1, "a list of tasks (highest priority first)");
  if (v.size() < 1) v.fail("expected at least one task, got an empty list");
  std::set<std::string> names;
  // nested entries (a gated task's inner and signal tasks) and the references
  // their gates read
  detail::TaskBuildContext context;
  context.task = [&s, &context](const std::string& name, const YamlValue& entry) {
    return detail::build_task(name, entry, *s.model, context, {});
  };
  // every reference mapped from one joint trajectory, the gates' included,
  // shares one evaluation of it
  SharedJointTrajectories shared;
  context.reference = [&s, &shared](const YamlValue& node, const Task& task) {
    std::string ignored;
    return read_reference(node, task, s, shared, ignored);
  };
  for (int i = 0; i < v.size(); ++i) {
    const YamlValue entry = v.element(i);
    entry.require_map("a task (a map with type, reference and its parameters)");
    std::string name = "task" + std::to_string(i + 1);
    if (auto n = entry.find("name")) {
      name = n->text();
      if (name.empty()) n->fail("expected a non-empty task name");
    }
    if (!names.insert(name).second)
      entry.fail("task name '" + name + "' is used by an earlier task");
    std::vector<std::string> common = detail::common_task_keys();
    common.erase(std::remove(common.begin(), common.end(), "type"), common.end());

    StackEntry level;
    level.task = std::shared_ptr<Task>(detail::build_task(name, entry, *s.model, context, common));
    // a gated chart's reference is that of its inner (ungated) chart: the log
    // shows x_d = φ_d also while the gate is off (gated_task.hpp)
    const Task* reference_task = level.task.get();
    if (const auto* gated = dynamic_cast<const GatedTask*>(level.task.get()))
      reference_task = &gated->inner();
    std::string description;
    if (dynamic_cast<const BoundTask*>(level.task.get())) {
      // its reference is its own braking profile (bound_task.hpp)
      if (auto r = entry.find("reference"))
        r->fail("a bound task (type '" + level.task->type() +
                "') carries its own reference; remove 'reference'");
      description = "own (bound rows held at the stop point while active)";
    } else {
      level.reference =
          read_reference(entry.get("reference"), *reference_task, s, shared, description);
    }
    // A gate reading its own inner chart mapped from the same trajectory as the
    // task's reference evaluates the same function of t: one object serves both
    // (a TaskMappedReference repeats its result at the same t).
    if (const auto* gated = dynamic_cast<const GatedTask*>(level.task.get());
        gated && gated->desired_signal_reference() && !entry.has("signal_task") &&
        same_mapped_source(entry.get("reference"), entry.get("signal_reference")))
      level.reference = gated->desired_signal_reference();
    level.gains = read_gains(entry.find("gains"), level.task->dim());
    s.stack_enabled.push_back(entry.has("enabled") ? entry.get("enabled").boolean() : true);
    s.stack.push_back(std::move(level));
    s.reference_descriptions.push_back(description);
  }
}

// metrics: {frame, path, posture_task}: the chart-free errors of Fig. 7
void read_metrics(const YamlValue& v, Scenario& s) {
  v.require_map("metrics (a map with frame, path and posture_task)");
  v.allow_keys({"frame", "path", "posture_task"});
  MetricsSpec& m = s.metrics;
  const YamlValue frame = v.get("frame");
  m.frame = frame.text();
  if (!s.model->has_frame(m.frame)) frame.fail("unknown frame '" + m.frame + "'");
  m.frame_index = s.model->find_frame(m.frame);
  s.model->request_frame(m.frame_index);
  m.path_name = v.get("path").text();
  m.path = find_frame_trajectory(v.get("path"), s);
  if (auto p = v.find("posture_task")) {
    const std::string name = p->text();
    for (int i = 0; i < static_cast<int>(s.stack.size()); ++i)
      if (s.stack[i].task->name() == name) m.posture_task = i;
    if (m.posture_task < 0) p->fail("no task named '" + name + "' in the stack");
    const Task& task = *s.stack[m.posture_task].task;
    if (!dynamic_cast<const JointTask*>(&task) || task.dim() != s.model->dof())
      p->fail("expected a joint task over all " + std::to_string(s.model->dof()) + " joints, '" +
              name + "' is a " + task.type() + " task of dimension " + std::to_string(task.dim()));
  }
  m.enabled = true;
}

// ------------------------------------------------------------------ controller

void read_controller(const YamlValue& v, Scenario& s) {
  // `controller: hierarchical` is short for `controller: {name: hierarchical}`
  auto read_name = [&s](const YamlValue& n) {
    const std::string name = n.text();
    bool known = false;
    for (const std::string& c : controller_names()) known = known || c == name;
    if (!known)
      n.fail("unknown controller '" + name + "' (expected " + quoted_list(controller_names()) +
             ")");
    s.controller = name;
  };
  if (v.is_scalar()) {
    read_name(v);
    return;
  }
  v.require_map("a controller name or a map with name, law, svd_threshold");
  v.allow_keys({"name", "law", "svd_threshold", "singular_tolerance", "torque_limits",
                "enable_blend_time", "damping", "weights", "regularization"});
  if (auto n = v.find("name")) read_name(*n);
  if (auto l = v.find("law")) {
    const std::string law = l->text();
    if (law == "decoupled")
      s.controller_settings.law = ControlLaw::Decoupled;
    else if (law == "feedforward")
      s.controller_settings.law = ControlLaw::Feedforward;
    else
      l->fail("expected 'decoupled' (law (20)) or 'feedforward' (law (22)), got " + l->describe());
  }
  if (auto e = v.find("svd_threshold")) {
    s.controller_settings.svd_threshold = e->number();
    if (s.controller_settings.svd_threshold < 0)
      e->fail("expected a threshold >= 0, got " + e->describe());
  }
  if (auto t = v.find("singular_tolerance"))
    s.controller_settings.singular_tolerance = t->positive_number();
  if (auto b = v.find("enable_blend_time"))
    s.controller_settings.enable_blend_time = b->positive_number();
  // the baselines' parameters (make_controller() checks the weights' count
  // against the stack)
  if (auto d = v.find("damping")) s.controller_settings.damping = d->positive_number();
  if (auto w = v.find("weights")) {
    w->require_sequence(-1, "a list of task weights (one per stack level, each > 0)");
    s.controller_settings.task_weights.clear();
    for (int i = 0; i < w->size(); ++i)
      s.controller_settings.task_weights.push_back(w->element(i).positive_number());
  }
  if (auto r = v.find("regularization")) {
    s.controller_settings.regularization = r->number();
    if (!(s.controller_settings.regularization >= 0))
      r->fail("expected a regularization >= 0, got " + r->describe());
  }
  // torque_limits: {mode: off | clip | scale, limits: urdf | [τ_max per joint]}
  if (auto tl = v.find("torque_limits")) {
    tl->require_map("torque limits (a map with mode and limits)");
    tl->allow_keys({"mode", "limits"});
    const YamlValue mode = tl->get("mode");
    try {
      s.controller_settings.torque_limit_mode = torque_limit_mode_from_string(mode.text());
    } catch (const std::invalid_argument& e) {
      mode.fail(e.what());
    }
    if (auto l = tl->find("limits")) {
      if (l->is_sequence()) {
        l->require_sequence(s.dof(), "a list of " + std::to_string(s.dof()) +
                                         " torque limits (one per joint, .inf for none)");
        Eigen::VectorXd limits(s.dof());
        for (int j = 0; j < s.dof(); ++j) {
          limits(j) = l->element(j).number_or_infinity();
          if (!(limits(j) > 0))
            l->element(j).fail("expected a limit > 0, got " + l->element(j).describe());
        }
        s.controller_settings.torque_limits = limits;
      } else if (l->text() != "urdf") {
        l->fail("expected 'urdf' or a list of " + std::to_string(s.dof()) + " torque limits");
      }
    }
  }
}

// ------------------------------------------------------------------ initial state

Eigen::VectorXd read_joint_vector(const YamlValue& v, int n) {
  if (!v.is_sequence() || v.size() != n)
    v.fail("expected a list of " + std::to_string(n) + " numbers (one per joint), got " +
           v.describe());
  return v.vector(n);
}

void read_initial(const YamlValue& v, Scenario& s) {
  const int n = s.model->dof();
  v.require_map("the initial state (a map with q and qd)");
  v.allow_keys({"q", "qd"});
  const YamlValue q = v.get("q");
  if (q.is_map()) {
    // q0 = q_d(t0) + offset: a start at a known distance from a trajectory
    q.allow_keys({"trajectory", "time", "offset"});
    std::shared_ptr<Reference> trajectory = find_trajectory(q.get("trajectory"), s);
    const double t0 = q.has("time") ? q.get("time").number()
                                    : s.joint_trajectory_start.at(q.get("trajectory").text());
    Eigen::VectorXd x(n), xd(n), xdd(n);
    trajectory->evaluate(t0, x, xd, xdd);
    s.q0 = x;
    if (auto o = q.find("offset")) s.q0 += read_joint_vector(*o, n);
  } else {
    s.q0 = read_joint_vector(q, n);
  }
  s.qd0 = Eigen::VectorXd::Zero(n);
  if (auto qd = v.find("qd")) s.qd0 = read_joint_vector(*qd, n);
}

// A number for every joint, or a list of one per joint; each >= 0.
Eigen::VectorXd read_per_joint(const YamlValue& v, int n, const std::string& unit) {
  Eigen::VectorXd out = v.is_sequence() ? read_joint_vector(v, n)
                                        : Eigen::VectorXd::Constant(n, v.number_or_infinity());
  if (!(out.array() >= 0.0).all())
    v.fail("expected values >= 0 (" + unit + "), got " + v.describe());
  return out;
}

std::uint64_t read_seed(const YamlValue& v) {
  const int seed = v.integer();
  if (seed < 0) v.fail("expected a seed >= 0, got " + v.describe());
  return static_cast<std::uint64_t>(seed);
}

void read_mujoco_options(const YamlValue& m, Scenario& s) {
  const int n = s.model->dof();
  m.require_map(
      "MuJoCo options (a map with contacts, joint_limits, joint_dynamics, inertial_error, "
      "joint_damping, joint_friction)");
  m.allow_keys({"contacts", "joint_limits", "joint_dynamics", "inertial_error", "joint_damping",
                "joint_friction"});
  MujocoOptions& o = s.mujoco_options;
  if (auto c = m.find("contacts")) o.contacts = c->boolean();
  if (auto l = m.find("joint_limits")) o.joint_limits = l->boolean();
  if (auto d = m.find("joint_dynamics")) o.joint_dynamics = d->boolean();
  if (auto e = m.find("inertial_error")) {
    e->require_map("an inertial error (a map with mass_inertia, com_shift, seed)");
    e->allow_keys({"mass_inertia", "com_shift", "seed"});
    if (auto p = e->find("mass_inertia")) {
      o.inertial_error.mass_inertia = p->number();
      if (!(o.inertial_error.mass_inertia >= 0 && o.inertial_error.mass_inertia < 1))
        p->fail("expected a relative bound in [0, 1), got " + p->describe());
    }
    if (auto c = e->find("com_shift")) {
      o.inertial_error.com_shift = c->number();
      if (!(o.inertial_error.com_shift >= 0))
        c->fail("expected a shift >= 0 m, got " + c->describe());
    }
    if (auto seed = e->find("seed")) o.inertial_error.seed = read_seed(*seed);
  }
  if (auto d = m.find("joint_damping")) o.joint_damping = read_per_joint(*d, n, "N m s/rad");
  if (auto f = m.find("joint_friction")) o.joint_friction = read_per_joint(*f, n, "N m");
  if ((o.joint_damping.size() || o.joint_friction.size()) && o.joint_dynamics)
    m.fail("joint_damping and joint_friction replace the URDF's; they exclude joint_dynamics");
}

void read_disturbances(const YamlValue& v, Scenario& s) {
  const int n = s.model->dof();
  v.require_map(
      "loop disturbances (a map with actuation_delay, measurement_noise, torque_limits, pushes)");
  v.allow_keys({"actuation_delay", "measurement_noise", "torque_limits", "pushes"});
  LoopDisturbances& d = s.simulation.disturbances;
  if (auto a = v.find("actuation_delay")) {
    d.actuation_delay = a->integer();
    if (d.actuation_delay < 0 || d.actuation_delay > kMaxActuationDelay)
      a->fail("expected a delay of 0 to " + std::to_string(kMaxActuationDelay) +
              " control periods, got " + a->describe());
  }
  if (auto m = v.find("measurement_noise")) {
    m->require_map("measurement noise (a map with q, qd: standard deviations, and seed)");
    m->allow_keys({"q", "qd", "seed"});
    auto deviation = [](const YamlValue& x) {
      const double value = x.number();
      if (value < 0) x.fail("expected a standard deviation >= 0, got " + x.describe());
      return value;
    };
    if (auto q = m->find("q")) d.q_noise = deviation(*q);
    if (auto qd = m->find("qd")) d.qd_noise = deviation(*qd);
    if (auto seed = m->find("seed")) d.noise_seed = read_seed(*seed);
  }
  if (auto t = v.find("torque_limits")) {
    if (t->is_scalar() && t->text() == "urdf") {
      d.torque_limit = s.model->effort_limit();
    } else if (t->is_sequence()) {
      d.torque_limit = read_joint_vector(*t, n);
      for (int j = 0; j < n; ++j)
        if (!(d.torque_limit(j) > 0))
          t->element(j).fail("expected a torque limit > 0, got " + t->element(j).describe());
    } else {
      t->fail("expected 'urdf' (the model's effort limits) or a list of " + std::to_string(n) +
              " limits, got " + t->describe());
    }
  }
  if (auto pushes = v.find("pushes")) {
    pushes->require_sequence(-1, "a list of pushes ({body, force, start, duration})");
    if (s.plant != PlantKind::Mujoco) pushes->fail("pushes need 'plant: mujoco'");
    for (int i = 0; i < pushes->size(); ++i) {
      const YamlValue p = pushes->element(i);
      p.require_map("a push (a map with body, force, start, duration)");
      p.allow_keys({"body", "force", "start", "duration"});
      ExternalPush push;
      push.body = p.get("body").text();
      push.force = p.get("force").vector(3);
      push.start = p.get("start").number();
      push.duration = p.get("duration").positive_number();
      d.pushes.push_back(push);
    }
  }
}

// ------------------------------------------------------------------ simulation

void read_simulation(const YamlValue& v, Scenario& s) {
  v.require_map("simulation settings (a map with duration, dt, integrator, plant, ...)");
  v.allow_keys({"duration", "dt", "integrator", "plant", "mujoco", "disturbances", "max_abs_tau",
                "max_abs_qd", "max_wall_seconds"});
  SimulationSettings& sim = s.simulation;
  sim.duration = v.get("duration").positive_number();
  if (auto dt = v.find("dt")) {
    sim.dt = dt->positive_number();
    if (sim.dt > sim.duration)
      dt->fail("expected a time step no longer than the duration (" + std::to_string(sim.duration) +
               " s), got " + dt->describe());
  }
  if (auto i = v.find("integrator")) s.integrator = parse_enum(*i, kIntegratorNames);
  if (auto p = v.find("plant")) {
    s.plant = parse_enum(*p, kPlantNames);
    if (s.plant == PlantKind::Mujoco && s.robot.kind != RobotDescription::Kind::Urdf)
      p->fail("plant 'mujoco' needs a robot given by 'robot.urdf'");
  }
  if (auto m = v.find("mujoco")) {
    if (s.plant != PlantKind::Mujoco) m->fail("MuJoCo options need 'plant: mujoco'");
    read_mujoco_options(*m, s);
  }
  if (auto d = v.find("disturbances")) read_disturbances(*d, s);
  auto bound = [](const YamlValue& b) {
    const double x = b.number_or_infinity();
    if (!(x > 0)) b.fail("expected a positive bound (or .inf for none), got " + b.describe());
    return x;
  };
  if (auto b = v.find("max_abs_tau")) sim.max_abs_tau = bound(*b);
  if (auto b = v.find("max_abs_qd")) sim.max_abs_qd = bound(*b);
  if (auto b = v.find("max_wall_seconds")) sim.max_wall_seconds = bound(*b);
}

void add_warning(Scenario& s, const std::string& w) {
  for (const std::string& existing : s.warnings)
    if (existing == w) return;
  s.warnings.push_back(w);
}

Scenario read_document(const YamlValue& root, const std::string& source,
                       const fs::path& base_directory) {
  Scenario s;
  s.source = source;
  s.name = fs::path(source).stem().string();
  if (s.name.empty() || source == "<string>") s.name = "scenario";
  root.require_map("a map of scenario settings (robot, stack, initial, simulation, ...)");
  root.allow_keys({"name", "description", "robot", "frame_trajectories", "trajectories", "stack",
                   "controller", "initial", "simulation", "metrics"});
  if (auto n = root.find("name")) {
    s.name = n->text();
    if (s.name.empty() || s.name.find('/') != std::string::npos)
      n->fail("expected a name usable as a folder name, got " + n->describe());
  }
  if (auto d = root.find("description")) s.description = d->text();

  read_robot(root.get("robot"), base_directory, s);
  const int n = s.model->dof();

  if (auto f = root.find("frame_trajectories")) {
    f->require_map("named frame trajectories (a map name: {orientation, position})");
    for (const std::string& name : f->keys())
      s.frame_trajectories[name] = read_frame_trajectory(f->get(name));
  }
  if (auto t = root.find("trajectories")) {
    t->require_map("named joint trajectories (a map name: {times, waypoints} or name: {ik: ...})");
    for (const std::string& name : t->keys()) {
      const YamlValue entry = t->get(name);
      if (entry.is_map() && entry.has("ik")) {
        entry.allow_keys({"ik"});
        read_ik_trajectory(name, entry.get("ik"), s);
        continue;
      }
      s.trajectories[name] = read_waypoints(entry, n, "one per joint");
      s.joint_trajectories[name] = s.trajectories[name];
      s.joint_trajectory_start[name] = s.trajectories[name]->times().front();
    }
  }
  // the controller section is read before the stack so that errors about the
  // controller choice come first; the stack does not depend on it
  if (auto c = root.find("controller")) read_controller(*c, s);
  read_stack(root.get("stack"), s);
  read_initial(root.get("initial"), s);
  read_simulation(root.get("simulation"), s);
  if (auto m = root.find("metrics")) read_metrics(*m, s);

  const int m = s.task_dimension();
  if (m < n)
    add_warning(s, "the stack has total dimension m = " + std::to_string(m) +
                       " < n = " + std::to_string(n) +
                       " joints: the remaining degrees of freedom are not controlled "
                       "(add a joint task last, Section III-A)");

  // trial builds, so that a scenario that cannot run fails here, before any
  // output exists
  std::unique_ptr<TrackingController> controller = make_controller(s);
  for (const std::string& w : controller->warnings()) add_warning(s, w);
  const std::unique_ptr<Plant> plant = make_plant(s);
  const std::vector<ExternalPush>& pushes = s.simulation.disturbances.pushes;
  for (std::size_t i = 0; i < pushes.size(); ++i)
    if (plant->external_force_body(pushes[i].body) < 0)
      throw ScenarioError(s.source,
                          "simulation.disturbances.pushes[" + std::to_string(i) + "].body",
                          "the plant has no body '" + pushes[i].body + "' to push");
  return s;
}

}  // namespace

Scenario parse_scenario(const std::string& yaml_text, const std::string& source_name,
                        const std::string& base_directory) {
  auto file = std::make_shared<const std::string>(source_name);
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::ParserException& e) {
    throw ScenarioError(source_name, "",
                        "malformed YAML at line " + std::to_string(e.mark.line + 1) + ", column " +
                            std::to_string(e.mark.column + 1) + ": " + e.msg);
  } catch (const YAML::Exception& e) {
    throw ScenarioError(source_name, "", std::string("malformed YAML: ") + e.what());
  }
  try {
    return read_document(YamlValue(root, "", file), source_name, base_directory);
  } catch (const YAML::Exception& e) {
    // yaml-cpp errors not caught at a specific key (should not happen)
    throw ScenarioError(source_name, "", std::string("cannot read the YAML: ") + e.what());
  }
}

Scenario load_scenario(const std::string& path) {
  std::string text;
  try {
    text = read_text_file(path);
  } catch (const TextFileError& e) {
    throw ScenarioError(path, "", "cannot read the file: " + e.reason());
  }
  const fs::path base = fs::path(path).parent_path();
  return parse_scenario(text, path, base.empty() ? "." : base.string());
}

std::unique_ptr<TrackingController> make_controller(const Scenario& scenario,
                                                    const std::string& controller_override) {
  const std::string name = controller_override.empty() ? scenario.controller : controller_override;
  bool known = false;
  for (const std::string& c : controller_names()) known = known || c == name;
  if (!known)
    throw ScenarioError(
        scenario.source, "controller",
        "unknown controller '" + name + "' (expected " + quoted_list(controller_names()) + ")");
  // fresh model and tasks, so that runs do not share workspaces
  std::shared_ptr<RobotModel> model = scenario.model->clone();
  std::vector<StackEntry> stack;
  for (const StackEntry& e : scenario.stack)
    stack.push_back({std::shared_ptr<Task>(e.task->clone()), e.reference, e.gains});
  try {
    auto controller =
        hitrack::make_controller(name, model, std::move(stack), scenario.controller_settings);
    for (std::size_t i = 0; i < scenario.stack_enabled.size(); ++i)
      if (!scenario.stack_enabled[i]) controller->set_enabled(static_cast<int>(i), false);
    return controller;
  } catch (const std::invalid_argument& e) {
    throw ScenarioError(scenario.source, "controller",
                        "cannot build controller '" + name + "': " + e.what());
  }
}

std::unique_ptr<Plant> make_plant(const Scenario& scenario) {
  std::unique_ptr<Plant> plant;
  try {
    switch (scenario.plant) {
      case PlantKind::Model:
        plant = std::make_unique<ModelPlant>(*scenario.model, scenario.integrator);
        break;
      case PlantKind::Mujoco:
        // the same URDF as the controller's model, read independently by MuJoCo
        plant = std::make_unique<MujocoPlant>(
            scenario.robot.urdf_path, scenario.model->joint_names(), scenario.integrator,
            scenario.simulation.dt, scenario.robot.gravity, scenario.mujoco_options);
        break;
    }
  } catch (const std::invalid_argument& e) {
    throw ScenarioError(scenario.source, "simulation.plant", e.what());
  } catch (const std::runtime_error& e) {
    if (dynamic_cast<const ScenarioError*>(&e)) throw;
    throw ScenarioError(scenario.source, "simulation.plant", e.what());
  }
  plant->reset(scenario.q0, scenario.qd0);
  return plant;
}

}  // namespace hitrack
