// Drives a Simulation to its duration: samples at the scene's period, hands each sample to a sink
// (the CSV log), keeps the per-agent summary, stops on request or on divergence.
#ifndef FLOTILLA_RUNNER_H_
#define FLOTILLA_RUNNER_H_

#include <atomic>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "flotilla/hash.h"
#include "flotilla/output_file.h"
#include "flotilla/simulation.h"

namespace flotilla {

struct AgentSummary {
  std::string name;
  Role role = Role::kFollower;
  double final_error = 0, max_error = 0;
  std::optional<double> settle_time_01, settle_time_001;  // stays below 0.1 m / 0.01 m from then on
  double peak_F = 0, peak_T = 0, peak_sway = 0;           // over the samples
  std::optional<double> gamma_final, gamma_max;           // a follower's switching gain, when its law has one
  double saturated_F = 0, saturated_T = 0;                 // fraction of the samples at an actuator limit
  double filtered = 0, max_slack = 0;  // fraction of the samples the safety filter changed its command, its largest slack
  // ∫|e| dt and ∫e² dt over the samples (trapezoids), the RMS error from the settling time on
  double iae = 0, ise = 0, rms_settled = 0;
  // over every step (its first stage's input, held for the step): ∫|F|, ∫|T|, ∫F², ∫T² dt, peaks
  double effort_F = 0, effort_T = 0, effort_F2 = 0, effort_T2 = 0, step_peak_F = 0, step_peak_T = 0;
  std::vector<std::optional<double>> settle_times;  // for RunResult::settle_thresholds, in order
};

// The closest two vessels' centres came over the samples.
struct ClosestApproach {
  double distance = std::numeric_limits<double>::infinity(), time = 0;
  int a = -1, b = -1;  // agents
};

// One contact of two hulls: their footprints overlapping from `start` (the first step or sample
// that saw it) to `end` (the first that saw them apart; NaN: still in contact at the run's end).
struct CollisionEvent {
  int a = -1, b = -1;  // agents, a < b; b = agents + k: the scene's obstacle k
  double start = 0, end = 0;
  double deepest = 0, deepest_time = 0;  // m: the largest overlap seen, and when
  bool operator==(const CollisionEvent& o) const;
};

// What the footprints did over a run (the scene's flotilla/collision_check, flotilla/near_miss).
// One encounter: a pair within the near-miss band from `start` to `end` (NaN: still at the end),
// with its closest point of approach, the footprints' least separation (CPA), and when (TCPA).
struct Encounter {
  int a = -1, b = -1;  // as CollisionEvent's
  double start = 0, end = 0, cpa = 0, tcpa = 0;
  bool touched = false;
};

struct SafetyResult {
  std::vector<CollisionEvent> collisions;  // in the order they started
  long collision_count = 0;      // debounced: a pair's contact within kDebounce of its last one is the same collision
  double time_in_collision = 0;  // s in which some pair was in contact
  ClosestApproach closest;       // of two vessels' footprints (< 0: the deepest overlap), over every check
  ClosestApproach obstacle_clearance;  // of a vessel's footprint from an obstacle (b = agents + k)
  long near_misses = 0;          // encounters within the near-miss band that never touched
  std::vector<Encounter> encounters;  // those that ended, in the order they ended (the open ones: RunnerState)
  long obstacles = 0;            // the scene's, counted in b after the agents
  // s in which some footprint was closer than the run's safety distance to another or an obstacle
  double time_below_safety = 0;
  static constexpr double kDebounce = 3.0;  // s, as VRX scores collisions
};

struct RunResult {
  // kFailed: the run could not go on for a reason other than the dynamics (a write error, a
  // MuJoCo error, a replaced callback, a law that threw); the message says which and when
  // kCollided: two hulls, or a hull and an obstacle, touched under flotilla/on_collision stop
  enum class Status { kCompleted, kInterrupted, kDiverged, kFailed, kCollided };
  Status status = Status::kCompleted;
  std::string message;  // why it stopped early
  int signal = 0;       // what interrupted it
  double end_time = 0;
  long samples = 0;
  std::vector<AgentSummary> agents;
  // the formation's shape error (Formation::ShapeError, rad) at the last sample and its largest
  // value over the second half of the run (from duration / 2 on: after the transient)
  double shape_error_final = 0, shape_error_late_max = 0;
  double settling_time = 0;                // from which rms_settled counts (RunSettings)
  std::vector<double> settle_thresholds;   // of AgentSummary::settle_times
  ClosestApproach closest;
  SafetyResult safety;
};

// The closest pair of vessel centres in a sample (a sweep along x: n log n).
ClosestApproach ClosestPair(const std::vector<AgentSample>& samples);

// The footprints' least separations at a sample (< 0: the deepest overlap): between two vessels,
// and of a vessel from an obstacle (NaN without obstacles).
struct FleetSeparation {
  double vessels = std::numeric_limits<double>::quiet_NaN();
  double obstacles = std::numeric_limits<double>::quiet_NaN();
};

class SampleSink {
 public:
  virtual ~SampleSink() = default;
  virtual void Write(double t, const std::vector<AgentSample>& samples) = 0;
  // what the runner calls: the sample with the fleet's separations, for sinks that log them
  virtual void WriteWithSeparation(double t, const std::vector<AgentSample>& samples, const FleetSeparation&) { Write(t, samples); }
};

// Forwards each sample to several sinks.
class TeeSink final : public SampleSink {
 public:
  void Add(SampleSink* sink) { sinks_.push_back(sink); }
  void Write(double t, const std::vector<AgentSample>& samples) override {
    for (SampleSink* s : sinks_) s->Write(t, samples);
  }
  void WriteWithSeparation(double t, const std::vector<AgentSample>& samples, const FleetSeparation& separation) override {
    for (SampleSink* s : sinks_) s->WriteWithSeparation(t, samples, separation);
  }

