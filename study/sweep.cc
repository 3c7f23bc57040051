#include "flotilla/sweep.h"
#include "flotilla/module_loader.h"
#include "flotilla/replay.h"
#include "flotilla/report.h"

#include <cxxabi.h>
#include <dirent.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>

extern char** environ;

namespace flotilla {
namespace {

using nlohmann::json;

const char* kJournal = "results.journal";

std::string ReadAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// a journal row's outcome: the field after the metrics (a reason may hold quoted commas, so the
// outcome is found after the parameters and metrics, which never hold one unquoted)
int OutcomeOf(const Study& study, const std::string& row) {
  size_t at = 0;
  const size_t fields = study.fields_before_outcome();
  for (size_t f = 0; f < fields; ++f) {
    if (at < row.size() && row[at] == '"') {
      at = row.find('"', at + 1);
      while (at != std::string::npos && at + 1 < row.size() && row[at + 1] == '"') at = row.find('"', at + 2);
      if (at == std::string::npos) return -1;
    }
    at = row.find(',', at);
    if (at == std::string::npos) return -1;
    ++at;
  }
  for (const auto& [name, code] : {std::pair{"completed,", 0}, {"diverged,", 1}, {"failed,", 2}, {"collided,", 4}}) {
    if (row.compare(at, std::strlen(name), name) == 0) return code;
  }
  return -1;
}

// a regular file of ours at `path`, removed; false when something else is there (kept)
bool RemoveOwnFile(const std::string& path) {
  struct stat st;
  if (lstat(path.c_str(), &st) != 0) return true;
  if (!S_ISREG(st.st_mode) || st.st_uid != geteuid()) return false;
  if (unlink(path.c_str()) != 0) throw OutputError("--restart: cannot remove '" + path + "': " + std::strerror(errno));
  return true;
}

// the names a study writes in a directory of its own: `names`, and our temporaries of them
bool IsStudyFile(const std::string& name, const std::set<std::string>& names) {
  if (names.count(name)) return true;
  if (!IsTemporaryName(name)) return false;
  for (const std::string& claimed : names) {
    if (name.rfind("." + claimed + ".", 0) == 0) return true;
  }
  return false;
}

// Removes the files among `names` in `dir` (regular files of ours; links are never followed),
// and in each run folder of `saved` the files saved there; then `dir` when that left it empty.
// What stays is added to `kept`.
void RemoveStudyFiles(const std::string& dir, const std::set<std::string>& names,
                      const std::map<std::string, std::set<std::string>>& saved, std::vector<std::string>* kept) {
  DIR* d = opendir(dir.c_str());
  if (!d) return;
  std::vector<std::string> entries;
  while (const dirent* entry = readdir(d)) {
    const std::string name = entry->d_name;
    if (name != "." && name != "..") entries.push_back(name);
  }
  closedir(d);
  const size_t before = kept->size();
  for (const std::string& name : entries) {
    const std::string path = dir + "/" + name;
    struct stat st;
    if (lstat(path.c_str(), &st) != 0) continue;
    if (S_ISDIR(st.st_mode) && saved.count(name)) {
      const size_t inside = kept->size();
      RemoveStudyFiles(path, saved.at(name), {}, kept);
      if (kept->size() > inside) kept->push_back(path + "/");  // the folder stays for them
    } else if (!(S_ISREG(st.st_mode) && IsStudyFile(name, names) && RemoveOwnFile(path))) {
      kept->push_back(path);
    }
  }
  if (kept->size() == before && rmdir(dir.c_str()) != 0 && errno != ENOENT) kept->push_back(dir);
}

}  // namespace

void SweepDirectory::RemoveEarlierStudy(bool has_meta) {
  // only a directory that a study made, and of it only what a study writes: a folder the user
  // pointed --out at by mistake loses nothing
  const std::string meta = File("study.json");
  long runs = -1;  // the earlier study's run count, and the files it saved in runs/<index>/
  std::map<std::string, std::set<std::string>> saved;
  if (has_meta) {
    try {
      const json j = json::parse(ReadAll(meta));
      if (j.at("fingerprint").is_string()) runs = j.at("runs").get<long>();
      const json& save = j.at("study").value("save", json::object());
      for (const auto& [key, file] : {std::pair{"csv", "trajectory.csv"}, {"video", "video.mp4"}}) {
        for (const json& i : save.value(key, json::array())) {
          if (i.is_number_integer() && i.get<long>() >= 0 && i.get<long>() < runs) {
            saved[std::to_string(i.get<long>())].insert(file);
            if (std::string(key) == "csv") saved[std::to_string(i.get<long>())].insert("replay.html");  // with its CSV
          }
        }
      }
    } catch (const std::exception&) {
    }
  }
  for (const char* name : {"runs", "plots"}) {
    struct stat d;
    if (lstat(File(name).c_str(), &d) == 0 && !S_ISDIR(d.st_mode)) {
      throw OutputError("--restart: '" + File(name) + "' is not a directory of a study's; remove it yourself");
    }
  }
  if (runs < 0) {
    for (const char* name : {"study.json", "results.csv", "report.html", kJournal, "runs", "plots"}) {
      struct stat st;
      if (lstat(File(name).c_str(), &st) != 0) continue;
      throw OutputError("--restart: '" + path_ + "' holds no study (" +
                        (has_meta ? "its study.json is not a study's" : std::string("no study.json")) + "), yet it has '" +
                        File(name) + "': Flotilla removes only what a study of its made. Remove it yourself, or use "
                        "another directory");
    }
  }
  for (const char* name : {"study.json", "results.csv", "report.html", kJournal}) RemoveOwnFile(File(name));
  // what Execute saves for a run, and what study_plots.py draws
  std::vector<std::string> kept;
  RemoveStudyFiles(File("runs"), {}, saved, &kept);
  std::set<std::string> plots = {"convergence.png"};
  for (const std::string& metric : StudyMetricNames()) {
    plots.insert(metric + ".png");
    plots.insert(metric + "_histogram.png");
  }
  for (const std::string& plot : std::set<std::string>(plots)) plots.insert("." + plot + ".tmp.png");  // study_plots.py's
  RemoveStudyFiles(File("plots"), plots, {}, &kept);
  if (!kept.empty()) {
    std::string list;
    for (size_t i = 0; i < kept.size() && i < 5; ++i) list += (i ? ", " : "") + kept[i];
    if (kept.size() > 5) list += ", ... (" + std::to_string(kept.size() - 5) + " more)";
    std::fprintf(stderr, "flotilla: --restart kept what a study does not write: %s\n", list.c_str());
  }
}

SweepDirectory::SweepDirectory(const Study& study, const std::string& path, bool restart, bool instant)
    : study_(study), path_(path), directory_(path), fingerprint_(study.fingerprint() + (instant ? "-instant" : "")) {
  // what the study writes must be replaceable before any run, not only at the end
  for (const char* name : {"study.json", "results.csv", "report.html", kJournal}) CheckReplaceable(File(name));
  const std::string meta = File("study.json"), journal = File(kJournal);
  struct stat st;
  const bool has_meta = stat(meta.c_str(), &st) == 0, has_journal = stat(journal.c_str(), &st) == 0;
  if (!restart && (has_meta || has_journal)) {
    std::string fingerprint;
    try {
      fingerprint = json::parse(ReadAll(meta)).at("fingerprint").get<std::string>();
    } catch (const std::exception&) {
      throw OutputError("'" + path + "' holds a " + (has_meta ? "study.json" : "results.journal") +
                        " that is not of a study this Flotilla can read (" + (has_meta ? meta : journal) +
                        "): use another directory (--restart removes only what a study of Flotilla's made)");
    }
    if (fingerprint != fingerprint_) {
      throw OutputError("'" + path + "' holds the results of another study (or of this one before its study file or base "
                        "scene changed): use another directory, or --restart to discard them");
    }
  }
  if (!restart && !has_meta && !has_journal) {
    // a new study here: a folder that already holds what a study writes is the user's, not ours
    for (const char* name : {"results.csv", "report.html", "runs", "plots"}) {
      if (lstat(File(name).c_str(), &st) == 0) {
        throw OutputError("'" + path + "' holds no study, yet it has '" + File(name) + "', which a study writes: use "
                          "another directory (or remove it yourself)");
      }
    }
  }
  if (restart) RemoveEarlierStudy(has_meta);
  // a study writes into runs/ and plots/ of its own, never through a link
  for (const char* name : {"runs", "plots"}) {
    if (lstat(File(name).c_str(), &st) == 0 && !S_ISDIR(st.st_mode)) {
      throw OutputError("refusing to write into '" + File(name) + "': it is not a directory of the study's (" +
                        (S_ISLNK(st.st_mode) ? "a symbolic link" : "not a directory") + ")");
    }
  }
  if (restart || !has_journal) {
    // a study starting afresh replaces no file of the user's where it saves a run
    for (const auto& [list, file] : {std::pair{&study.save_csv(), "trajectory.csv"}, {&study.save_csv(), "replay.html"},
                                     {&study.save_video(), "video.mp4"}}) {
      for (long i : *list) {
        const std::string saved = File("runs/" + std::to_string(i) + "/" + file);
        if (lstat(saved.c_str(), &st) == 0) {
          throw OutputError("'" + saved + "' is there already, and not of this study's: a study saves run " + std::to_string(i) +
                            " there. Remove it yourself, or use another directory");
        }
      }
    }
  }
  journal_ = std::make_unique<AppendFile>(journal);
  // the rows of earlier attempts: the header, then one line per finished run
  std::istringstream lines(journal_->kept());
  std::string line;
  if (std::getline(lines, line) && line + "\n" != study.Header()) {
    throw OutputError("'" + journal + "' has another header than this study's: use --restart");
  }
  if (journal_->kept().empty()) journal_->Append(study.Header());
  while (std::getline(lines, line)) {
    const long index = std::strtol(line.c_str(), nullptr, 10);
    const int outcome = OutcomeOf(study, line);
    if (index < 0 || index >= study.run_count() || outcome < 0) continue;  // not a row of this study's: run again
    if (done_.insert(index).second) ++counts_[outcome];
  }
  // study.json now, so that a resumed study can tell its directory
  SweepTotals totals;
  totals.runs = study.run_count();
  Finish(totals, false);
}

long SweepDirectory::Merge(const std::string& other) {
  std::string fingerprint;
  try {
    fingerprint = json::parse(ReadAll(other + "/study.json")).at("fingerprint").get<std::string>();
  } catch (const std::exception&) {
    throw OutputError("--merge '" + other + "': not a study's directory (no readable study.json)");
  }
  if (fingerprint != fingerprint_) {
    throw OutputError("--merge '" + other + "': holds the results of another study (or of another version of this one)");
  }
  std::istringstream lines(ReadAll(other + "/" + kJournal));
  std::string line;
  if (!std::getline(lines, line) || line + "\n" != study_.Header()) {
    throw OutputError("--merge '" + other + "': its journal has another header than this study's");
  }
  long merged = 0;
  std::lock_guard<std::mutex> lock(mutex_);
  // whole lines only: a journal still being written may end in a partial one
  while (std::getline(lines, line)) {
    if (lines.eof()) break;
    const long index = std::strtol(line.c_str(), nullptr, 10);
    const int outcome = OutcomeOf(study_, line);
    if (index < 0 || index >= study_.run_count() || outcome < 0 || done_.count(index)) continue;
    journal_->Append(line + "\n");
    done_.insert(index);
    ++counts_[outcome];
    ++merged;
  }
  return merged;
}

std::vector<long> SweepDirectory::Todo(const SweepOptions& options) {
  for (const std::string& other : options.merge) Merge(other);
  const long end = options.end < 0 ? study_.run_count() : std::min(options.end, study_.run_count());
  std::vector<long> todo;
  for (long i = std::max(0L, options.first); i < end; ++i) {
    if (!done_.count(i)) todo.push_back(i);
  }
  return todo;
}

void SweepDirectory::Record(const StudyRow& row) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (row.outcome == StudyRow::kInterrupted) return;  // stopped by a signal: not a result
  if (!done_.insert(row.index).second) return;
  journal_->Append(row.text);
  ++counts_[row.outcome];
}

