#include "hitrack/study/trial_pool.hpp"

#include "hitrack/common/text_file.hpp"

#include <algorithm>
#include <atomic>
#include <exception>
#include <filesystem>
#include <functional>
#include <mutex>
#include <thread>

namespace hitrack {

std::string scenario_text(const std::string& path, const ScenarioOverrides& overrides) {
  std::string text;
  try {
    text = read_text_file(path, "the scenario");
  } catch (const TextFileError& e) {
    throw ScenarioError(path, "", "cannot read the file: " + e.reason());
  }
  return apply_overrides(text, overrides);
}

Scenario load_with_overrides(const std::string& path, const ScenarioOverrides& overrides) {
  if (overrides.empty()) return load_scenario(path);
  const std::filesystem::path directory = std::filesystem::path(path).parent_path();
  return parse_scenario(scenario_text(path, overrides), path,
                        directory.empty() ? "." : directory.string());
}

std::vector<TrialResult> run_trials(const std::string& scenario_path,
                                    const ScenarioOverrides& overrides,
                                    const std::vector<TrialSpec>& specs,
                                    const TrialCriteria& criteria, int workers,
                                    const TrialProgress& progress) {
  std::vector<TrialResult> results(specs.size());
  if (specs.empty()) return results;
  const int threads = std::max(1, std::min<int>(workers, static_cast<int>(specs.size())));
  // one Scenario per worker, loaded here, one after the other (loading builds
  // a trial plant, which must not run concurrently with another build)
  std::vector<Scenario> scenarios;
  for (int w = 0; w < threads; ++w)
    scenarios.push_back(load_with_overrides(scenario_path, overrides));
  std::atomic<std::size_t> next{0};
  std::size_t done = 0;
  std::mutex report;
  std::exception_ptr failure;

  auto work = [&](const Scenario& scenario) {
    try {
      for (std::size_t i = next++; i < specs.size(); i = next++) {
        results[i] = run_trial(scenario, specs[i], criteria);
        std::lock_guard<std::mutex> lock(report);
        ++done;
        if (progress) progress(done, specs.size());
      }
    } catch (...) {
      std::lock_guard<std::mutex> lock(report);
      if (!failure) failure = std::current_exception();
      next = specs.size();  // the others stop after their current trial
    }
  };
  std::vector<std::thread> pool;
  for (int w = 1; w < threads; ++w) pool.emplace_back(work, std::cref(scenarios[w]));
  work(scenarios[0]);
  for (std::thread& t : pool) t.join();
  if (failure) std::rethrow_exception(failure);
  return results;
}

}  // namespace hitrack
