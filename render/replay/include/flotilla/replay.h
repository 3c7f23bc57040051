// replay.html: a finished run as one self-contained page that opens from disk, offline (the page
// itself is web/src/replay, bundled at build time). The run's samples are read back from its
// trajectory.csv, strictly (trajectory_reader.h), and embedded as float32 arrays in base64; the
// hulls and obstacles come from its scene, the rest from its summary. No MuJoCo, no OpenGL.
#ifndef FLOTILLA_REPLAY_H_
#define FLOTILLA_REPLAY_H_

#include <cstddef>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>

#include <nlohmann/json.hpp>

#include "flotilla/output_file.h"
#include "flotilla/scene.h"
#include "flotilla/trajectory_reader.h"

namespace flotilla {

// a run's files that cannot make a true replay: the message names the file and what is wrong
class ReplayError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The values a page holds at most (per-agent channels × agents × samples): past this the samples
// are thinned evenly (the last kept) and the page says so; below it every sample is kept.
constexpr size_t kReplayMaxValues = size_t{40} << 20;

struct ReplayOptions {
  std::string title;                       // the page's heading (default: the scene's file name)
  size_t max_values = kReplayMaxValues;
  std::string summary_name;                // what messages call the summary (its path; default "the run's summary")
};

// Reads the run's samples from `csv_path` and hands each, with its index and the run's sample
// count, to `each`, having checked them against the summary and the scene: the agents, every
// sample at the time the runner took it (every sample period from 0, and the run's end), all of
// them, and the file's size and FNV-1a where the summary records them. Returns the count.
// Throws ReplayError naming the file, the line or the sample.
long ReadRunSamples(const Scene& scene, const nlohmann::json& summary, const std::string& csv_path,
                    const std::function<void(const TrajectorySample&, long index, long count)>& each,
                    const std::string& summary_name = "the run's summary");

// Writes the replay of the run whose samples are `csv_path` and whose summary is `summary` (as
// `flotilla run` writes them) into an OutputFile for `path`, closed, not committed: the caller
// commits it with the run's other outputs. Throws ReplayError when the CSV is not all of that
// run (cut off, another run's, edited) or the summary is not the scene's; OutputError on a write.
std::unique_ptr<OutputFile> WriteReplay(const std::string& path, const Scene& scene, const nlohmann::json& summary,
                                        const std::string& csv_path, const ReplayOptions& options = {});

// A run directory's: DIR/summary.json and DIR/trajectory.csv with the scene the summary names
// (relative to the current directory, or `scene_path` when given), which must be that file as
// it was (the summary's FNV-1a). Throws ReplayError naming what is missing or wrong.
struct RunFiles {
  nlohmann::json summary;
  std::string csv_path, summary_path;
  std::unique_ptr<Scene> scene;
};
RunFiles ReadRunFiles(const std::string& dir, const std::string& scene_path, const LoadOptions& load);


}  // namespace flotilla

#endif  // FLOTILLA_REPLAY_H_