void SweepDirectory::Finish(SweepTotals totals, bool plots) {
  std::lock_guard<std::mutex> lock(mutex_);
  const bool complete = static_cast<long>(done_.size()) == study_.run_count();
  if (complete && totals.runs > 0) {
    // the journal's rows by index, each once: where each row is, then the rows in that order
    std::ifstream in(File(kJournal), std::ios::binary);
    std::vector<std::pair<long, std::pair<std::streamoff, size_t>>> rows;
    std::string line;
    std::getline(in, line);
    for (std::streamoff at = in.tellg(); std::getline(in, line); at = in.tellg()) {
      const long index = std::strtol(line.c_str(), nullptr, 10);
      if (done_.count(index) && OutcomeOf(study_, line) >= 0) rows.push_back({index, {at, line.size()}});
    }
    std::stable_sort(rows.begin(), rows.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    OutputFile csv(File("results.csv"));
    csv.Write(study_.Header());
    in.clear();
    long previous = -1;
    for (const auto& [index, where] : rows) {
      if (index == previous) continue;  // a merged part's row and our own: the first
      previous = index;
      line.resize(where.second);
      in.seekg(where.first);
      if (!in.read(line.data(), static_cast<std::streamsize>(line.size()))) {
        throw OutputError("reading '" + File(kJournal) + "' failed");
      }
      csv.Write(line + "\n");
    }
    csv.Commit();
  }
  json j = {{"study_file", study_.path()},
            {"scene", study_.scene_path()},
            {"fingerprint", fingerprint_},
            {"flotilla_version", FLOTILLA_VERSION},
            {"study", json::parse(study_.text())},
            {"runs", study_.run_count()},
            {"grid_points", study_.grid_points()},
            {"samples", study_.samples()},
            {"converged_below", study_.converged_below()},
            {"done", done_.size()},
            {"completed", counts_[0]},
            {"diverged", counts_[1]},
            {"failed", counts_[2]},
            {"collided", counts_[4]},
            {"complete", complete},
            {"wall_time_s", totals.wall},
            {"processes", totals.processes},
            {"runs_this_time", totals.done}};
  WriteFileAtomically(File("study.json"), j.dump(2, ' ', false, json::error_handler_t::replace) + "\n");
  if (complete && totals.runs > 0) {  // the report, while the directory is still ours
    try {
      WriteStudyReport(path_)->Commit();
    } catch (const ReplayError& e) {
      throw OutputError(File("report.html") + ": " + e.what());
    }
  }
  (void)plots;
}

SweepTotals RunSweep(const Study& study, const SweepOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  SweepDirectory directory(study, options.out, options.restart, options.instant);
  const std::vector<long> todo = directory.Todo(options);
  SweepTotals totals;
  totals.runs = study.run_count();
  totals.done_before = static_cast<long>(directory.done().size());
  std::atomic<size_t> next{0};
  std::atomic<long> done{0}, diverged{0}, failed{0}, collided{0};
  std::atomic<int> active{options.threads};
  std::exception_ptr error;
  std::mutex error_mutex;
  auto worker = [&] {
    try {
      for (size_t k = next++; k < todo.size(); k = next++) {
        if (options.stop && options.stop->load()) break;
        const long i = todo[k];
        const StudyRow row = study.Execute(i, directory.File("runs/" + std::to_string(i)), options.instant, options.stop);
        if (row.outcome == StudyRow::kInterrupted) break;
        directory.Record(row);
        if (row.outcome == StudyRow::kDiverged) ++diverged;
        if (row.outcome == StudyRow::kFailed) ++failed;
        if (row.outcome == StudyRow::kCollided) ++collided;
        ++done;
      }
    } catch (abi::__forced_unwind&) {
      throw;  // a thread being ended: never swallowed
    } catch (...) {
      std::lock_guard<std::mutex> lock(error_mutex);
      if (!error) error = std::current_exception();
      next = todo.size();  // a journal that cannot be written ends the study
    }
    --active;
  };
  std::vector<std::thread> threads;
  for (int t = 0; t < options.threads; ++t) threads.emplace_back(worker);
  while (options.progress && active.load() > 0) {
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    options.progress(totals.done_before + done.load(), totals.runs, diverged.load(), failed.load(), elapsed);
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
  for (auto& t : threads) t.join();
  if (error) std::rethrow_exception(error);
  totals.done = done.load();
  totals.diverged = diverged.load();
  totals.failed = failed.load();
  totals.collided = collided.load();
  totals.completed = totals.done - totals.diverged - totals.failed - totals.collided;
  totals.interrupted = options.stop && options.stop->load();
  totals.wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  directory.Finish(totals, true);
  return totals;
}

bool LaunchedByMpi() {
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_SIZE", "SLURM_NTASKS"}) {
    if (const char* value = std::getenv(name); value && std::atol(value) > 1) return true;
  }
  return false;
}

#ifdef FLOTILLA_WITH_MPI
bool BuiltWithMpi() { return true; }
// Open MPI is a module (mpi.cc): its libraries load only under mpirun
SweepTotals RunSweepMpi(const Study& study, const SweepOptions& options) {
  using Entry = void (*)(const Study*, const SweepOptions*, SweepTotals*);
  const auto entry = reinterpret_cast<Entry>(
      OpenModule("libflotilla_mpi_module.so", "FLOTILLA_MPI_MODULE", "flotilla_run_sweep_mpi", /*global=*/true));
  SweepTotals totals;
  entry(&study, &options, &totals);
  return totals;
}
#else
bool BuiltWithMpi() { return false; }
SweepTotals RunSweepMpi(const Study&, const SweepOptions&) {
  throw std::runtime_error("this Flotilla was built without MPI (scripts/setup installs libopenmpi-dev; then rebuild)");
}
#endif

std::string StudyPlots(const std::string& dir) {
  // into DIR/plots itself, never through a link there
  struct stat st;
  if (lstat((dir + "/plots").c_str(), &st) == 0 && !S_ISDIR(st.st_mode)) {
    return "plots not made: '" + dir + "/plots' is not a directory of the study's (a link or a file); results.csv is complete";
  }
  // matplotlib, through the Python module's plotting script: off the study's path, after it
  const std::string python = FLOTILLA_PYTHON, path = FLOTILLA_PYTHON_DIR;
  // by path: the script needs matplotlib only, not the flotilla module it sits in
  std::vector<std::string> args = {python, path + "/flotilla/study_plots.py", dir};
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  std::vector<std::string> env_strings;
  for (char** e = environ; *e; ++e) {
    if (std::strncmp(*e, "MPLBACKEND=", 11) != 0) env_strings.push_back(*e);
  }
  env_strings.push_back("MPLBACKEND=Agg");
  std::vector<char*> envp;
  for (std::string& e : env_strings) envp.push_back(e.data());
  envp.push_back(nullptr);
  pid_t pid = 0;
  if (const int error = posix_spawn(&pid, python.c_str(), nullptr, nullptr, argv.data(), envp.data()); error != 0) {
    return "plots not made: cannot start " + python + " (" + std::strerror(error) +
           "): they need Python 3 with matplotlib (Debian's python3-matplotlib); results.csv is complete";
  }
  int status = 0;
  while (waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) return std::string("plots not made: waiting for the plotting process failed: ") + std::strerror(errno);
  }
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    return "plots not made: the plotting script (" + args[1] + " " + dir + ") failed, see above; results.csv is complete";
  }
  return "";
}

}  // namespace flotilla