 private:
  std::vector<SampleSink*> sinks_;
};

// x as printf's %.<precision>g writes it: the CSV's numbers (and the MCAP's, the same)
void AppendG(std::string* out, double x, int precision);

// trajectory.csv's rows of a sample, as the writer writes them (and CsvDigest hashes them)
class CsvRows {
 public:
  explicit CsvRows(const Scene& scene);
  void Format(double t, const std::vector<AgentSample>& samples, const FleetSeparation& separation, std::string* out);

 private:
  const Formation& formation_;
  bool actuated_ = false;  // F_saturated, T_saturated are 0 or 1, else empty
  std::vector<std::string> prefixes_;  // ",<agent>,<role>," per agent, quoted as needed
  Eigen::VectorXd hand_points_;
};

// What trajectory.csv of these samples would hold, by size and FNV-1a, without writing it (a
// summary made in memory, as Python's, records its CSV the same)
class CsvDigest final : public SampleSink {
 public:
  explicit CsvDigest(const Scene& scene);
  void Write(double t, const std::vector<AgentSample>& samples) override { WriteWithSeparation(t, samples, {}); }
  void WriteWithSeparation(double t, const std::vector<AgentSample>& samples, const FleetSeparation& separation) override;
  uint64_t bytes() const { return bytes_; }
  uint64_t fnv1a64() const { return hash_.value(); }

 private:
  CsvRows rows_;
  Fnv1a hash_;
  uint64_t bytes_ = 0;
  std::string buffer_;
};

// Writes trajectory.csv (RFC 4180) into a temporary file; Commit() puts it under its name, whole
// samples only. Without Commit() nothing appears. Throws OutputError naming the file.
class CsvTrajectoryWriter final : public SampleSink {
 public:
  CsvTrajectoryWriter(const std::string& path, const Scene& scene);
  // A checkpointed run's: written into `in_progress` (OutputFile's in-progress file), afresh when
  // `resume_bytes` < 0, else going on after that file's first `resume_bytes` bytes, of FNV-1a
  // `resume_fnv1a64` (the caller checks them first: CsvPrefixProblem)
  CsvTrajectoryWriter(const std::string& path, const Scene& scene, const std::string& in_progress, long long resume_bytes,
                      uint64_t resume_fnv1a64);
  // the separation columns empty
  void Write(double t, const std::vector<AgentSample>& samples) override { WriteWithSeparation(t, samples, {}); }
  void WriteWithSeparation(double t, const std::vector<AgentSample>& samples, const FleetSeparation& separation) override;
  void Close() { file_.Close(); }  // all written and closed; Commit() only renames
  void Commit() { file_.Commit(); }
  void Sync() { file_.Sync(); }    // on disk: what a checkpoint may count on
  void Keep() noexcept { file_.Keep(); }  // leave the in-progress file for a resume
  const std::string& path() const { return file_.path(); }
  const std::string& temporary_path() const { return file_.temporary_path(); }  // whole after Close()
  uint64_t bytes() const { return bytes_; }  // written so far, and their FNV-1a
  uint64_t fnv1a64() const { return hash_.value(); }

