// `hitrack model-check`: the URDF/KDL model against MuJoCo on the project's
// robots (every relative error ≤ 1e-9), the built command's JSON, text and exit
// codes, and what it says when the two readings of a URDF disagree.

#include <sys/wait.h>

#include <cstdio>
#include <fstream>
#include <iostream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "hitrack/tools/model_check.hpp"
#include "robot_test_support.hpp"

namespace hitrack {
namespace {

using test::expect_message;
using test::robot_path;
using test::write_temp;

struct CliResult {
  int exit_code = -1;
  std::string out, err;
};

CliResult run_cli(const std::string& args) {
  const std::string err_path = test::process_temp_dir() + "model_check_stderr.txt";
  const std::string command = std::string(HITRACK_CLI) + " model-check " + args + " 2>" + err_path;
  CliResult r;
  FILE* pipe = popen(command.c_str(), "r");
  if (!pipe) return r;
  char buf[4096];
  std::size_t n;
  while ((n = fread(buf, 1, sizeof buf, pipe)) > 0) r.out.append(buf, n);
  const int status = pclose(pipe);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.err = test::read_file(err_path);
  return r;
}

const char* kQuantities[] = {"M", "bias", "gravity", "tip_pose", "tip_jacobian"};

// A two-joint arm whose link2 inertia violates the triangle inequality, with a
// <mujoco> block asking MuJoCo to "balance" it: MuJoCo then simulates another
// inertia than the URDF states, which is what model-check must catch.
const std::string kBalancedUrdf = test::chain_urdf(
    "balanced", "base",
    {test::UrdfJoint::moving("joint1", "revolute", "base", "link1", {"0 0 0.1", ""}, "0 0 1",
                             "-2 2 10 1", {{"0 0.1 0.2", ""}, "2", "0.02 0.02 0.01 0 0 0"}),
     test::UrdfJoint::moving("joint2", "revolute", "link1", "link2",
                             {"0 0 0.4", "1.5707963267948966 0 0"}, "0 0 1", "-2 2 10 1",
                             {{"0.2 0 0", ""}, "1", "0.001 0.002 0.01 0 0 0"}),
     test::UrdfJoint::fixed("tool", "link2", "ee", {"0.4 0 0", ""})},
    "  <mujoco><compiler balanceinertia=\"true\"/></mujoco>\n");

class ProjectRobot : public ::testing::TestWithParam<std::string> {};
INSTANTIATE_TEST_SUITE_P(Robots, ProjectRobot, ::testing::Values("iiwa14", "panda", "planar2r"));

TEST_P(ProjectRobot, EveryRelativeErrorWithin1e9) {
  ModelCheckOptions o;
  o.urdf_path = robot_path(GetParam());
  o.samples = 200;
  const ModelCheckReport r = check_model(o);
  EXPECT_TRUE(r.passed());
  ASSERT_EQ(r.quantities.size(), 5u);
  for (const char* name : kQuantities) {
    const QuantityCheck& q = r.quantity(name);
    EXPECT_LE(q.max_rel_error, 1e-9) << name;
    EXPECT_TRUE(q.passed) << name;
    EXPECT_EQ(q.worst_q.size(), static_cast<Eigen::Index>(r.joints.size()));
    std::cout << "  " << GetParam() << " " << name << ": max relative error " << q.max_rel_error
              << "\n";
  }
  EXPECT_TRUE(r.explanations.empty());
}

TEST(ModelCheck, TheSameSeedGivesTheSameReport) {
  ModelCheckOptions o;
  o.urdf_path = robot_path("panda");
  o.samples = 10;
  o.seed = 42;
  const ModelCheckReport a = check_model(o), b = check_model(o);
  for (const char* name : kQuantities) {
    EXPECT_EQ(a.quantity(name).max_rel_error, b.quantity(name).max_rel_error);
    EXPECT_EQ(a.quantity(name).worst_q, b.quantity(name).worst_q);
  }
  // the states lie inside the joint limits (panda's joint 4 range is all negative)
  EXPECT_LT(a.quantity("M").worst_q(3), -0.0698);
}

TEST(ModelCheck, CatchesAnInertiaMujocoChanged) {
  ModelCheckOptions o;
  o.urdf_path = write_temp("balanced.urdf", kBalancedUrdf);
  o.samples = 20;
  const ModelCheckReport r = check_model(o);
  EXPECT_FALSE(r.passed());
  EXPECT_FALSE(r.quantity("M").passed);
  EXPECT_TRUE(r.quantity("tip_pose").passed);  // the kinematics agree
  ASSERT_EQ(r.inertia_differences.size(), 1u);
  EXPECT_EQ(r.inertia_differences[0].link, "link2");
  EXPECT_EQ(r.urdf_compiler_attributes, std::vector<std::string>{"balanceinertia"});
  const std::string text = format_text(r);
  for (const char* part : {"FAIL: joint-space inertia M(q)", "what disagrees", "link 'link2'",
                           "inertia about the centre of mass differs", "sets balanceinertia"})
    EXPECT_NE(text.find(part), std::string::npos) << part << " not in:\n" << text;
}

TEST(ModelCheck, RejectsBadOptions) {
  ModelCheckOptions o;
  o.urdf_path = robot_path("planar2r");
  o.samples = 0;
  EXPECT_THROW(check_model(o), std::invalid_argument);
  o.samples = 5;
  o.tip = "link9";
  try {
    check_model(o);
    ADD_FAILURE() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("no link named 'link9'"), std::string::npos) << e.what();
  }
}

// ---------------------------------------------------------------- the command
TEST(ModelCheckCli, JsonHoldsTheLargestRelativeErrorPerQuantity) {
  const CliResult r =
      run_cli(robot_path("iiwa14") + " --base base --tip ee --samples 30 --seed 3 --json");
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["passed"], true);
  EXPECT_EQ(j["samples"], 30);
  EXPECT_EQ(j["seed"], 3);
  EXPECT_EQ(j["joints"].size(), 7u);
  for (const char* name : kQuantities) {
    ASSERT_TRUE(j["quantities"].contains(name)) << name;
    const double e = j["quantities"][name]["max_rel_error"];
    EXPECT_LE(e, 1e-9) << name;
    EXPECT_EQ(j["quantities"][name]["worst_state"]["q"].size(), 7u);
  }
}

