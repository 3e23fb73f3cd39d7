#include "hitrack/sim/mujoco_model.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <mutex>
#include <random>
#include <stdexcept>

#include "../model/urdf_support.hpp"
#include "hitrack/common/join_names.hpp"
#include "hitrack/common/text_file.hpp"
#include "mujoco_loader.hpp"

namespace hitrack {

namespace {

int line_of(const std::string& text, std::size_t pos) {
  return 1 + static_cast<int>(
                 std::count(text.begin(), text.begin() + std::min(pos, text.size()), '\n'));
}

// ------------------------------------------------------------ a minimal XML scanner
// Just enough XML to find elements and rewrite a few of them in place: tags
// with quoted attributes, comments, CDATA, processing instructions, DOCTYPE.
struct Element {
  std::string name;
  int parent = -1;
  int depth = 0;
  std::size_t start_begin = 0, start_end = 0;  // the start tag [begin, end)
  std::size_t end_begin = 0, end_end = 0;      // the end tag (= start tag if empty)
  bool empty = false;                          // <x/>
};

bool is_name_char(char c) {
  return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.' ||
         c == ':';
}

std::vector<Element> scan_elements(const std::string& xml, const std::string& source) {
  auto fail = [&](const std::string& what, std::size_t pos) {
    throw std::invalid_argument(source + ": malformed XML at line " +
                                std::to_string(line_of(xml, pos)) + ": " + what);
  };
  std::vector<Element> elements;
  std::vector<int> open;
  std::size_t i = 0;
  while ((i = xml.find('<', i)) != std::string::npos) {
    auto skip_to = [&](const char* terminator, const char* what) {
      const std::size_t e = xml.find(terminator, i);
      if (e == std::string::npos) fail(std::string("unterminated ") + what, i);
      i = e + std::strlen(terminator);
    };
    // what is not an element is skipped whole ("<!" last: it starts the others)
    struct Skipped {
      const char *open, *close, *what;
    };
    static constexpr Skipped kSkipped[] = {{"<!--", "-->", "comment"},
                                           {"<![CDATA[", "]]>", "CDATA section"},
                                           {"<?", "?>", "processing instruction"},
                                           {"<!", ">", "declaration"}};
    const Skipped* skipped = nullptr;
    for (const Skipped& s : kSkipped)
      if (xml.compare(i, std::strlen(s.open), s.open) == 0) {
        skipped = &s;
        break;
      }
    if (skipped) {
      skip_to(skipped->close, skipped->what);
      continue;
    }
    const bool closing = xml.compare(i, 2, "</") == 0;
    std::size_t j = i + (closing ? 2 : 1);
    const std::size_t name_begin = j;
    while (j < xml.size() && is_name_char(xml[j])) ++j;
    if (j == name_begin) fail("a '<' that starts no tag", i);
    const std::string name = xml.substr(name_begin, j - name_begin);
    // to the closing '>', over quoted attribute values
    char quote = 0;
    for (; j < xml.size(); ++j) {
      if (quote) {
        if (xml[j] == quote) quote = 0;
      } else if (xml[j] == '"' || xml[j] == '\'') {
        quote = xml[j];
      } else if (xml[j] == '>') {
        break;
      }
    }
    if (j >= xml.size()) fail("unterminated tag <" + name + ">", i);
    const std::size_t end = j + 1;
    if (closing) {
      if (open.empty() || elements[open.back()].name != name)
        fail("</" + name + "> does not close " +
                 (open.empty() ? std::string("any element")
                               : "<" + elements[open.back()].name + ">"),
             i);
      elements[open.back()].end_begin = i;
      elements[open.back()].end_end = end;
      open.pop_back();
    } else {
      Element e;
      e.name = name;
      e.parent = open.empty() ? -1 : open.back();
      e.depth = static_cast<int>(open.size());
      e.start_begin = i;
      e.start_end = end;
      e.empty = xml[j - 1] == '/';
      if (e.empty) {
        e.end_begin = i;
        e.end_end = end;
      }
      if (e.depth == 0 && !elements.empty() && open.empty())
        fail("more than one root element (<" + elements.front().name + "> and <" + name + ">)", i);
      elements.push_back(e);
      if (!e.empty) open.push_back(static_cast<int>(elements.size()) - 1);
    }
    i = end;
  }
  if (!open.empty())
    fail("<" + elements[open.back()].name + "> is never closed", elements[open.back()].start_begin);
  if (elements.empty()) fail("no element at all", 0);
  return elements;
}

// Attributes of a start tag, in order, as (name, value with its quotes).
std::vector<std::pair<std::string, std::string>> attributes(const std::string& xml,
                                                            const Element& e) {
  std::vector<std::pair<std::string, std::string>> out;
  std::size_t j = e.start_begin + 1 + e.name.size();
  const std::size_t stop = e.start_end - (e.empty ? 2 : 1);
  while (j < stop) {
    while (j < stop && std::isspace(static_cast<unsigned char>(xml[j]))) ++j;
    const std::size_t nb = j;
    while (j < stop && is_name_char(xml[j])) ++j;
    if (j == nb) break;
    std::string name = xml.substr(nb, j - nb);
    while (j < stop && (std::isspace(static_cast<unsigned char>(xml[j])) || xml[j] == '=')) ++j;
    const char q = j < stop ? xml[j] : '\0';
    if (q != '"' && q != '\'') break;  // not well-formed; MuJoCo will say so
    const std::size_t vb = j;
    const std::size_t ve = xml.find(q, vb + 1);
    if (ve == std::string::npos || ve >= stop) break;
    j = ve + 1;
    out.emplace_back(std::move(name), xml.substr(vb, ve + 1 - vb));
  }
  return out;
}

}  // namespace

// ------------------------------------------------------------ text adjustments
namespace detail {

PreparedUrdf prepare_urdf(const std::string& xml, const MujocoOptions& options,
                          const std::string& source) {
  const std::vector<Element> el = scan_elements(xml, source);
  if (el.front().name != "robot")
    throw std::invalid_argument(source + ": the root element is <" + el.front().name +
                                ">, not <robot>: this is not a URDF");

  struct Edit {
    std::size_t begin, end;
    std::string text;
  };
  std::vector<Edit> edits;
  int mujoco = -1, compiler = -1;
  for (int k = 0; k < static_cast<int>(el.size()); ++k) {
    const Element& e = el[k];
    if (e.depth == 1 && e.name == "mujoco" && mujoco < 0) mujoco = k;
    if (mujoco >= 0 && e.parent == mujoco && e.name == "compiler" && compiler < 0) compiler = k;
    const bool in_link = e.depth == 2 && el[e.parent].name == "link";
    if (in_link && (e.name == "visual" || (e.name == "collision" && !options.contacts)))
      edits.push_back({e.start_begin, e.end_end, ""});
  }

  // the compiler settings hitrack needs, merged with the URDF's own
  std::vector<std::pair<std::string, std::string>> attrs;
  PreparedUrdf out;
  if (compiler >= 0) attrs = attributes(xml, el[compiler]);
  for (const auto& a : attrs) out.user_compiler_attributes.push_back(a.first);
  auto set = [&](const std::string& name, const std::string& value, bool force) {
    for (auto& a : attrs)
      if (a.first == name) {
        if (force) a.second = "\"" + value + "\"";
        return;
      }
    attrs.emplace_back(name, "\"" + value + "\"");
  };
  set("fusestatic", "false", true);
  set("discardvisual", "true", false);
  set("inertiafromgeom", "false", false);
  set("balanceinertia", "false", false);
  std::string tag = "<compiler";
  for (const auto& a : attrs) tag += " " + a.first + "=" + a.second;

  if (compiler >= 0) {
    edits.push_back({el[compiler].start_begin, el[compiler].start_end,
                     tag + (el[compiler].empty ? "/>" : ">")});
  } else if (mujoco >= 0) {
    if (el[mujoco].empty)
      edits.push_back(
          {el[mujoco].start_begin, el[mujoco].start_end, "<mujoco>" + tag + "/></mujoco>"});
    else
      edits.push_back({el[mujoco].start_end, el[mujoco].start_end, tag + "/>"});
  } else {
    edits.push_back(
        {el.front().start_end, el.front().start_end, "\n  <mujoco>" + tag + "/></mujoco>"});
  }

  // apply back to front (the edits do not overlap)
  std::sort(edits.begin(), edits.end(),
            [](const Edit& a, const Edit& b) { return a.begin > b.begin; });
  out.xml = xml;
  for (const Edit& e : edits) out.xml.replace(e.begin, e.end - e.begin, e.text);
  return out;
}

// MuJoCo's default warning handler also appends to MUJOCO_LOG.TXT in the
// working directory; unless the application installed its own, print to stderr
// only (an unstable step is reported by MujocoPlant as a non-finite state).
void print_mujoco_warning(const char* message) { std::fprintf(stderr, "MuJoCo: %s\n", message); }

// InertialPerturbation (mujoco_model.hpp) on a compiled model; the derived
// constants (subtree masses, ...) are computed again afterwards.
static void perturb_inertia(mjModel* m, const InertialPerturbation& p, const std::string& source) {
  if (!(p.mass_inertia >= 0.0 && p.mass_inertia < 1.0) || !(p.com_shift >= 0.0) ||
      !std::isfinite(p.com_shift))
    throw std::invalid_argument(source +
                                ": an inertial perturbation needs 0 <= mass_inertia < 1 and a "
                                "finite com_shift >= 0");
  std::mt19937_64 rng(p.seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::normal_distribution<double> normal;
  for (int b = 1; b < m->nbody; ++b) {
    if (m->body_weldid[b] == 0 || !(m->body_mass[b] > 0.0)) continue;
    const double factor = 1.0 + p.mass_inertia * (2.0 * unit(rng) - 1.0);
    m->body_mass[b] *= factor;
    for (int i = 0; i < 3; ++i) m->body_inertia[3 * b + i] *= factor;
    // uniform in the ball: an isotropic direction, a radius with density ∝ r²
    Eigen::Vector3d direction(normal(rng), normal(rng), normal(rng));
    const double radius = p.com_shift * std::cbrt(unit(rng));
    if (direction.norm() > 0.0) direction *= radius / direction.norm();
    for (int i = 0; i < 3; ++i) m->body_ipos[3 * b + i] += direction(i);
  }
  MjDataPtr data(mj_makeData(m));
  if (!data) throw std::runtime_error(source + ": MuJoCo could not allocate its data");
  mj_setConst(m, data.get());
}

LoadedMujoco load_urdf(const std::string& urdf_path, const MujocoOptions& options) {
  return load_urdf_text(read_text_file(urdf_path, "the URDF file"), urdf_path, options);
}

LoadedMujoco load_urdf_text(const std::string& urdf_xml, const std::string& urdf_path,
                            const MujocoOptions& options) {
  static std::once_flag warning_handler;
  std::call_once(warning_handler, [] {
    if (!mju_user_warning) mju_user_warning = print_mujoco_warning;
  });
  PreparedUrdf prepared = prepare_urdf(urdf_xml, options, urdf_path);  // malformed XML
  // urdfdom, the reference parser, sees the text before MuJoCo: MuJoCo 2.2's
  // own URDF parser is not robust against malformed input (a joint of an
  // unknown type, found by fuzz/fuzz_mujoco, crashes it inside mj_loadXML)
  urdf_support::parse_urdf(urdf_xml, urdf_path);

  // MuJoCo reads the adjusted text from a virtual file of the same name (the
  // VFS matches names without their directory, and the directory still serves
  // relative mesh paths when contacts keep <collision> meshes)
  const std::size_t slash = urdf_path.find_last_of('/');
  const std::string file = slash == std::string::npos ? urdf_path : urdf_path.substr(slash + 1);
  auto vfs = std::make_unique<mjVFS>();  // ~2 MB: not on the stack
  mj_defaultVFS(vfs.get());
  if (mj_makeEmptyFileVFS(vfs.get(), file.c_str(), static_cast<int>(prepared.xml.size())) != 0)
    throw std::runtime_error(urdf_path + ": cannot hand the URDF to MuJoCo's virtual file system");
  const int index = mj_findFileVFS(vfs.get(), file.c_str());
  std::memcpy(vfs->filedata[index], prepared.xml.data(), prepared.xml.size());
  char error[1024] = "";
  mjModel* m = mj_loadXML(urdf_path.c_str(), vfs.get(), error, sizeof error);
  mj_deleteVFS(vfs.get());
  if (!m) {
    std::string what = urdf_path + ": MuJoCo cannot compile the URDF: " + error;
    while (!what.empty() && std::isspace(static_cast<unsigned char>(what.back()))) what.pop_back();
    const std::string err = error;
    if (err.find("mass and inertia of moving bodies") != std::string::npos)
      what += ". Every moving link needs an <inertial> with a positive mass and inertia";
    if (err.find("inertia must satisfy") != std::string::npos)
      what +=
          ". An <inertial> has principal moments that violate the triangle inequality "
          "(A + B >= C), which no rigid body has; correct the numbers (MuJoCo's "
          "balanceinertia=\"true\" would change them, and the model would no longer match)";
    if (!prepared.user_compiler_attributes.empty())
      what += " (the URDF's own <mujoco><compiler> sets: " +
              join_names(prepared.user_compiler_attributes) + ")";
    throw std::invalid_argument(what);
  }
  LoadedMujoco out{MjModelPtr(m), std::move(prepared.user_compiler_attributes)};

  // only rigid-body dynamics unless asked
  if (!options.joint_dynamics) {
    for (int i = 0; i < m->nv; ++i) {
      m->dof_damping[i] = 0;
      m->dof_frictionloss[i] = 0;
    }
  }
  for (int i = 0; i < m->nv; ++i) m->dof_armature[i] = 0;  // URDF has no armature
  for (int j = 0; j < m->njnt; ++j) m->jnt_stiffness[j] = 0;
  if (!options.joint_limits) m->opt.disableflags |= mjDSBL_LIMIT;
  if (!options.contacts) m->opt.disableflags |= mjDSBL_CONTACT;
  if (options.inertial_error.any()) perturb_inertia(m, options.inertial_error, urdf_path);
  return out;
}

std::vector<JointAddress> map_joints(const mjModel* m, const std::vector<std::string>& joint_names,
                                     const std::string& source) {
  std::vector<std::string> mj_joints;
  for (int j = 0; j < m->njnt; ++j) {
    const char* name = mj_id2name(m, mjOBJ_JOINT, j);
    mj_joints.push_back(name ? name : "(unnamed joint " + std::to_string(j) + ")");
  }
  std::vector<JointAddress> out;
  std::vector<char> used(m->njnt, 0);
  for (const std::string& name : joint_names) {
    const int j = mj_name2id(m, mjOBJ_JOINT, name.c_str());
    if (j < 0)
      throw std::invalid_argument(
          source + ": MuJoCo's model of the URDF has no joint '" + name +
          "' (it has: " + (mj_joints.empty() ? "none" : join_names(mj_joints)) + ")");
    if (m->jnt_type[j] != mjJNT_HINGE && m->jnt_type[j] != mjJNT_SLIDE)
      throw std::invalid_argument(source + ": joint '" + name +
                                  "' is not a single revolute or prismatic joint in MuJoCo");
    if (used[j]) throw std::invalid_argument(source + ": joint '" + name + "' is listed twice");
    used[j] = 1;
    out.push_back({j, m->jnt_qposadr[j], m->jnt_dofadr[j]});
  }
  std::vector<std::string> extra;
  for (int j = 0; j < m->njnt; ++j)
    if (!used[j]) extra.push_back(mj_joints[j]);
  if (!extra.empty() || m->nv != static_cast<int>(joint_names.size()))
    throw std::invalid_argument(
        source + ": MuJoCo's model of the URDF has " + std::to_string(m->nv) +
        " degrees of freedom but the model has " + std::to_string(joint_names.size()) +
        " joints (" + join_names(joint_names) +
        "); not in the model: " + (extra.empty() ? "none" : join_names(extra)));
  return out;
}

}  // namespace detail

std::string urdf_for_mujoco(const std::string& urdf_xml, const MujocoOptions& options,
                            const std::string& source) {
  return detail::prepare_urdf(urdf_xml, options, source).xml;
}

// ------------------------------------------------------------ MujocoModelEvaluator
struct MujocoModelEvaluator::Impl {
  std::string source;
  detail::LoadedMujoco loaded;
  detail::MjDataPtr data;
  std::vector<detail::JointAddress> joints;
  int base = 0;
  Eigen::Matrix3d R_wb = Eigen::Matrix3d::Identity();  // world ← base
  Eigen::Vector3d p_wb = Eigen::Vector3d::Zero();
  std::vector<mjtNum> dense_m, jacp, jacr;

