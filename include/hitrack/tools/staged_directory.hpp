#pragma once
// An output folder that appears complete or not at all: files are written into
// a temporary sibling folder (same parent, so the final rename is atomic on one
// file system) and commit() moves it into place. A folder left behind by an
// interrupted run is never mistaken for a result.

#include <filesystem>
#include <string>

namespace hitrack {

class StagedDirectory {
 public:
  /// Creates target's parent if needed and an empty staging folder next to
  /// target. Throws std::runtime_error if target cannot be replaced (see
  /// check_replaceable) or the folders cannot be created.
  StagedDirectory(std::filesystem::path target, std::string marker_file);
  /// Removes the staging folder unless committed.
  ~StagedDirectory();
  StagedDirectory(const StagedDirectory&) = delete;
  StagedDirectory& operator=(const StagedDirectory&) = delete;

  const std::filesystem::path& staging() const { return staging_; }
  const std::filesystem::path& target() const { return target_; }
  /// Replaces target by the staging folder (an existing target is removed).
  void commit();

  /// Throws std::runtime_error unless `target` does not exist, is an empty
  /// folder, or is a folder containing `marker_file` (an earlier result), so
  /// that a mistyped --out never deletes unrelated files.
  static void check_replaceable(const std::filesystem::path& target,
                                const std::string& marker_file);

 private:
  std::filesystem::path target_, staging_;
  std::string marker_;
  bool committed_ = false;
};

}  // namespace hitrack
