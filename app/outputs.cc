// `flotilla replay DIR` and `flotilla export DIR --mcap`: outputs made again from a finished
// run's own files, as `flotilla run` makes them.
#include <cstdio>
#include <filesystem>

#include "flotilla/mcap_sink.h"
#include "flotilla/output_file.h"
#include "flotilla/replay.h"
#include "flotilla/trajectory_reader.h"
#include "run.h"

namespace flotilla {
namespace {

// DIR's files, with the directory locked against a run starting there meanwhile
struct LockedRun {
  std::unique_ptr<OutputDirectory> lock;
  RunFiles files;
};

LockedRun Open(const RunFilesCommand& command) {
  std::error_code ec;
  if (!std::filesystem::is_directory(command.dir, ec)) ReadRunFiles(command.dir, command.scene, command.load);  // says why
  LockedRun run;
  run.lock = std::make_unique<OutputDirectory>(command.dir);
  run.files = ReadRunFiles(command.dir, command.scene, command.load);
  return run;
}

}  // namespace

int Replay(const RunFilesCommand& command) {
  LockedRun run = Open(command);
  std::unique_ptr<OutputFile> page = WriteReplay(run.lock->File("replay.html"), *run.files.scene, run.files.summary, run.files.csv_path);
  page->Commit();
  std::printf("wrote %s\n", page->path().c_str());
  return exit_status::kCompleted;
}

int Export(const RunFilesCommand& command) {
  if (!command.mcap) throw std::invalid_argument("export: say what to write (--mcap)");
  LockedRun run = Open(command);
  const Scene& scene = *run.files.scene;
  std::vector<std::string> names;
  std::vector<Role> roles;
  for (const Agent& a : scene.agents()) {
    names.push_back(a.name);
    roles.push_back(a.role);
  }
  // the samples as the run's --mcap would have had them: the CSV's numbers, read back whole
  TrajectoryReader reader(run.files.csv_path, names, roles);
  McapSink mcap(run.lock->File("run.mcap"), scene);
  TrajectorySample sample;
  double last = 0;
  while (reader.Next(&sample)) {
    mcap.Write(sample.t, sample.agents);
    last = sample.t;
  }
  const double duration = run.files.summary.value("duration", 0.0), period = run.files.summary.value("sample_period", 0.0);
  if (reader.samples() == 0 || last < duration - 0.5 * period) {
    throw ReplayError(run.files.csv_path + ": its samples end at t = " + std::to_string(last) + " s, the summary's run at " +
                      std::to_string(duration) + " s: the file is truncated");
  }
  mcap.Finish();
  mcap.Commit();
  std::printf("wrote %s (%ld samples)\n", run.lock->File("run.mcap").c_str(), reader.samples());
  return exit_status::kCompleted;
}

}  // namespace flotilla
