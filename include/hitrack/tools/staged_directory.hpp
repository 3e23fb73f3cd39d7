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
  /// target.
  /// @param target       the folder the result goes to (made absolute).
  /// @param marker_file  a file every earlier result has (e.g. "summary.json").
  /// @throws std::runtime_error if target cannot be replaced (see
  ///         check_replaceable) or the folders cannot be created.
  /// @setup
  StagedDirectory(std::filesystem::path target, std::string marker_file);
  /// Removes the staging folder unless committed.
  ~StagedDirectory();
  StagedDirectory(const StagedDirectory&) = delete;
  StagedDirectory& operator=(const StagedDirectory&) = delete;

  const std::filesystem::path& staging() const { return staging_; }
  const std::filesystem::path& target() const { return target_; }
  /// Replaces target by the staging folder (an existing target is removed); a
  /// no-op after the first success.
  /// @throws std::runtime_error if the folders cannot be renamed (an earlier
  ///         target is put back).
  /// @setup
  void commit();

  /// Checks that `target` may be replaced: it does not exist, is an empty
  /// folder, or is a folder containing `marker_file` (an earlier result), so
  /// that a mistyped --out never deletes unrelated files.
  /// @param target       the output folder.
  /// @param marker_file  the file an earlier result has.
  /// @throws std::runtime_error otherwise.
  /// @setup
  static void check_replaceable(const std::filesystem::path& target,
                                const std::string& marker_file);

 private:
  std::filesystem::path target_, staging_;
  std::string marker_;
  bool committed_ = false;
};

}  // namespace hitrack
