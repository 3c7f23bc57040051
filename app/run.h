// `flotilla run` and `flotilla compare`.
#ifndef FLOTILLA_APP_RUN_H_
#define FLOTILLA_APP_RUN_H_

#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "flotilla/render_api.h"
#include "flotilla/runner.h"
#include "flotilla/summary.h"

namespace flotilla {

// What a command's exit status says; a signal ends a run with 128 + its number.
namespace exit_status {
constexpr int kCompleted = 0;
constexpr int kFailed = 1;    // bad scene or option, I/O, MuJoCo, a replaced callback; compare: disagreement
constexpr int kStrict = 2;    // check --strict: a guarantee does not hold
constexpr int kDiverged = 3;  // a vessel's state left the physical range (time and vessel named)
constexpr int kCollided = 4;  // flotilla/on_collision stop: two hulls, or a hull and an obstacle, touched
constexpr int kSignal = 128;  // + the signal's number
}  // namespace exit_status

// the command line's overrides of a scene's settings: one option per run setting of the schema
// (settings.h), as given
struct Overrides {
  std::map<std::string, std::optional<std::string>> values;  // by setting name: the option's text
  std::map<std::string, bool> flags;                         // by setting name: the flag was given
  std::vector<std::string> gains;                            // "NAME=VALUE", the law's gains by name
  bool given(const std::string& name) const;                 // the setting's option was on the command line
  std::optional<std::string> value(const std::string& name) const;
};
RunSettings ApplyOverrides(const Scene& scene, const Overrides& overrides);

struct RunCommand {
  std::string scene;
  LoadOptions load;
  std::string out;
  Overrides overrides;
  bool video = false;
  bool mcap = false;  // DIR/run.mcap (mcap_sink.h)
  bool replay = true;  // DIR/replay.html (replay.h)
  bool plots = true;
  std::vector<std::string> figure_formats = {"png"};  // ParseFigureFormats'
  VideoSettings video_settings;
  std::string raise_after_simulation;  // tests only: INT, TERM or HUP raised when the loop ends
  // DIR/checkpoint.bin every this many simulated seconds (0: none), at a stop and at the end
  double checkpoint_every = 0;
  // a run directory with a checkpoint.bin to go on from (scene, out and settings are its own;
  // overrides.duration may extend it)
  std::string resume;
};
int Run(const RunCommand& command);

// `flotilla settings [--json]`: the run settings' schema (settings.h)
int PrintSettings(bool json);
// every registered law (or the one named): its family, what it measures, its frame, its invariances, its gains
int PrintLawInfo(const std::string& name, bool json);

// `flotilla plot DIR...`: one run's figures again (into DIR, or `out`), or several runs' error
// curves on one figure (into `out`, else the current directory)
struct PlotCommand {
  std::vector<std::string> dirs;
  std::string out;
  std::string formats = "png";
};
int Plot(const PlotCommand& command);

// `flotilla replay DIR`: DIR/replay.html from a finished run's files; `flotilla export DIR
// --mcap`: DIR/run.mcap from them. The scene is the one the summary names (or `scene`), checked
// to be that file as it was.
struct RunFilesCommand {
  std::string dir, scene;
  LoadOptions load;
  bool mcap = false;
};
int Replay(const RunFilesCommand& command);
int Export(const RunFilesCommand& command);

struct CompareCommand {
  std::string scene;
  LoadOptions load;
  Overrides overrides;
  double tolerance = 1e-4;
  bool json = false;
};
int Compare(const CompareCommand& command);

// `flotilla sweep`: a study (flotilla/study.h) into a directory, resumable, over threads and,
// under mpirun, over processes
struct SweepCommand {
  std::string study, out;
  LoadOptions load;
  int threads = 1, rank0_threads = -1;
  std::string runs;                 // "FIRST:END": a part of the study
  std::vector<std::string> merge;   // parts' directories to take in
  bool restart = false, plots = true;
  bool instant = false;  // benchmarks only: runs that simulate nothing
};
int Sweep(const SweepCommand& command);



}  // namespace flotilla

#endif  // FLOTILLA_APP_RUN_H_
