#include "flotilla/safety_filter.h"

#include <deque>
#include <mutex>
#include <stdexcept>

namespace flotilla {

namespace {

struct Registry {
  std::mutex mutex;
  std::deque<SafetyFilterDefinition> filters;  // a deque: FindSafetyFilter's pointers stay valid
};

Registry& TheRegistry() {
  static Registry* r = [] {
    auto* registry = new Registry;
    registry->filters.push_back(BarrierFilterDefinition());
    return registry;
  }();
  return *r;
}

}  // namespace

const SafetyFilterDefinition* FindSafetyFilter(const std::string& name) {
  Registry& r = TheRegistry();
  std::lock_guard<std::mutex> lock(r.mutex);
  for (const SafetyFilterDefinition& f : r.filters) {
    if (f.name == name) return &f;
  }
  return nullptr;
}

std::vector<std::string> SafetyFilterNames() {
  Registry& r = TheRegistry();
  std::lock_guard<std::mutex> lock(r.mutex);
  std::vector<std::string> names;
  for (const SafetyFilterDefinition& f : r.filters) names.push_back(f.name);
  return names;
}

std::string SafetyFilterChoices() {
  std::string choices = "none";
  for (const std::string& name : SafetyFilterNames()) choices += ", " + name;
  return choices;
}

void RegisterSafetyFilter(SafetyFilterDefinition filter) {
  if (filter.name.empty() || filter.name == "none") throw std::invalid_argument("a safety filter needs a name other than 'none'");
  if (!filter.make) throw std::invalid_argument("safety filter '" + filter.name + "' has no factory");
  Registry& r = TheRegistry();
  std::lock_guard<std::mutex> lock(r.mutex);
  for (const SafetyFilterDefinition& f : r.filters) {
    if (f.name == filter.name) throw std::invalid_argument("safety filter '" + filter.name + "' is already registered");
  }
  r.filters.push_back(std::move(filter));
}

}  // namespace flotilla
