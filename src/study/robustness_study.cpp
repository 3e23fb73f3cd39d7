#include "hitrack/study/robustness_study.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <map>
#include <random>
#include <set>
#include <sstream>
#include <stdexcept>

#include "hitrack/common/join_names.hpp"
#include "hitrack/study/start_sampler.hpp"

namespace hitrack {

namespace {

using json = nlohmann::json;

const std::vector<std::string>& study_names() {
  static const std::vector<std::string> names{"basin", "mismatch", "delay_noise", "torque_limits",
                                              "pushes"};
  return names;
}

// What a group needs of its scenario: q_d(0) (the start of trajectory `qd`,
// which every basin scenario declares), the joint limits and effort limits.
struct ScenarioFacts {
  Eigen::VectorXd q_ref, lower, upper, effort;
  double dt = 1e-3;
};

ScenarioFacts facts_of(const std::string& path) {
  const Scenario s = load_scenario(path);
  ScenarioFacts f;
  const auto trajectory = s.joint_trajectories.find("qd");
  if (trajectory == s.joint_trajectories.end())
    throw ScenarioError(path, "trajectories",
                        "the robustness studies start around trajectory 'qd', which is missing");
  const int n = s.dof();
  Eigen::VectorXd x(n), xd(n), xdd(n);
  trajectory->second->evaluate(s.joint_trajectory_start.at("qd"), x, xd, xdd);
  f.q_ref = x;
  f.lower = s.model->position_lower();
  f.upper = s.model->position_upper();
  f.effort = s.model->effort_limit();
  f.dt = s.simulation.dt;
  return f;
}

std::string number_text(double x) {
  std::ostringstream o;
  o << std::setprecision(3) << x;
  return o.str();
}

std::string amplitude_text(double a) {
  return a >= M_PI ? "whole circle" : "±" + number_text(a) + " rad";
}

void add_basin_cells(StudyGroup& g, const ScenarioFacts& f, const std::vector<double>& amplitudes,
                     const std::vector<double>& velocities, int per_cell, std::uint64_t seed,
                     std::optional<Integrator> integrator, std::optional<double> dt) {
  g.reference_q = f.q_ref;
  for (double v : velocities)
    for (double a : amplitudes) {
      StartBox box;
      box.amplitude = a;
      box.velocity = v;
      // the cell's seed depends on its box only: groups that share a box
      // (Euler, RK4, a bounded feedback, another gate) share its starts
      const std::uint64_t cell_seed =
          seed * 1000003u +
          static_cast<std::uint64_t>(std::lround(1000 * std::min(a, M_PI))) * 7919u +
          static_cast<std::uint64_t>(std::lround(1000 * v));
      const auto starts = sample_starts(f.q_ref, f.lower, f.upper, box, per_cell, cell_seed);
      const std::string cell = "q(0) − q_d(0) " + amplitude_text(a) + ", q̇(0) " +
                               (v > 0 ? "uniform ±" + number_text(v) + " rad/s" : "= 0");
      for (int i = 0; i < per_cell; ++i) {
        TrialSpec t;
        t.study = g.study;
        t.cell = cell;
        t.index = i;
        t.parameters = {{"amplitude", std::min(a, M_PI)}, {"velocity", v}};
        t.q0 = starts[i].q;
        t.qd0 = starts[i].qd;
        t.integrator = integrator;
        t.dt = dt;
        g.specs.push_back(std::move(t));
      }
    }
}

TrialSpec plain_trial(const StudyGroup& g, const std::string& cell, int index) {
  TrialSpec t;
  t.study = g.study;
  t.cell = cell;
  t.index = index;
  return t;
}

StudyGroup mismatch_group(const std::string& scenario, const std::string& name,
                          const ScenarioFacts& f, const RobustnessOptions& o) {
  StudyGroup g{"mismatch_" + name,
               "mismatch",
               name +
                   " on MuJoCo: inertial parameters ±p, centre of mass up to 1 cm, joint "
                   "damping and friction in the plant only",
               scenario,
               {}};
  const int n = static_cast<int>(f.q_ref.size());
  TrialSpec nominal = plain_trial(g, "p = 0 (nominal)", 0);
  nominal.parameters = {{"p", 0.0}};
  g.specs.push_back(nominal);
  for (double p : {0.05, 0.10, 0.20})
    for (int i = 0; i < o.mismatch_samples; ++i) {
      TrialSpec t = plain_trial(g, "p = " + number_text(100 * p) + " %, COM ≤ 1 cm", i);
      t.parameters = {{"p", p}, {"com_shift", 0.01}};
      t.inertial_error = InertialPerturbation{p, 0.01, o.seed * 7919u + static_cast<unsigned>(i)};
      g.specs.push_back(std::move(t));
    }
  for (double d : {0.5, 2.0}) {
    TrialSpec t = plain_trial(g, "damping " + number_text(d) + " N m s/rad", 0);
    t.parameters = {{"damping", d}};
    t.joint_damping = Eigen::VectorXd::Constant(n, d);
    g.specs.push_back(std::move(t));
  }
  for (double c : {0.5, 2.0}) {
    TrialSpec t = plain_trial(g, "friction " + number_text(c) + " N m", 0);
    t.parameters = {{"friction", c}};
    t.joint_friction = Eigen::VectorXd::Constant(n, c);
    g.specs.push_back(std::move(t));
  }
  return g;
}

StudyGroup delay_noise_group(const std::string& scenario, const std::string& name,
                             const RobustnessOptions& o) {
  StudyGroup g{"delay_noise_" + name,
               "delay_noise",
               name +
                   " on MuJoCo: τ applied 1 or 2 periods late; measurement noise σ_q = "
                   "1e-4 rad, σ_q̇ = 1e-3 rad/s",
               scenario,
               {}};
  auto add = [&](const std::string& cell, int delay, bool noise, int count) {
    for (int i = 0; i < count; ++i) {
      TrialSpec t = plain_trial(g, cell, i);
      LoopDisturbances d;
      d.actuation_delay = delay;
      if (noise) {
        d.q_noise = 1e-4;
        d.qd_noise = 1e-3;
        d.noise_seed = o.seed * 104729u + static_cast<unsigned>(i);
      }
      t.parameters = {{"delay", delay}, {"q_noise", d.q_noise}, {"qd_noise", d.qd_noise}};
      t.disturbances = d;
      g.specs.push_back(std::move(t));
    }
  };
  add("none", 0, false, 1);
  add("delay 1 period", 1, false, 1);
  add("delay 2 periods", 2, false, 1);
  add("noise", 0, true, o.noise_seeds);
  add("noise + delay 1 period", 1, true, o.noise_seeds);
  return g;
}

StudyGroup torque_limit_group(const std::string& scenario, const ScenarioFacts& f,
                              const RobustnessOptions& o) {
  StudyGroup g{"torque_limits_fig6",
               "torque_limits",
               "fig6 on MuJoCo from offsets of 0.5 rad in every joint (random signs): the plant "
               "clips τ at the URDF effort limits, or not",
               scenario,
               {}};
  std::mt19937_64 rng(o.seed * 15485863u);
  std::bernoulli_distribution sign(0.5);
  const int n = static_cast<int>(f.q_ref.size());
  for (int i = 0; i < o.torque_limit_starts; ++i) {
    Eigen::VectorXd q0 = f.q_ref;
    for (int j = 0; j < n; ++j) {
      q0(j) += sign(rng) ? 0.5 : -0.5;
      if (std::isfinite(f.lower(j))) q0(j) = std::max(q0(j), f.lower(j) + 0.01);
      if (std::isfinite(f.upper(j))) q0(j) = std::min(q0(j), f.upper(j) - 0.01);
    }
    for (bool limited : {false, true}) {
      TrialSpec t = plain_trial(g, limited ? "URDF effort limits" : "no limit", i);
      t.q0 = q0;
      t.qd0 = Eigen::VectorXd::Zero(n);
      LoopDisturbances d;
      if (limited) d.torque_limit = f.effort;
      t.disturbances = d;
      t.parameters = {{"limited", limited ? 1.0 : 0.0}};
      g.specs.push_back(std::move(t));
    }
  }
  return g;
}

StudyGroup push_group(const std::string& scenario) {
  StudyGroup g{"pushes_fig6",
               "pushes",
               "fig6 on MuJoCo: 20 N on the tool (body ee) for 0.2 s from t = 5 s, during the "
               "circle",
               scenario,
               {}};
  const std::vector<std::pair<std::string, Eigen::Vector3d>> directions{
      {"none", Eigen::Vector3d::Zero()},
      {"+x", Eigen::Vector3d(20, 0, 0)},
      {"+y", Eigen::Vector3d(0, 20, 0)},
      {"+z", Eigen::Vector3d(0, 0, 20)}};
  for (const auto& [name, force] : directions) {
    TrialSpec t = plain_trial(g, name == "none" ? "no push" : "20 N along " + name, 0);
    LoopDisturbances d;
    if (name != "none") d.pushes.push_back(ExternalPush{"ee", force, 5.0, 0.2});
    t.disturbances = d;
    t.parameters = {{"force_x", force.x()}, {"force_y", force.y()}, {"force_z", force.z()}};
    g.specs.push_back(std::move(t));
  }
  return g;
}

bool wanted(const RobustnessOptions& o, const std::string& study) {
  return std::find(o.studies.begin(), o.studies.end(), study) != o.studies.end();
}

double median(std::vector<double> v) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(v.begin(), v.end());
  const std::size_t k = v.size() / 2;
  return v.size() % 2 ? v[k] : 0.5 * (v[k - 1] + v[k]);
}

double largest(const std::vector<double>& v) {
  double m = std::numeric_limits<double>::quiet_NaN();
  for (double x : v)
    if (!(m >= x)) m = x;
  return m;
}

json number_json(double x) {
  if (std::isnan(x)) return nullptr;
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  return x;
}

}  // namespace

