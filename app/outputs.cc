// `flotilla replay DIR` and `flotilla export DIR --mcap`: outputs made again from a finished
// run's own files, as `flotilla run` makes them.
#include <sys/stat.h>

#include <cstdio>
#include <filesystem>

#include "flotilla/mcap_sink.h"
#include "flotilla/output_file.h"
#include "flotilla/replay.h"
#include "run.h"

namespace flotilla {
namespace {

// DIR's files, with the directory locked against a run starting there meanwhile
struct LockedRun {
  std::unique_ptr<OutputDirectory> lock;
  RunFiles files;
};

LockedRun Open(const RunFilesCommand& command) {
  // not a run's directory: said before a lock file is made there
  struct stat st;
  for (const char* file : {"summary.json", "trajectory.csv"}) {
    if (stat((command.dir + "/" + file).c_str(), &st) != 0 || !S_ISREG(st.st_mode)) ReadRunFiles(command.dir, command.scene, command.load);
  }
  LockedRun run;
  run.lock = std::make_unique<OutputDirectory>(command.dir);
  run.files = ReadRunFiles(command.dir, command.scene, command.load);
  return run;
}

}  // namespace

int Replay(const RunFilesCommand& command) {
  LockedRun run = Open(command);
  ReplayOptions options;
  options.summary_name = run.files.summary_path;
  std::unique_ptr<OutputFile> page = WriteReplay(run.lock->File("replay.html"), *run.files.scene, run.files.summary, run.files.csv_path, options);
  page->Commit();
  std::printf("wrote %s\n", page->path().c_str());
  return exit_status::kCompleted;
}

int Export(const RunFilesCommand& command) {
  if (!command.mcap) throw std::invalid_argument("export: say what to write (--mcap)");
  LockedRun run = Open(command);
  const Scene& scene = *run.files.scene;
  // the samples as the run's --mcap would have had them: the CSV's numbers, checked as a replay's
  McapSink mcap(run.lock->File("run.mcap"), scene);
  const long samples = ReadRunSamples(
      scene, run.files.summary, run.files.csv_path, [&mcap](const TrajectorySample& s, long, long) { mcap.Write(s.t, s.agents); },
      run.files.summary_path);
  mcap.Finish();
  mcap.Commit();
  std::printf("wrote %s (%ld samples)\n", run.lock->File("run.mcap").c_str(), samples);
  return exit_status::kCompleted;
}

}  // namespace flotilla