 private:
  void Put(std::string_view bytes);
  OutputFile file_;
  uint64_t bytes_ = 0;
  Fnv1a hash_;
  CsvRows rows_;
  std::string buffer_;
};

// Why the file at `path` does not begin with `bytes` bytes of FNV-1a `fnv1a64` (what a checkpoint
// counted on), or empty when it does; the file is only read (a regular file, not a link).
std::string CsvPrefixProblem(const std::string& path, uint64_t bytes, uint64_t fnv1a64);

// The shape error of the samples' hand points.
double ShapeErrorOf(const Formation& formation, const std::vector<AgentSample>& samples, Eigen::VectorXd* scratch);

// A CSV field: as it is, or quoted with doubled quotes when it holds a comma, quote or line break.
std::string CsvField(const std::string& text);

// two footprints within the near-miss band, and whether they have touched since they came in
struct NearEncounter {
  int a = -1, b = -1;
  bool touched = false;
  double start = 0, cpa = 0, tcpa = 0;  // Encounter's, so far
  bool operator==(const NearEncounter& o) const {
    return a == o.a && b == o.b && touched == o.touched && start == o.start && cpa == o.cpa && tcpa == o.tcpa;
  }
};

// The runner's own state between two steps: the step count and everything the summary
// accumulates, before RunSimulation turns it into a RunResult. With the simulation's state it is
// the whole state of a run (checkpoint.h): a run resumed from both goes on exactly as it would have.
struct RunnerState {
  long step = 0;  // steps done
  RunResult result;  // accumulating: sums, peaks and counts; the fractions and settle times come at the end
  double late_from = 0;  // the shape error's "second half" starts here (duration / 2 of the first run)
  std::vector<double> last_above_01, last_above_001, previous_error, settled_squares;
  std::vector<std::vector<double>> last_above_threshold;
  double previous_t = 0, next_progress = 0, next_checkpoint = 0;
  long settled_samples = 0;
  // the pairs in contact now (indices into result.safety.collisions), and the pairs within the
  // near-miss band now with whether they touched during this encounter
  std::vector<int> open_collisions;
  std::vector<NearEncounter> near;
};

struct RunOptions {
  const std::atomic<int>* stop = nullptr;             // non-zero ends the run early (a signal)
  std::function<void(double t, double end)> progress;  // called every simulated half second
  std::function<void(const Simulation&)> after_sample;  // e.g. the video renderer
  // Checkpoints: every `checkpoint_every` simulated seconds (at the first step at or after each
  // multiple, after its sample), when the run stops early, and at its end, `checkpoint` gets the
  // simulation and the runner's state. An exception from it ends the run as failed.
  double checkpoint_every = 0;
  std::function<void(const Simulation&, const RunnerState&)> checkpoint;
  // go on from this runner state (the simulation already set to the matching state) instead of
  // from t = 0; its settling time and windows stay the first run's
  const RunnerState* resume = nullptr;
};

// Steps two simulations of the same scene side by side for `steps` steps and returns each agent's
// largest hand-point distance between them (what `flotilla compare` reports). A divergence is
// rethrown with the simulation's name in front. `stop`, asked every 100 steps, ends it early
// with a std::runtime_error when it returns true.
std::vector<double> LargestHandPointDeviation(Simulation& a, Simulation& b, long steps, const std::string& a_name = "MuJoCo",
                                              const std::string& b_name = "analytic model",
                                              const std::function<bool()>& stop = {});

// "completed", "interrupted", "diverged", "failed", "collided"
const char* ToString(RunResult::Status status);

// Runs to the settings' duration. Outcomes are statuses, not exceptions: a divergence or any
// failure while stepping, sampling or writing ends the run with what was sampled until then.
RunResult RunSimulation(Simulation& simulation, const Scene& scene, const RunSettings& settings,
                        SampleSink* sink, const RunOptions& options = {});

}  // namespace flotilla

#endif  // FLOTILLA_RUNNER_H_
