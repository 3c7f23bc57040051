// A study over MPI ranks. Only each rank's main thread calls MPI (MPI_THREAD_FUNNELED); the runs
// go on worker threads. Rank 0 owns the directory and hands out one run per request, so that a
// rank whose runs are short (a diverging run stops early) simply asks more often.
#include <mpi.h>

#include <chrono>
#include <condition_variable>
#include <cstring>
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
  std::vector<StudyRow> TakeRows() {
    std::lock_guard<std::mutex> lock(mutex_);
    std::vector<StudyRow> rows(std::make_move_iterator(rows_.begin()), std::make_move_iterator(rows_.end()));
    rows_.clear();
    return rows;
  }
  int idle() {
    std::lock_guard<std::mutex> lock(mutex_);
    return size_ - busy_ - static_cast<int>(queue_.size());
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
      } catch (...) {
        std::lock_guard<std::mutex> lock(mutex_);
        if (!error_) error_ = std::current_exception();
        row = StudyRow{index, StudyRow::kInterrupted, ""};
      }
      std::lock_guard<std::mutex> lock(mutex_);
      rows_.push_back(std::move(row));
      --busy_;
    }
  }

  const Study& study_;
  const SweepOptions& options_;
  int size_;
  std::mutex mutex_;
  std::condition_variable changed_;
  std::deque<long> queue_;
  std::vector<StudyRow> rows_;
  int busy_ = 0;
  bool closed_ = false;
  std::exception_ptr error_;
  std::vector<std::thread> threads_;
};

void Pause() { std::this_thread::sleep_for(std::chrono::microseconds(100)); }

struct MpiSession {
  MpiSession() {
    int provided = 0;
    MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided);
  }
  ~MpiSession() { MPI_Finalize(); }
};

}  // namespace

bool BuiltWithMpi() { return true; }

SweepTotals RunSweepMpi(const Study& study, const SweepOptions& options) {
  MpiSession session;
  int rank = 0, size = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  const auto start = std::chrono::steady_clock::now();
  SweepTotals totals;
  totals.runs = study.run_count();

  if (rank != 0) {
    // ask for a run whenever a thread is free; an empty answer: no more
    Pool pool(study, options, options.threads);
    int asked = 0, outstanding = 0;
    bool more = true;
    while (more || outstanding > 0) {
      while (more && asked == 0 && pool.idle() > 0) {
        const int free = 1;
        MPI_Send(&free, 1, MPI_INT, 0, kRequest, MPI_COMM_WORLD);
        ++asked;
      }
      int flag = 0;
      MPI_Status status;
      MPI_Iprobe(0, kAssign, MPI_COMM_WORLD, &flag, &status);
      if (flag) {
        long long index = -1;
        MPI_Recv(&index, 1, MPI_LONG_LONG, 0, kAssign, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
        --asked;
        if (index < 0) {
          more = false;
        } else {
          pool.Give(static_cast<long>(index));
          ++outstanding;
        }
      }
      for (const StudyRow& row : pool.TakeRows()) {
        const std::vector<char> bytes = Pack(row);
        MPI_Send(bytes.data(), static_cast<int>(bytes.size()), MPI_BYTE, 0, kResult, MPI_COMM_WORLD);
        --outstanding;
      }
      if (!flag) Pause();
    }
    pool.Close();
    totals.processes = 0;
    if (std::exception_ptr error = pool.error()) std::rethrow_exception(error);
    return totals;
  }

  // rank 0: the directory, the runs still to do, its own threads and everybody's rows
  SweepDirectory directory(study, options.out, options.restart);
  std::deque<long> todo;
  for (long i = 0; i < study.run_count(); ++i) {
    if (!directory.done().count(i)) todo.push_back(i);
  }
  totals.done_before = study.run_count() - static_cast<long>(todo.size());
  totals.processes = size;
  Pool pool(study, options, options.rank0_threads < 0 ? options.threads : options.rank0_threads);
  int local = 0;                                  // runs given to this rank's threads, not yet back
  std::vector<int> outstanding(static_cast<size_t>(size), 0);
  int finished_ranks = 0;                         // told that there is no more
  std::vector<bool> told(static_cast<size_t>(size), false);
  auto stopping = [&] { return options.stop && options.stop->load(); };
  auto next = [&]() -> long {
    if (todo.empty() || stopping()) return -1;
    const long i = todo.front();
    todo.pop_front();
    return i;
  };
  auto record = [&](const StudyRow& row) {
    if (row.outcome == StudyRow::kInterrupted) return;
    directory.Record(row);
    ++totals.done;
    if (row.outcome == StudyRow::kDiverged) ++totals.diverged;
    if (row.outcome == StudyRow::kFailed) ++totals.failed;
  };
  auto last_progress = start;
  for (;;) {
    bool busy = false;
    // this rank's threads, one run each at a time
    while (pool.idle() > 0) {
      const long i = next();
      if (i < 0) break;
      pool.Give(i);
      ++local;
    }
    for (const StudyRow& row : pool.TakeRows()) {
      record(row);
      --local;
      busy = true;
    }
    int flag = 0;
    MPI_Status status;
    MPI_Iprobe(MPI_ANY_SOURCE, MPI_ANY_TAG, MPI_COMM_WORLD, &flag, &status);
    if (flag) {
      busy = true;
      const int source = status.MPI_SOURCE;
      if (status.MPI_TAG == kRequest) {
        int free = 0;
        MPI_Recv(&free, 1, MPI_INT, source, kRequest, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
        const long long index = next();
        MPI_Send(&index, 1, MPI_LONG_LONG, source, kAssign, MPI_COMM_WORLD);
        if (index >= 0) {
          ++outstanding[static_cast<size_t>(source)];
        } else if (!told[static_cast<size_t>(source)]) {
          told[static_cast<size_t>(source)] = true;
          ++finished_ranks;
        }
      } else if (status.MPI_TAG == kResult) {
        int count = 0;
        MPI_Get_count(&status, MPI_BYTE, &count);
        std::vector<char> bytes(static_cast<size_t>(count));
        MPI_Recv(bytes.data(), count, MPI_BYTE, source, kResult, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
        record(Unpack(bytes));
        --outstanding[static_cast<size_t>(source)];
      }
    }
    const auto now = std::chrono::steady_clock::now();
    if (options.progress && now - last_progress > std::chrono::milliseconds(200)) {
      last_progress = now;
      options.progress(totals.done_before + totals.done, totals.runs, totals.diverged, totals.failed,
                       std::chrono::duration<double>(now - start).count());
    }
    int in_flight = local;
    for (int o : outstanding) in_flight += o;
    if (finished_ranks == size - 1 && in_flight == 0 && (todo.empty() || stopping())) break;
    if (!busy) Pause();
  }
  pool.Close();
  if (std::exception_ptr error = pool.error()) std::rethrow_exception(error);
  totals.completed = totals.done - totals.diverged - totals.failed;
  totals.interrupted = stopping();
  totals.wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  directory.Finish(totals, true);
  return totals;
}

}  // namespace flotilla
