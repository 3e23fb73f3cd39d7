// libFuzzer target: both URDF backends (NativeModel, KdlModel) on fuzzed URDF
// text. The input is "<base> <tip>\n<URDF XML>"; a model that loads is
// evaluated at two states. Rejections must be exceptions with a message.
#include <cstdint>
#include <sstream>
#include <string>

#include "fuzz_support.hpp"
#include "hitrack/model/kdl_model.hpp"
#include "hitrack/model/native_model.hpp"

namespace {

template <class Model>
void exercise(const std::string& xml, const std::string& base, const std::string& tip) {
  try {
    const Model model = Model::from_string(xml, base, tip);
    auto m = model.clone();
    m->request_frame(m->find_frame(tip));
    const int n = m->dof();
    m->update(Eigen::VectorXd::Zero(n), Eigen::VectorXd::Zero(n));
    m->update(Eigen::VectorXd::Constant(n, 0.3), Eigen::VectorXd::Constant(n, -0.7));
    m->update_kinematics(Eigen::VectorXd::Constant(n, 1.1), Eigen::VectorXd::Constant(n, 0.2));
  } catch (const std::exception&) {
    // rejected with a message
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string input = hitrack::fuzz::text_of(data, size);
  const std::size_t newline = input.find('\n');
  if (newline == std::string::npos) return 0;
  std::istringstream header(input.substr(0, newline));
  std::string base, tip;
  header >> base >> tip;
  const std::string xml = input.substr(newline + 1);
  exercise<hitrack::NativeModel>(xml, base, tip);
  exercise<hitrack::KdlModel>(xml, base, tip);
  return 0;
}
