// What a run and a comparison report as JSON: summary.json (the settings that shaped the run and
// every agent's and the fleet's metrics) and `compare --json`. Shared by the command line, Python
// and studies, so that each writes the same bytes.
#ifndef FLOTILLA_SUMMARY_H_
#define FLOTILLA_SUMMARY_H_

#include <functional>
#include <string>

#include <nlohmann/json.hpp>

#include "flotilla/runner.h"

namespace flotilla {

// each run setting by its schema name, as the run uses it (RunSettingSchema's get): null, a
// number, an integer, true/false, a text, or the gains by name
nlohmann::json RunSettingsJson(const Scene& scene, const RunSettings& settings);
// the scene's leader groups: each one's name, v0 and leaders' names
nlohmann::json LeaderGroupsJson(const Scene& scene);

// every setting that shaped a run, with the gains as used (γ after an override); `duration` as
// simulated; `scene_name`: what it calls the scene (default: its path as loaded)
nlohmann::json SettingsJson(const Scene& scene, const RunSettings& settings, double duration, const std::string& scene_name = "");

// summary.json
nlohmann::json SummaryJson(const Scene& scene, const RunSettings& settings, const RunResult& result,
                           const std::string& scene_name = "");

// summary.json's "trajectory": the CSV it describes, by size and FNV-1a, which a reader of the
// run's files checks (a truncated, edited or other run's CSV beside the summary is refused)
nlohmann::json TrajectoryFileJson(uint64_t bytes, uint64_t fnv1a64);

// whether the run got as far as the second half it judges the shape by
bool ReachedSecondHalf(const RunResult& r, const RunSettings& s);

// what `compare --json` prints: the settings, each agent's largest deviation, and whether all are
// within the tolerance (a divergence is thrown, naming the scene); `stop` as
// LargestHandPointDeviation's
nlohmann::json CompareJson(const Scene& scene, const RunSettings& settings, double tolerance,
                           const std::function<bool()>& stop = {});

}  // namespace flotilla

#endif  // FLOTILLA_SUMMARY_H_
