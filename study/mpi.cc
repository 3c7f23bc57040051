// A study over MPI ranks. Only each rank's main thread calls MPI (MPI_THREAD_FUNNELED); the runs
// go on worker threads. Rank 0 owns the directory and hands out one run per request, so that a
// rank whose runs are short (a diverging run stops early) simply asks more often.
#include <cxxabi.h>
#include <mpi.h>

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <deque>
#include <thread>

#include "flotilla/sweep.h"

namespace flotilla {
namespace {

enum Tag { kRequest = 1, kAssign = 2, kResult = 3 };

// a finished row on the wire: index, outcome, then the text
std::vector<char> Pack(const StudyRow& row) {
  std::vector<char> bytes(sizeof(int64_t) + sizeof(int32_t) + row.text.size());
  const int64_t index = row.index;
  const int32_t outcome = row.outcome;
  std::memcpy(bytes.data(), &index, sizeof(index));
  std::memcpy(bytes.data() + sizeof(index), &outcome, sizeof(outcome));
  std::memcpy(bytes.data() + sizeof(index) + sizeof(outcome), row.text.data(), row.text.size());
  return bytes;
}

StudyRow Unpack(const std::vector<char>& bytes) {
  StudyRow row;
  int64_t index = 0;
  int32_t outcome = 0;
  std::memcpy(&index, bytes.data(), sizeof(index));
  std::memcpy(&outcome, bytes.data() + sizeof(index), sizeof(outcome));
  row.index = index;
  row.outcome = static_cast<StudyRow::Outcome>(outcome);
  row.text.assign(bytes.data() + sizeof(index) + sizeof(outcome), bytes.size() - sizeof(index) - sizeof(outcome));
  return row;
}

// Runs handed to this process's threads, and the rows they give back.
class Pool {
 public:
  Pool(const Study& study, const SweepOptions& options, int threads) : study_(study), options_(options), size_(threads) {
    for (int t = 0; t < threads; ++t) threads_.emplace_back([this] { Work(); });
  }
  ~Pool() { Close(); }
  void Give(long index) {
    std::lock_guard<std::mutex> lock(mutex_);
    queue_.push_back(index);
    changed_.notify_one();
  }
  void Close() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      closed_ = true;
      changed_.notify_all();
    }
    for (auto& t : threads_) {
      if (t.joinable()) t.join();
    }
  }
  // waits until a run is done (or none is queued or running), then takes the rows
  std::vector<StudyRow> WaitRows() {
    std::unique_lock<std::mutex> lock(mutex_);
    done_.wait(lock, [this] { return !rows_.empty() || (busy_ == 0 && queue_.empty()); });
    std::vector<StudyRow> rows(std::make_move_iterator(rows_.begin()), std::make_move_iterator(rows_.end()));
    rows_.clear();
    return rows;
  }
  std::vector<StudyRow> TakeRows() {
    std::lock_guard<std::mutex> lock(mutex_);
    std::vector<StudyRow> rows(std::make_move_iterator(rows_.begin()), std::make_move_iterator(rows_.end()));
    rows_.clear();
    return rows;
  }
  // how many more runs it takes now; `ahead` queued beyond one per thread hide the round trip
  int wanted(int ahead = 0) {
    std::lock_guard<std::mutex> lock(mutex_);
    return size_ > 0 ? size_ + ahead - busy_ - static_cast<int>(queue_.size()) : 0;
  }
  std::exception_ptr error() {
    std::lock_guard<std::mutex> lock(mutex_);
    return error_;
  }

 private:
  void Work() {
    for (;;) {
      long index;
      {
        std::unique_lock<std::mutex> lock(mutex_);
        changed_.wait(lock, [this] { return closed_ || !queue_.empty(); });
        if (queue_.empty()) return;
        index = queue_.front();
        queue_.pop_front();
        ++busy_;
      }
      StudyRow row;
      try {
        row = study_.Execute(index, options_.out + "/runs/" + std::to_string(index), options_.instant, options_.stop);
      } catch (abi::__forced_unwind&) {
        throw;  // a thread being ended: never swallowed
      } catch (...) {
        std::lock_guard<std::mutex> lock(mutex_);
        if (!error_) error_ = std::current_exception();
        row = StudyRow{index, StudyRow::kInterrupted, ""};
      }
      std::lock_guard<std::mutex> lock(mutex_);
      rows_.push_back(std::move(row));
      --busy_;
      done_.notify_all();
    }
  }