std::vector<StudyGroup> robustness_groups(const std::string& data_directory,
                                          const RobustnessOptions& o) {
  for (const std::string& s : o.studies)
    if (std::find(study_names().begin(), study_names().end(), s) == study_names().end())
      throw std::invalid_argument("unknown study '" + s + "' (expected one of " +
                                  join_names(study_names()) + ")");
  const std::string fig4d = "scenarios/fig4d.yaml", fig4d_mj = "scenarios/fig4d_mujoco.yaml",
                    fig6_mj = "scenarios/fig6_mujoco.yaml";
  auto path = [&](const std::string& relative) { return data_directory + "/" + relative; };
  std::vector<StudyGroup> groups;
  const std::vector<double> fig4d_amplitudes{0.1, 0.3, 0.5, 1.0, 2.0, M_PI};
  if (wanted(o, "basin")) {
    const ScenarioFacts f4 = facts_of(path(fig4d));
    StudyGroup euler{"basin_fig4d_euler",
                     "basin",
                     "fig4d (model plant), Euler at 1 ms: random starts",
                     fig4d,
                     {}};
    add_basin_cells(euler, f4, fig4d_amplitudes, {0.0, 2.0}, o.fig4d_starts_per_cell, o.seed, {},
                    {});
    StudyGroup rk4{"basin_fig4d_rk4",
                   "basin",
                   "fig4d (model plant), RK4 at 0.1 ms (controller and plant at 10 kHz): the "
                   "same random starts",
                   fig4d,
                   {}};
    add_basin_cells(rk4, f4, fig4d_amplitudes, {0.0, 2.0}, o.fig4d_rk4_starts_per_cell, o.seed,
                    Integrator::RK4, 1e-4);
    StudyGroup fig6{
        "basin_fig6", "basin", "fig6 on MuJoCo, Euler at 1 ms: random starts", fig6_mj, {}};
    add_basin_cells(fig6, facts_of(path(fig6_mj)), {0.05, 0.1, 0.3, 0.5}, {0.0},
                    o.fig6_starts_per_cell, o.seed, {}, {});
    // reported separately: not the paper's law (TaskGains::max_feedback_velocity)
    StudyGroup bounded{"basin_fig4d_bounded",
                       "basin",
                       "fig4d (model plant), Euler at 1 ms, the feedback velocity bounded "
                       "(‖K′Πx̃‖ ≤ 1 m/s for the position, 2 rad/s for the joints; not the "
                       "paper's law): the same random starts",
                       fig4d,
                       {}};
    bounded.overrides = {{"stack[0].gains.max_feedback_velocity", "1.0"},
                         {"stack[1].gains.max_feedback_velocity", "2.0"}};
    add_basin_cells(bounded, f4, fig4d_amplitudes, {0.0, 2.0}, o.fig4d_starts_per_cell, o.seed, {},
                    {});
    // another gating source: β and b on only where the current and the
    // desired signal both say so (the default reads the desired one alone)
    StudyGroup gates{"basin_fig6_gates_both",
                     "basin",
                     "fig6 on MuJoCo, Euler at 1 ms, both gates with source: both (current and "
                     "desired): the same random starts as basin_fig6",
                     fig6_mj,
                     {}};
    gates.overrides = {{"stack[0].source", "both"}, {"stack[3].source", "both"}};
    add_basin_cells(gates, facts_of(path(fig6_mj)), {0.3, 0.5}, {0.0}, o.fig6_starts_per_cell,
                    o.seed, {}, {});
    for (StudyGroup* g : {&euler, &rk4, &bounded, &fig6, &gates})
      if (!g->specs.empty()) groups.push_back(std::move(*g));
  }
  if (wanted(o, "mismatch")) {
    groups.push_back(mismatch_group(fig6_mj, "fig6", facts_of(path(fig6_mj)), o));
    groups.push_back(mismatch_group(fig4d_mj, "fig4d", facts_of(path(fig4d_mj)), o));
  }
  if (wanted(o, "delay_noise")) {
    groups.push_back(delay_noise_group(fig6_mj, "fig6", o));
    groups.push_back(delay_noise_group(fig4d_mj, "fig4d", o));
  }
  if (wanted(o, "torque_limits"))
    groups.push_back(torque_limit_group(fig6_mj, facts_of(path(fig6_mj)), o));
  if (wanted(o, "pushes")) groups.push_back(push_group(fig6_mj));
  return groups;
}