  const mjModel* m() const { return loaded.model.get(); }
  int body(const std::string& name) const {
    const int id = mj_name2id(m(), mjOBJ_BODY, name.c_str());
    if (id < 0) {
      std::vector<std::string> names;
      for (int b = 0; b < m()->nbody; ++b) names.push_back(mj_id2name(m(), mjOBJ_BODY, b));
      throw std::invalid_argument(source + ": MuJoCo's model of the URDF has no body '" + name +
                                  "' (it has: " + join_names(names) + ")");
    }
    return id;
  }
  Eigen::Matrix3d xmat(int b) const {
    return Eigen::Map<const Eigen::Matrix<mjtNum, 3, 3, Eigen::RowMajor>>(data->xmat + 9 * b);
  }
  Eigen::Vector3d xpos(int b) const {
    return Eigen::Map<const Eigen::Vector3d>(data->xpos + 3 * b);
  }
};

MujocoModelEvaluator::MujocoModelEvaluator(const std::string& urdf_path,
                                           const std::vector<std::string>& joint_names,
                                           const std::string& base, const Eigen::Vector3d& gravity,
                                           const InertialPerturbation& inertial_error)
    : impl_(std::make_unique<Impl>()) {
  Impl& w = *impl_;
  w.source = urdf_path;
  MujocoOptions options;
  options.inertial_error = inertial_error;
  w.loaded = detail::load_urdf(urdf_path, options);
  mjModel* m = w.loaded.model.get();
  w.joints = detail::map_joints(m, joint_names, urdf_path);
  w.data.reset(mj_makeData(m));
  if (!w.data) throw std::runtime_error(urdf_path + ": MuJoCo could not allocate its data");
  w.base = w.body(base);
  if (m->body_weldid[w.base] != 0)
    throw std::invalid_argument(urdf_path + ": the base link '" + base +
                                "' is not fixed to the world in MuJoCo's model");
  mj_kinematics(m, w.data.get());
  w.R_wb = w.xmat(w.base);
  w.p_wb = w.xpos(w.base);
  const Eigen::Vector3d g_world = w.R_wb * gravity;
  for (int i = 0; i < 3; ++i) m->opt.gravity[i] = g_world(i);
  w.dense_m.assign(static_cast<std::size_t>(m->nv) * m->nv, 0.0);
  w.jacp.assign(3 * static_cast<std::size_t>(m->nv), 0.0);
  w.jacr = w.jacp;
  const int n = dof();
  inertia_.setZero(n, n);
  bias_.setZero(n);
  gravity_.setZero(n);
  evaluate(Eigen::VectorXd::Zero(n), Eigen::VectorXd::Zero(n));
}

MujocoModelEvaluator::~MujocoModelEvaluator() = default;

int MujocoModelEvaluator::dof() const { return static_cast<int>(impl_->joints.size()); }

void MujocoModelEvaluator::evaluate(const Eigen::Ref<const Eigen::VectorXd>& q,
                                    const Eigen::Ref<const Eigen::VectorXd>& qd) {
  Impl& w = *impl_;
  const mjModel* m = w.m();
  mjData* d = w.data.get();
  const int n = dof();
  if (q.size() != n || qd.size() != n)
    throw std::invalid_argument("MujocoModelEvaluator::evaluate: expected q and qd of size " +
                                std::to_string(n));
  // at rest: qfrc_bias = g
  for (int i = 0; i < n; ++i) {
    d->qpos[w.joints[i].qpos] = q(i);
    d->qvel[w.joints[i].dof] = 0;
  }
  mj_forward(m, d);
  for (int i = 0; i < n; ++i) gravity_(i) = d->qfrc_bias[w.joints[i].dof];
  // moving: qfrc_bias = C q̇ + g, and M
  for (int i = 0; i < n; ++i) d->qvel[w.joints[i].dof] = qd(i);
  mj_forward(m, d);
  for (int i = 0; i < n; ++i) bias_(i) = d->qfrc_bias[w.joints[i].dof];
  mj_fullM(m, w.dense_m.data(), d->qM);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      inertia_(i, j) =
          w.dense_m[static_cast<std::size_t>(w.joints[i].dof) * m->nv + w.joints[j].dof];
}

bool MujocoModelEvaluator::has_body(const std::string& name) const {
  return mj_name2id(impl_->m(), mjOBJ_BODY, name.c_str()) >= 0;
}

void MujocoModelEvaluator::body_kinematics(const std::string& body, Eigen::Isometry3d& pose,
                                           Matrix6Xd& jacobian) const {
  Impl& w = *impl_;
  const int b = w.body(body);
  const mjModel* m = w.m();
  pose.setIdentity();
  pose.linear() = w.R_wb.transpose() * w.xmat(b);
  pose.translation() = w.R_wb.transpose() * (w.xpos(b) - w.p_wb);
  mj_jacBody(m, w.data.get(), w.jacp.data(), w.jacr.data(), b);
  const int n = dof();
  jacobian.setZero(6, n);
  for (int i = 0; i < n; ++i) {
    const int c = w.joints[i].dof;
    const Eigen::Vector3d jp(w.jacp[c], w.jacp[m->nv + c], w.jacp[2 * m->nv + c]);
    const Eigen::Vector3d jr(w.jacr[c], w.jacr[m->nv + c], w.jacr[2 * m->nv + c]);
    jacobian.col(i).head<3>() = w.R_wb.transpose() * jp;
    jacobian.col(i).tail<3>() = w.R_wb.transpose() * jr;
  }
}

LinkInertia MujocoModelEvaluator::body_inertia(const std::string& body) const {
  const Impl& w = *impl_;
  const mjModel* m = w.m();
  const int b = w.body(body);
  // mass, first moment and inertia about the world origin of b and the bodies
  // welded to it (descendants reached without a joint)
  double mass = 0;
  Eigen::Vector3d h = Eigen::Vector3d::Zero();
  Eigen::Matrix3d io = Eigen::Matrix3d::Zero();
  std::function<void(int)> add = [&](int k) {
    const double mk = m->body_mass[k];
    const Eigen::Vector3d c = Eigen::Map<const Eigen::Vector3d>(w.data->xipos + 3 * k);
    const Eigen::Matrix3d R =
        Eigen::Map<const Eigen::Matrix<mjtNum, 3, 3, Eigen::RowMajor>>(w.data->ximat + 9 * k);
    const Eigen::Vector3d principal = Eigen::Map<const Eigen::Vector3d>(m->body_inertia + 3 * k);
    mass += mk;
    h += mk * c;
    io += R * principal.asDiagonal() * R.transpose() +
          mk * (c.squaredNorm() * Eigen::Matrix3d::Identity() - c * c.transpose());
    for (int child = 1; child < m->nbody; ++child)
      if (m->body_parentid[child] == k && m->body_jntnum[child] == 0) add(child);
  };
  add(b);
  LinkInertia out;
  out.link = body;
  out.mass = mass;
  const Eigen::Vector3d c = mass > 0 ? Eigen::Vector3d(h / mass) : w.xpos(b);
  const Eigen::Matrix3d ic =
      io - mass * (c.squaredNorm() * Eigen::Matrix3d::Identity() - c * c.transpose());
  const Eigen::Matrix3d R = w.xmat(b);
  out.com = R.transpose() * (c - w.xpos(b));
  out.inertia_com = R.transpose() * ic * R;
  return out;
}

double MujocoModelEvaluator::moving_mass() const {
  const mjModel* m = impl_->m();
  double mass = 0;
  for (int b = 1; b < m->nbody; ++b)
    if (m->body_weldid[b] != 0) mass += m->body_mass[b];
  return mass;
}

const std::vector<std::string>& MujocoModelEvaluator::urdf_compiler_attributes() const {
  return impl_->loaded.user_compiler_attributes;
}

}  // namespace hitrack
