// The one file reader of the library (common/text_file.hpp): what it refuses.

#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "hitrack/common/text_file.hpp"
#include "hitrack/io/scenario.hpp"

namespace {

using hitrack::read_text_file;
using hitrack::TextFileError;

TEST(TextFile, ReadsARegularFile) {
  const std::string text =
      read_text_file(std::string(HITRACK_SOURCE_DIR) + "/robots/planar2r.urdf");
  EXPECT_NE(text.find("<robot"), std::string::npos);
}

// A device or a folder is refused before it is read: /dev/zero would be read
// forever, a FIFO would block.
TEST(TextFile, RefusesDevicesAndFolders) {
  for (const char* path : {"/dev/zero", "/dev/null", "/tmp"}) {
    try {
      read_text_file(path, "the URDF file");
      ADD_FAILURE() << path << " was read";
    } catch (const TextFileError& e) {
      EXPECT_EQ(e.reason(), "not a regular file") << path;
      EXPECT_EQ(std::string(e.what()),
                std::string(path) + ": cannot open the URDF file (not a regular file)");
    }
  }
  EXPECT_THROW(read_text_file("/no/such/file"), TextFileError);
}

// ... so that a scenario naming a device as its robot fails at once, with the key
TEST(TextFile, AScenarioNamingADeviceFailsWithItsKey) {
  try {
    hitrack::parse_scenario("robot: {urdf: /dev/zero, base: base, tip: ee}\n");
    ADD_FAILURE() << "loaded";
  } catch (const hitrack::ScenarioError& e) {
    EXPECT_EQ(e.key_path(), "robot.urdf") << e.what();
    EXPECT_NE(e.message().find("not a regular file"), std::string::npos) << e.what();
  }
}

}  // namespace