json summarise_group(const StudyGroup& group, const std::vector<TrialResult>& results) {
  json g;
  g["id"] = group.id;
  g["study"] = group.study;
  g["title"] = group.title;
  g["scenario"] = group.scenario;
  if (group.reference_q.size() > 0)
    g["reference_q"] = std::vector<double>(group.reference_q.data(),
                                           group.reference_q.data() + group.reference_q.size());
  std::vector<std::string> order;
  std::map<std::string, std::vector<const TrialResult*>> cells;
  for (const TrialResult& r : results) {
    if (!cells.count(r.spec.cell)) order.push_back(r.spec.cell);
    cells[r.spec.cell].push_back(&r);
  }
  std::vector<std::string> channels;
  std::vector<bool> deciding;
  for (const TrialResult& r : results)
    if (!r.channels.empty()) {
      channels = r.channels;
      deciding = r.deciding;
      break;
    }
  g["channels"] = channels;
  g["deciding"] = deciding;
  // the lowest-priority joint task: e_q where the chart-free channels decide,
  // the last task otherwise; its chart is R^n, so a run can end with the tool
  // on its path and the posture off by another IK branch or a 2π winding
  const auto e_q = std::find(channels.begin(), channels.end(), "e_q");
  const std::size_t posture = e_q != channels.end()
                                  ? static_cast<std::size_t>(e_q - channels.begin())
                                  : channels.size() - 1;
  json list = json::array();
  for (const std::string& name : order) {
    const auto& trials = cells[name];
    json c;
    c["cell"] = name;
    c["parameters"] = trials.front()->spec.parameters;
    int converged = 0, errors = 0, posture_only = 0;
    std::vector<double> t_conv, tau, saturated, last_saturated;
    std::map<std::string, int> stops;
    for (const TrialResult* r : trials) {
      if (!r->error.empty()) {
        ++errors;
        continue;
      }
      if (r->converged) {
        ++converged;
        t_conv.push_back(r->time_to_converge);
      }
      tau.push_back(r->simulation.max_abs_tau);
      if (!r->simulation.completed) {
        ++stops[r->simulation.stop_reason];
      } else if (!r->converged) {
        ++stops["not_converged"];
        bool others_below = !channels.empty() && r->figures.size() == channels.size();
        for (std::size_t k = 0; others_below && k < deciding.size(); ++k)
          if (deciding[k] && k != posture) others_below = r->figures[k].final < 1e-3;
        posture_only += others_below;
      }
      saturated.push_back(static_cast<double>(r->simulation.saturated_steps) * r->dt);
      if (r->simulation.saturated_steps > 0)
        last_saturated.push_back(r->simulation.last_saturated_time);
    }
    c["trials"] = trials.size();
    c["converged"] = converged;
    c["errors"] = errors;
    c["only_posture_off"] = posture_only;
    c["fraction"] = trials.empty() ? 0.0 : static_cast<double>(converged) / trials.size();
    c["time_to_converge"] = {{"median", number_json(median(t_conv))},
                             {"max", number_json(largest(t_conv))}};
    c["max_abs_tau"] = {{"median", number_json(median(tau))}, {"max", number_json(largest(tau))}};
    c["stops"] = stops;
    c["saturated_seconds"] = {{"median", number_json(median(saturated))},
                              {"max", number_json(largest(saturated))}};
    c["last_saturation"] = {{"max", number_json(largest(last_saturated))}};
    json per_channel = json::object();
    for (std::size_t k = 0; k < channels.size(); ++k) {
      std::vector<double> after, at_settle, peak, recovery;
      for (const TrialResult* r : trials) {
        if (!r->error.empty() || k >= r->figures.size()) continue;
        after.push_back(r->figures[k].max_after_settle);
        at_settle.push_back(r->figures[k].at_settle);
        peak.push_back(r->figures[k].push_peak);
        recovery.push_back(r->figures[k].push_recovery);
      }
      json ch = {
          {"max_after_settle",
           {{"median", number_json(median(after))}, {"max", number_json(largest(after))}}},
          {"at_settle",
           {{"median", number_json(median(at_settle))}, {"max", number_json(largest(at_settle))}}}};
      if (group.study == "pushes") {
        ch["push_peak"] = number_json(largest(peak));
        ch["push_recovery"] = number_json(largest(recovery));
      }
      per_channel[channels[k]] = ch;
    }
    c["channels"] = per_channel;
    // fig6: the tool held at the antipode of the circle point (e_p = 2r = 0.2 m)
    // until the first b switch; counted by e_p at the settle time
    const auto e_p = std::find(channels.begin(), channels.end(), "e_p");
    if (e_p != channels.end()) {
      const std::size_t k = static_cast<std::size_t>(e_p - channels.begin());
      int antipode = 0;
      for (const TrialResult* r : trials)
        antipode += r->error.empty() && k < r->figures.size() && r->figures[k].at_settle > 0.15;
      c["e_p_at_settle_above_0.15"] = antipode;
    }
    list.push_back(c);
  }
  g["cells"] = list;
  return g;
}

