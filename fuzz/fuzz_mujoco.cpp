// libFuzzer target: MuJoCo's model loading from fuzzed URDF text, as
// MujocoPlant does it (the adjustments of mujoco_model.hpp, then MuJoCo's
// compiler), with the options taken from the first byte. Rejections must be
// exceptions with a message; MuJoCo's own errors must not end the process.
#include <cstdint>
#include <string>

#include "../src/sim/mujoco_loader.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  hitrack::MujocoOptions options;
  options.contacts = data[0] & 1;
  options.joint_limits = data[0] & 2;
  options.joint_dynamics = data[0] & 4;
  const std::string xml = hitrack::fuzz::text_of(data + 1, size - 1);
  try {
    const auto loaded = hitrack::detail::load_urdf_text(
        xml, (hitrack::fuzz::sandbox() / "robots" / "fuzz.urdf").string(), options);
  } catch (const std::exception&) {
    // rejected with a message
  }
  return 0;
}
