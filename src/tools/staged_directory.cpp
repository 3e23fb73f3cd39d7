#include "hitrack/tools/staged_directory.hpp"

#include <unistd.h>

#include <stdexcept>
#include <system_error>

namespace hitrack {

namespace fs = std::filesystem;

namespace {
// A sibling of `target` that does not exist yet: ".<name>.<tag>-<pid>-<k>".
fs::path fresh_sibling(const fs::path& target, const std::string& tag) {
  const fs::path parent = target.parent_path().empty() ? fs::path(".") : target.parent_path();
  const std::string stem =
      "." + target.filename().string() + "." + tag + "-" + std::to_string(::getpid()) + "-";
  for (int k = 0;; ++k) {
    fs::path candidate = parent / (stem + std::to_string(k));
    std::error_code ec;
    if (!fs::exists(candidate, ec)) return candidate;
  }
}
}  // namespace

void StagedDirectory::check_replaceable(const fs::path& target, const std::string& marker_file) {
  std::error_code ec;
  if (!fs::exists(target, ec)) return;
  if (!fs::is_directory(target, ec))
    throw std::runtime_error("the output path '" + target.string() +
                             "' exists and is not a folder");
  if (fs::is_empty(target, ec) || fs::exists(target / marker_file, ec)) return;
  throw std::runtime_error("the output folder '" + target.string() +
                           "' exists and does not look like an earlier result (it has no " +
                           marker_file + "); choose another folder or remove it");
}

StagedDirectory::StagedDirectory(fs::path target, std::string marker_file)
    : target_(std::move(target)), marker_(std::move(marker_file)) {
  // "out/", "./out" and "." all name a folder with a parent to stage next to
  target_ = fs::absolute(target_).lexically_normal();
  if (target_.filename().empty()) target_ = target_.parent_path();
  check_replaceable(target_, marker_);
  std::error_code ec;
  const fs::path parent = target_.parent_path();
  if (!parent.empty()) fs::create_directories(parent, ec);
  if (ec)
    throw std::runtime_error("cannot create the folder '" + parent.string() + "': " + ec.message());
  staging_ = fresh_sibling(target_, "partial");
  if (!fs::create_directory(staging_, ec) || ec)
    throw std::runtime_error("cannot create the folder '" + staging_.string() +
                             "': " + (ec ? ec.message() : std::string("it exists")));
}

StagedDirectory::~StagedDirectory() {
  if (committed_) return;
  std::error_code ec;
  fs::remove_all(staging_, ec);
}

void StagedDirectory::commit() {
  if (committed_) return;
  std::error_code ec;
  fs::path previous;
  if (fs::exists(target_, ec)) {
    // move the earlier result aside first, so that the rename below is one
    // atomic step and a failure can put it back
    previous = fresh_sibling(target_, "previous");
    fs::rename(target_, previous, ec);
    if (ec) throw std::runtime_error("cannot replace '" + target_.string() + "': " + ec.message());
  }
  fs::rename(staging_, target_, ec);
  if (ec) {
    std::error_code restore;
    if (!previous.empty()) fs::rename(previous, target_, restore);
    throw std::runtime_error("cannot move the results to '" + target_.string() +
                             "': " + ec.message());
  }
  committed_ = true;
  if (!previous.empty()) fs::remove_all(previous, ec);
}

}  // namespace hitrack