std::string trials_csv(const std::vector<TrialResult>& results) {
  std::vector<std::string> channels, parameters;
  std::set<std::string> seen;
  for (const TrialResult& r : results) {
    if (channels.empty()) channels = r.channels;
    for (const auto& p : r.spec.parameters)
      if (seen.insert(p.first).second) parameters.push_back(p.first);
  }
  std::ostringstream o;
  o << std::setprecision(9);
  o << "cell,index";
  for (const std::string& p : parameters) o << ',' << p;
  o << ",completed,stop_reason,stopped_at,converged,time_to_converge,max_abs_tau,saturated_steps,"
       "last_saturated_time";
  for (const std::string& c : channels)
    o << ',' << c << ".max_after_settle," << c << ".at_settle," << c << ".final," << c
      << ".push_peak," << c << ".push_recovery";
  o << ",q0,qd0,error\n";
  auto vector_text = [](const std::optional<Eigen::VectorXd>& v) {
    std::ostringstream s;
    s << std::setprecision(17);
    if (v)
      for (Eigen::Index i = 0; i < v->size(); ++i) s << (i ? " " : "") << (*v)(i);
    return s.str();
  };
  for (const TrialResult& r : results) {
    o << '"' << r.spec.cell << "\"," << r.spec.index;
    for (const std::string& p : parameters) {
      const auto it = r.spec.parameters.find(p);
      o << ',';
      if (it != r.spec.parameters.end()) o << it->second;
    }
    const SimulationResult& s = r.simulation;
    o << ',' << (s.completed ? 1 : 0) << ',' << s.stop_reason << ','
      << (s.stopped_at ? std::to_string(*s.stopped_at) : "") << ',' << (r.converged ? 1 : 0) << ','
      << r.time_to_converge << ',' << s.max_abs_tau << ',' << s.saturated_steps << ','
      << s.last_saturated_time;
    for (std::size_t k = 0; k < channels.size(); ++k) {
      const ChannelFigures f = k < r.figures.size() ? r.figures[k] : ChannelFigures{};
      o << ',' << f.max_after_settle << ',' << f.at_settle << ',' << f.final << ',' << f.push_peak
        << ',' << f.push_recovery;
    }
    std::string error = r.error;
    std::replace(error.begin(), error.end(), '"', '\'');
    o << ',' << vector_text(r.spec.q0) << ',' << vector_text(r.spec.qd0) << ",\"" << error
      << "\"\n";
  }
  return o.str();
}

