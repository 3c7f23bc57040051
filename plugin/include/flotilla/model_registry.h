// Per-model state for MuJoCo's process-wide callbacks: a map from mjModel* to T*, written under a
// lock when something attaches or detaches, and read through a per-thread cache so that the
// callbacks' hot path (four calls per vessel per RK4 step) takes no lock and shares no cache line
// between threads. A generation counter invalidates every cache when the map changes.
#ifndef FLOTILLA_MODEL_REGISTRY_H_
#define FLOTILLA_MODEL_REGISTRY_H_

#include <mujoco/mujoco.h>

#include <atomic>
#include <mutex>
#include <stdexcept>
#include <unordered_map>

namespace flotilla {

template <typename T>
class ModelRegistry {
 public:
  void Add(const mjModel* m, T* value) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!map_.emplace(m, value).second) throw std::runtime_error("this model is already attached");
    generation_.fetch_add(1, std::memory_order_release);
  }

  void Remove(const mjModel* m) {
    std::lock_guard<std::mutex> lock(mutex_);
    map_.erase(m);
    generation_.fetch_add(1, std::memory_order_release);
  }

  // the value attached to m, or null
  T* Find(const mjModel* m) {
    thread_local Cache cache;
    const unsigned long generation = generation_.load(std::memory_order_acquire);
    if (cache.owner != this || cache.generation != generation) cache = Cache{this, generation};
    for (const Entry& e : cache.entries) {
      if (e.model == m) return e.value;
    }
    // a miss: a fleet steps a few distinct models in turn, so a handful of entries serve it
    std::lock_guard<std::mutex> lock(mutex_);
    auto it = map_.find(m);
    Entry& slot = cache.entries[cache.next++ % kCacheEntries];
    slot = {m, it == map_.end() ? nullptr : it->second};
    return slot.value;
  }

 private:
  static constexpr unsigned kCacheEntries = 8;
  struct Entry {
    const mjModel* model = nullptr;
    T* value = nullptr;
  };
  struct Cache {
    const void* owner = nullptr;
    unsigned long generation = 0;
    Entry entries[kCacheEntries] = {};
    unsigned next = 0;
  };
  std::mutex mutex_;
  std::unordered_map<const mjModel*, T*> map_;
  std::atomic<unsigned long> generation_{0};
};

}  // namespace flotilla

#endif  // FLOTILLA_MODEL_REGISTRY_H_
