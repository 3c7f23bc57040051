// Running a study into a directory: its runs in parallel over threads (and, built with MPI, over
// processes), each finished row appended to a journal at once, so that a study killed halfway
// and run again does only the runs that are missing. When all are done: results.csv (rows by
// index: the same for any number of threads or processes), study.json and the plots.
#ifndef FLOTILLA_SWEEP_H_
#define FLOTILLA_SWEEP_H_

#include <atomic>
#include <functional>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <vector>

#include "flotilla/output_file.h"
#include "flotilla/study.h"

namespace flotilla {

struct SweepOptions {
  std::string out;
  int threads = 1;
  int rank0_threads = -1;  // MPI: rank 0's own runs at a time (0: it only hands out runs); -1: threads
  bool restart = false;  // start over in a directory that holds another study's results
  long first = 0, end = -1;  // only runs [first, end) (end -1: all): a part of a split study
  std::vector<std::string> merge;  // directories of parts of this study whose rows to take in first
  bool instant = false;  // runs that simulate nothing: what the dispatch costs (benchmarks)
  const std::atomic<int>* stop = nullptr;  // non-zero: no new runs; those in flight end as interrupted
  // called on the coordinating thread as runs finish
  std::function<void(long done, long total, long diverged, long failed, double elapsed)> progress;
};

struct SweepTotals {
  long runs = 0, done_before = 0, done = 0, completed = 0, diverged = 0, failed = 0, collided = 0;
  double wall = 0;
  bool interrupted = false;
  int processes = 1;
};

// The study's directory: locked, checked to hold this study's results (or none), with the
// journal of finished rows. Thread-safe Record.
class SweepDirectory {
 public:
  // `instant`: a benchmark's rows, of no use to a real study: kept apart by the fingerprint
  SweepDirectory(const Study& study, const std::string& path, bool restart, bool instant = false);
  const std::set<long>& done() const { return done_; }
  void Record(const StudyRow& row);
  // takes in the rows of another directory of this study (a part run elsewhere); returns how many
  long Merge(const std::string& other);
  // the runs of options' range that are not done yet, after merging options.merge
  std::vector<long> Todo(const SweepOptions& options);
  // results.csv (by index) and study.json, when every run is done; study.json with the totals
  // either way. Throws OutputError.
  void Finish(SweepTotals totals, bool plots);
  std::string File(const std::string& name) const { return directory_.File(name); }

 private:
  // --restart: the earlier study's files, and only those (OutputError for a directory no study made)
  void RemoveEarlierStudy(bool has_meta);
  const Study& study_;
  std::string path_;
  OutputDirectory directory_;
  std::string fingerprint_;
  std::unique_ptr<AppendFile> journal_;
  std::mutex mutex_;
  std::set<long> done_;
  long counts_[5] = {0, 0, 0, 0, 0};  // by StudyRow::Outcome, among done_ (never interrupted)
};

// Every run of the study that the directory lacks, on options.threads threads of this process.
SweepTotals RunSweep(const Study& study, const SweepOptions& options);

// Whether this process was started by mpirun/srun with more than one rank, and, when Flotilla
// was built with MPI, the study over all ranks: rank 0 hands out runs one at a time to whichever
// rank asks (its own threads included) and writes everything; the others only run.
bool LaunchedByMpi();
bool BuiltWithMpi();
SweepTotals RunSweepMpi(const Study& study, const SweepOptions& options);

// DIR/plots/*.png from DIR/results.csv (python3 -m flotilla.study_plots, matplotlib): "" when
// made, else why not (no partial files are left).
std::string StudyPlots(const std::string& dir);

}  // namespace flotilla

#endif  // FLOTILLA_SWEEP_H_
