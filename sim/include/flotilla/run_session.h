// One run as every front end starts it (the command line's `run`, Python's Scene.run, a study's
// runs): its settings (given, or a checkpoint's to go on from), the simulation built and set to the
// checkpoint's state, the runner with its sinks, its checkpoints, and its output files finished
// and committed in one order (RunOutputs). Which files, and what is kept of an interrupted run, is
// the front end's (the command line's directory, Python's record, a study's saved runs).
#ifndef FLOTILLA_RUN_SESSION_H_
#define FLOTILLA_RUN_SESSION_H_

#include <exception>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "flotilla/checkpoint.h"
#include "flotilla/runner.h"

namespace flotilla {

// The settings to go on from `checkpoint` with: its own, the duration changed when given (to
// extend the run: not before the checkpoint's time). Throws CheckpointError naming `name` when it
// does not fit the scene, std::invalid_argument starting with `duration_label` for a duration
// before it, and what CheckRunSettings throws (the settings as a whole, the law and its gains).
RunSettings ResumedSettings(const Checkpoint& checkpoint, const Scene& scene, const std::string& name,
                            std::optional<double> duration, const std::string& duration_label);

// The checkpoint of a run of `scene` before any state is in it: the scene as the user named it
// (a relative path is from the working directory, which it records) and its hash, the settings,
// the interval, whether the scene's libraries were allowed. A resumed run's (`resumed`) keeps
// the first run's scene path, working directory and interval.
Checkpoint CheckpointHeader(const Scene& scene, const std::string& scene_as_named, const RunSettings& settings, double every,
                            bool allow_scene_libraries, const Checkpoint* resumed = nullptr);

// A run's simulation and runner. Built first (so that a front end has it refused before it
// changes any file), then executed once.
class RunSession {
 public:
  // the simulation of `scene` with `settings`, set to `resume`'s state when given: a state that
  // does not fit is a CheckpointError naming `resume_name`
  RunSession(const Scene& scene, const RunSettings& settings, const Checkpoint* resume = nullptr,
             const std::string& resume_name = "");

  // each checkpoint (RunOptions::checkpoint_every): `header` with the simulation's and the
  // runner's state put in it
  void SetCheckpoints(Checkpoint header, std::function<void(Checkpoint&)> write);

  // runs to the settings' duration into `sink`; `options`' checkpoint and resume are the session's
  RunResult Execute(SampleSink* sink, RunOptions options);

 private:
  const Scene& scene_;
  RunSettings settings_;
  const Checkpoint* resume_;
  std::unique_ptr<Simulation> simulation_;
  Checkpoint header_;
  std::function<void(Checkpoint&)> write_;
};

// The files of one run, each written into a temporary file of its own and put under its name only
// when the run is done with it, all in the order added: the last (a summary) says all are there.
// A sink's OutputError is kept (write_failure): the run's outcome is then not known.
class RunOutputs final : public SampleSink {
 public:
  struct Output {
    SampleSink* sink = nullptr;    // fed each sample; none: made from the others after the run
    std::function<void()> finish;  // all written, synced and closed (a full disk shows here)
    std::function<void()> commit;  // under its name
    bool kept_when_stopped = false;  // a diverged or interrupted run's too (whole samples up to then)
    std::string while_finishing;     // what a stop while it is finished interrupts, for messages
  };
  void Add(Output output);
  void Write(double t, const std::vector<AgentSample>& samples) override { WriteWithSeparation(t, samples, {}); }
  void WriteWithSeparation(double t, const std::vector<AgentSample>& samples, const FleetSeparation& separation) override;

  // Finishes each output in order, asking `stop` before the first and after each: the
  // while_finishing words of the one it stopped at, or empty when all are finished.
  std::string Finish(const std::function<bool()>& stop);
  // each output under its name, in order; `stopped`: only those kept when the run stopped early
  void Commit(bool stopped = false);

  const std::exception_ptr& write_failure() const { return write_failure_; }

 private:
  std::vector<Output> outputs_;
  std::exception_ptr write_failure_;
};

}  // namespace flotilla

#endif  // FLOTILLA_RUN_SESSION_H_