TEST(ModelCheckCli, TextReportAndExitCodeZero) {
  const CliResult r = run_cli(robot_path("planar2r") + " --base base --tip ee --samples 10");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  for (const char* part :
       {"chain 'base' -> 'ee', 2 joints (joint1, joint2)", "joint-space inertia M(q)",
        "C(q, qd) qd + g(q)", "gravity torque g(q)", "pose of 'ee'", "Jacobian of 'ee'",
        "worst states", "PASS: every relative error <= 1e-09"})
    EXPECT_NE(r.out.find(part), std::string::npos) << part << " not in:\n" << r.out;
}

TEST(ModelCheckCli, ExitOneAboveTheTolerance) {
  const std::string path = write_temp("balanced_cli.urdf", kBalancedUrdf);
  const CliResult r = run_cli(path + " --base base --tip ee --samples 10");
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
  EXPECT_NE(r.out.find("FAIL"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("link 'link2'"), std::string::npos) << r.out;
  const CliResult j = run_cli(path + " --base base --tip ee --samples 10 --json");
  EXPECT_EQ(j.exit_code, 1);
  const nlohmann::json doc = nlohmann::json::parse(j.out);
  EXPECT_EQ(doc["passed"], false);
  EXPECT_GT(doc["quantities"]["M"]["max_rel_error"].get<double>(), 1e-9);
  EXPECT_EQ(doc["inertia_differences"][0]["link"], "link2");
}

TEST(ModelCheckCli, ExitTwoOnBadInputWithAMessage) {
  CliResult r = run_cli("/nonexistent/arm.urdf --base base --tip ee");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("/nonexistent/arm.urdf: cannot open the URDF file"), std::string::npos)
      << r.err;

  r = run_cli(robot_path("panda") + " --base base --tip hand --json");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("no link named 'hand' (the tip link)"), std::string::npos) << r.err;
  EXPECT_NE(nlohmann::json::parse(r.out)["error"].get<std::string>().find("hand"),
            std::string::npos);

  const std::string malformed = write_temp("malformed_cli.urdf", "<robot name='x'><link></robot>");
  r = run_cli(malformed + " --base base --tip ee");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("malformed_cli.urdf: not a valid URDF"), std::string::npos) << r.err;

  // the same impossible inertia without the URDF asking MuJoCo to balance it
  std::string unbalanced = kBalancedUrdf;
  const std::string block = "<mujoco><compiler balanceinertia=\"true\"/></mujoco>";
  unbalanced.erase(unbalanced.find(block), block.size());
  r = run_cli(write_temp("unbalanced_cli.urdf", unbalanced) + " --base base --tip ee");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("unbalanced_cli.urdf: MuJoCo cannot compile the URDF"), std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("triangle inequality"), std::string::npos) << r.err;

  r = run_cli(robot_path("panda") + " --base base");  // --tip is required
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--tip"), std::string::npos) << r.err;

  r = run_cli(robot_path("panda") + " --base base --tip ee --samples 0");
  EXPECT_EQ(r.exit_code, 2);
}

}  // namespace
}  // namespace hitrack
