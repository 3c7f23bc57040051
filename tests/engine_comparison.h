// For the tests that link flotilla_sim: a scene on a MuJoCo engine against the analytic model.
#ifndef FLOTILLA_TESTS_ENGINE_COMPARISON_H_
#define FLOTILLA_TESTS_ENGINE_COMPARISON_H_

#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

#include "flotilla/runner.h"
#include "flotilla/simulation.h"

namespace flotilla::testing {

// The largest hand-point distance between `settings.engine` and the analytic model over the
// settings' duration, printed with `what`, the law and the engine.
inline double MujocoAgainstAnalytic(const Scene& scene, const RunSettings& settings, const std::string& what) {
  auto mujoco = MakeSimulation(scene, settings);
  auto analytic = MakeAnalyticSimulation(scene, settings);
  const std::vector<double> deviation = LargestHandPointDeviation(*mujoco, *analytic, StepCount(settings));
  const double worst = *std::max_element(deviation.begin(), deviation.end());
  std::printf("%s, %s, %s engine: MuJoCo vs analytic %.2e m over %g s\n", what.c_str(), settings.law.c_str(),
              settings.engine == RunSettings::Engine::kSingleModel ? "single" : "vessels", worst, settings.duration);
  return worst;
}

// The same on both MuJoCo engines and with both of the paper's laws (or `laws`).
inline double WorstOnEveryEngine(const Scene& scene, RunSettings settings, const std::string& what,
                                 const std::vector<std::string>& laws = {"velocity", "no-velocity"}) {
  double worst = 0;
  for (const std::string& law : laws) {
    for (const auto engine : {RunSettings::Engine::kVesselModels, RunSettings::Engine::kSingleModel}) {
      settings.law = law;
      settings.engine = engine;
      worst = std::max(worst, MujocoAgainstAnalytic(scene, settings, what));
    }
  }
  return worst;
}

}  // namespace flotilla::testing

#endif  // FLOTILLA_TESTS_ENGINE_COMPARISON_H_