namespace {

std::string cell_number(const json& x, int precision = 3) {
  if (x.is_null()) return "–";
  if (x.is_string()) return x.get<std::string>() == "inf" ? "∞" : x.get<std::string>();
  std::ostringstream o;
  o << std::setprecision(precision) << x.get<double>();
  return o.str();
}

}  // namespace

std::string robustness_markdown(const json& summary) {
  std::ostringstream o;
  for (const json& g : summary.at("groups")) {
    const std::string study = g.at("study");
    o << "### " << g.at("id").get<std::string>() << "\n\n"
      << g.at("title").get<std::string>() << " (`" << g.at("scenario").get<std::string>()
      << "`).\n\n";
    // the deciding channels: the chart-free ones when present, otherwise every task
    std::vector<std::string> shown;
    for (std::size_t k = 0; k < g.at("channels").size(); ++k)
      if (g.at("deciding")[k].get<bool>()) shown.push_back(g.at("channels")[k]);
    o << "| cell | runs | converged | time to converge, median / max (s) | max \\|τ\\| median / "
         "max (N m) |";
    for (const std::string& c : shown) o << " max " << c << " after 3 s, median / max |";
    if (study == "pushes")
      for (const std::string& c : shown) o << " " << c << " peak / recovery (s) |";
    if (study == "torque_limits") o << " saturated (s), median / max | last saturation (s) |";
    const bool antipode = study == "basin" && g.at("cells").size() > 0 &&
                          g.at("cells")[0].contains("e_p_at_settle_above_0.15");
    if (antipode) o << " e_p(3 s) > 0.15 m |";
    if (study == "basin") o << " completed with only the posture off |";
    o << " stops |\n|---|---|---|---|---|";
    for (std::size_t k = 0; k < shown.size(); ++k) o << "---|";
    if (study == "pushes")
      for (std::size_t k = 0; k < shown.size(); ++k) o << "---|";
    if (study == "torque_limits") o << "---|---|";
    if (antipode) o << "---|";
    if (study == "basin") o << "---|";
    o << "---|\n";
    for (const json& c : g.at("cells")) {
      const int trials = c.at("trials"), converged = c.at("converged");
      std::ostringstream fraction;
      fraction << converged << " (" << std::fixed << std::setprecision(1)
               << 100.0 * c.at("fraction").get<double>() << " %)";
      o << "| " << c.at("cell").get<std::string>() << " | " << trials << " | " << fraction.str()
        << " | " << cell_number(c["time_to_converge"]["median"]) << " / "
        << cell_number(c["time_to_converge"]["max"]) << " | "
        << cell_number(c["max_abs_tau"]["median"]) << " / " << cell_number(c["max_abs_tau"]["max"])
        << " |";
      for (const std::string& ch : shown) {
        const json& f = c["channels"][ch]["max_after_settle"];
        o << " " << cell_number(f["median"]) << " / " << cell_number(f["max"]) << " |";
      }
      if (study == "pushes")
        for (const std::string& ch : shown)
          o << " " << cell_number(c["channels"][ch]["push_peak"]) << " / "
            << cell_number(c["channels"][ch]["push_recovery"]) << " |";
      if (study == "torque_limits")
        o << " " << cell_number(c["saturated_seconds"]["median"]) << " / "
          << cell_number(c["saturated_seconds"]["max"]) << " | "
          << cell_number(c["last_saturation"]["max"]) << " |";
      if (antipode) o << " " << c.at("e_p_at_settle_above_0.15").get<int>() << " |";
      if (study == "basin") o << " " << c.at("only_posture_off").get<int>() << " |";
      std::string stops;
      for (const auto& [reason, count] : c.at("stops").items())
        stops += (stops.empty() ? "" : ", ") + reason + " " + std::to_string(count.get<int>());
      const int errors = c.at("errors");
      if (errors)
        stops +=
            (stops.empty() ? "" : ", ") + std::string("build errors ") + std::to_string(errors);
      o << " " << (stops.empty() ? "–" : stops) << " |\n";
    }
    o << "\n";
  }
  return o.str();
}

}  // namespace hitrack