  const Study& study_;
  const SweepOptions& options_;
  int size_;
  std::mutex mutex_;
  std::condition_variable changed_, done_;
  std::deque<long> queue_;
  std::vector<StudyRow> rows_;
  int busy_ = 0;
  bool closed_ = false;
  std::exception_ptr error_;
  std::vector<std::thread> threads_;
};

struct MpiSession {
  MpiSession() {
    int provided = 0;
    MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided);
  }
  ~MpiSession() { MPI_Finalize(); }
};

SweepTotals Sweep(const Study& study, const SweepOptions& options);

}  // namespace

SweepTotals RunOverRanks(const Study& study, const SweepOptions& options);

// A failure on any rank ends every rank: the others would wait for it forever.
SweepTotals RunOverRanks(const Study& study, const SweepOptions& options) {
  MpiSession session;
  try {
    return Sweep(study, options);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "flotilla: %s\n", e.what());
  } catch (...) {
    std::fprintf(stderr, "flotilla: failed with an exception that is not a std::exception\n");
  }
  std::fflush(stderr);
  MPI_Abort(MPI_COMM_WORLD, 1);
  std::abort();  // MPI_Abort does not return
}

namespace {

SweepTotals Sweep(const Study& study, const SweepOptions& options) {
  int rank = 0, size = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  const auto start = std::chrono::steady_clock::now();
  SweepTotals totals;
  totals.runs = study.run_count();

  if (rank != 0) {
    // one run queued beyond one per thread, so that a thread finds its next run waiting; every
    // wait blocks (MPI's or the pool's): no polling
    Pool pool(study, options, options.threads);
    int outstanding = 0;
    bool more = true;
    while (more || outstanding > 0) {
      while (more && pool.wanted(1) > 0) {
        const int ask = 1;
        MPI_Send(&ask, 1, MPI_INT, 0, kRequest, MPI_COMM_WORLD);
        long long index = -1;
        MPI_Recv(&index, 1, MPI_LONG_LONG, 0, kAssign, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
        if (index < 0) {
          more = false;
        } else {
          pool.Give(static_cast<long>(index));
          ++outstanding;
        }
      }
      if (outstanding == 0) break;
      for (const StudyRow& row : pool.WaitRows()) {
        const std::vector<char> bytes = Pack(row);
        MPI_Send(bytes.data(), static_cast<int>(bytes.size()), MPI_BYTE, 0, kResult, MPI_COMM_WORLD);
        --outstanding;
      }
    }
    pool.Close();
    totals.processes = 0;
    if (std::exception_ptr error = pool.error()) std::rethrow_exception(error);
    return totals;
  }

  // rank 0: the directory and the runs still to do; its own threads take runs straight from the
  // list, and its main thread answers the other ranks
  SweepDirectory directory(study, options.out, options.restart, options.instant);
  const std::vector<long> runs = directory.Todo(options);
  std::deque<long> todo(runs.begin(), runs.end());
  totals.done_before = static_cast<long>(directory.done().size());
  totals.processes = size;
  std::mutex mutex;  // todo and the totals
  auto stopping = [&] { return options.stop && options.stop->load(); };
  auto next = [&]() -> long {
    std::lock_guard<std::mutex> lock(mutex);
    if (todo.empty() || stopping()) return -1;
    const long i = todo.front();
    todo.pop_front();
    return i;
  };
  auto record = [&](const StudyRow& row) {
    if (row.outcome == StudyRow::kInterrupted) return;
    directory.Record(row);
    std::lock_guard<std::mutex> lock(mutex);
    ++totals.done;
    if (row.outcome == StudyRow::kDiverged) ++totals.diverged;
    if (row.outcome == StudyRow::kFailed) ++totals.failed;
    if (row.outcome == StudyRow::kCollided) ++totals.collided;
  };
  std::exception_ptr error;
  std::vector<std::thread> local;
  const int local_threads = options.rank0_threads < 0 ? options.threads : options.rank0_threads;
  for (int t = 0; t < local_threads; ++t) {
    local.emplace_back([&] {
      try {
        for (long i = next(); i >= 0; i = next()) {
          record(study.Execute(i, options.out + "/runs/" + std::to_string(i), options.instant, options.stop));
        }
      } catch (abi::__forced_unwind&) {
        throw;  // a thread being ended: never swallowed
      } catch (...) {
        std::lock_guard<std::mutex> lock(mutex);
        if (!error) error = std::current_exception();
        todo.clear();
      }
    });
  }
  int outstanding = 0, finished_ranks = 0;
  auto last_progress = start;
  long pause = 20;  // µs
  struct Joiner {  // a throw below (a journal that cannot be written) still joins rank 0's threads
    std::vector<std::thread>& threads;
    std::function<void()> stop;
    ~Joiner() {
      stop();
      for (auto& t : threads) {
        if (t.joinable()) t.join();
      }
    }
  } joiner{local, [&] {
    std::lock_guard<std::mutex> lock(mutex);
    todo.clear();
  }};
  while (finished_ranks < size - 1 || outstanding > 0) {
    MPI_Status status;
    if (local_threads == 0) {
      MPI_Probe(MPI_ANY_SOURCE, MPI_ANY_TAG, MPI_COMM_WORLD, &status);  // MPI's wait: it may spin
    } else {
      // beside runs of its own, rank 0 sleeps between polls (20 µs, doubling to 200 µs while
      // idle) rather than spin on a core they need; the other ranks queue a run ahead
      int flag = 0;
      MPI_Iprobe(MPI_ANY_SOURCE, MPI_ANY_TAG, MPI_COMM_WORLD, &flag, &status);
      if (!flag) {
        std::this_thread::sleep_for(std::chrono::microseconds(pause));
        pause = std::min(2 * pause, 200L);
        continue;
      }
      pause = 20;
    }
    const int source = status.MPI_SOURCE;
    if (status.MPI_TAG == kRequest) {
      int ask = 0;
      MPI_Recv(&ask, 1, MPI_INT, source, kRequest, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
      const long long index = next();
      MPI_Send(&index, 1, MPI_LONG_LONG, source, kAssign, MPI_COMM_WORLD);
      if (index >= 0) ++outstanding;
      else ++finished_ranks;
    } else {
      int count = 0;
      MPI_Get_count(&status, MPI_BYTE, &count);
      std::vector<char> bytes(static_cast<size_t>(count));
      MPI_Recv(bytes.data(), count, MPI_BYTE, source, kResult, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
      record(Unpack(bytes));
      --outstanding;
    }
    const auto now = std::chrono::steady_clock::now();
    if (options.progress && now - last_progress > std::chrono::milliseconds(200)) {
      last_progress = now;
      std::lock_guard<std::mutex> lock(mutex);
      options.progress(totals.done_before + totals.done, totals.runs, totals.diverged, totals.failed,
                       std::chrono::duration<double>(now - start).count());
    }
  }
  for (auto& t : local) t.join();
  if (error) std::rethrow_exception(error);
  totals.completed = totals.done - totals.diverged - totals.failed - totals.collided;
  totals.interrupted = stopping();
  totals.wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  directory.Finish(totals, true);
  return totals;
}

}  // namespace
}  // namespace flotilla

// the MPI module's entry (RunSweepMpi in sweep.cc loads it)
extern "C" __attribute__((visibility("default"))) void flotilla_run_sweep_mpi(const flotilla::Study* study,
                                                                              const flotilla::SweepOptions* options,
                                                                              flotilla::SweepTotals* totals) {
  *totals = flotilla::RunOverRanks(*study, *options);
}
