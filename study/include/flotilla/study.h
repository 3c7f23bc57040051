// Studies: many runs of one scene, with parameters varied on a grid or drawn at random, each
// run's metrics one row of a table. The study file (JSON) is documented in the README
// ("Studies"); Study::Load validates all of it before any run. Run i's parameters depend only on
// the study and i, so a study's table is the same on any number of threads or processes.
#ifndef FLOTILLA_STUDY_H_
#define FLOTILLA_STUDY_H_

#include <atomic>
#include <cstdint>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "flotilla/runner.h"
#include "flotilla/scene.h"
#include "flotilla/simulation.h"

namespace flotilla {

class StudyError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A parameter's value: a number, several numbers (a vector scene key), a text or a truth value.
struct ParameterValue {
  enum class Kind { kNumber, kNumbers, kText, kBool, kInteger };
  Kind kind = Kind::kNumber;
  std::vector<double> numbers;  // one for kNumber
  uint64_t integer = 0;         // a seed, exactly
  std::string text;
  bool truth = false;
};

// What a parameter addresses: a run setting (law, gamma, gain/<name>, boundary_layer, dt, seed,
// disturbances) or a scene key (a custom numeric or text of the scene: flotilla/..., <vessel>/...).
struct Parameter {
  std::string name;
  std::string entry;  // where the study gives it, for messages: "grid[1]", "random[0]"
  bool scene_key = false;
  // a grid's values, or a distribution: uniform, normal, log-uniform (numbers, element-wise), choice
  std::vector<ParameterValue> values;
  std::string distribution;  // "" for a grid parameter
  std::vector<double> low, high, mean, std;
};

struct StudyRun {
  long index = 0;
  std::vector<ParameterValue> values;  // one per Study::parameters(), in order
};

// A row of the results table: the run's index, its parameters, its metrics and its outcome.
struct StudyRow {
  enum Outcome { kCompleted = 0, kDiverged = 1, kFailed = 2, kInterrupted = 3, kCollided = 4 };
  long index = 0;
  Outcome outcome = kCompleted;
  std::string text;  // the CSV line, with its '\n'
};

class Study {
 public:
  // Reads and validates the study at `path`: JSON, the base scene (relative to the study file),
  // every parameter's name and values (each tried on the scene), the metrics, the sample count.
  // Throws StudyError naming the file and the entry. `options` go to every load of the scene.
  static Study Load(const std::string& path, const LoadOptions& options = {});

  const std::string& path() const { return path_; }
  const std::string& scene_path() const { return scene_path_; }
  const Scene& base_scene() const { return *base_scene_; }
  long run_count() const { return runs_; }
  long grid_points() const { return grid_points_; }
  long samples() const { return samples_; }
  const std::vector<Parameter>& parameters() const { return parameters_; }
  const std::vector<std::string>& metrics() const { return metrics_; }
  // every run's duration: the study's, else each run's scene's
  double duration() const { return duration_.value_or(base_scene_->duration()); }
  // the environment seed of run i when the study varies it (vary_seed), a results.csv column then
  bool varies_seed() const { return vary_seed_; }
  uint64_t RunSeed(long index) const;
  // the fields of a row before its outcome: index, parameters, the run's seed (vary_seed), metrics
  size_t fields_before_outcome() const { return 1 + parameters_.size() + (vary_seed_ ? 1 : 0) + metrics_.size(); }
  uint64_t seed() const { return seed_; }
  // an FNV-1a hash of the study's content, the base scene file and its compiled model (so its
  // included files too): a results directory is for one
  const std::string& fingerprint() const { return fingerprint_; }
  const std::string& text() const { return text_; }  // the study file as read
  const std::vector<long>& save_csv() const { return save_csv_; }
  const std::vector<long>& save_video() const { return save_video_; }
  double converged_below() const { return converged_below_; }

  // run i's parameters and settings (0 <= i < run_count())
  StudyRun Run(long index) const;
  // the header of the results table, and run i's row (it simulates; never throws: a failure is
  // the row's outcome). `save_dir`, when not empty, receives the run's trajectory.csv / video.mp4.
  std::string Header() const;
  // `stop` (a signal) ends the run as kInterrupted
  StudyRow Execute(long index, const std::string& save_dir = "", bool instant = false,
                   const std::atomic<int>* stop = nullptr) const;

 private:
  Study() = default;
  std::string path_, scene_path_, text_, fingerprint_;
  LoadOptions load_options_;
  std::shared_ptr<const Scene> base_scene_;
  RunSettings base_settings_;
  CustomValues base_values_;                                             // the study's fixed scene keys
  std::vector<std::pair<std::string, ParameterValue>> base_run_values_;  // and run settings
  std::vector<Parameter> parameters_;  // the grid's first, then the random ones
  size_t grid_parameters_ = 0;
  std::vector<std::string> metrics_;
  std::vector<long> save_csv_, save_video_;
  long runs_ = 0, grid_points_ = 1, samples_ = 1;
  std::optional<double> duration_;
  uint64_t seed_ = 1;
  bool vary_seed_ = false;
  double converged_below_ = 0.01;
};

// Every metric a study may keep, in the table's order.
const std::vector<std::string>& StudyMetricNames();

// The metrics of one finished run, by StudyMetricNames() (NaN where a metric has no value, e.g. a
// settle time never reached).
std::vector<double> StudyMetrics(const RunResult& result, double converged_below);

}  // namespace flotilla

#endif  // FLOTILLA_STUDY_H_
