// Safety filters: between a vessel's law and its actuators, a filter changes the law's command as
// little as it can so that the vessel keeps clear of the others and of the obstacles. A filter
// sees only what the vessel measures (the sense stage builds its SafetyObservation: neighbours
// within range and nearby obstacles, with the run's sensor noise). A filter is a SafetyFilter
// class and one SafetyFilterDefinition in the registry; `flotilla/safety` chooses it.
#ifndef FLOTILLA_SAFETY_FILTER_H_
#define FLOTILLA_SAFETY_FILTER_H_

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "flotilla/actuators.h"
#include "flotilla/controllers.h"

namespace flotilla {

// What came of a command: the input to actuate, and whether and how far it was changed.
struct SafetyOutcome {
  ControlInput input;
  bool active = false;  // the command broke a barrier condition and was changed
  // > 0: no input met every barrier condition within the actuator limits, and they were relaxed by
  // this much (m/s^2 of hand-point acceleration); the guarantee does not hold then
  double slack = 0;
};

struct SafetyParameters {
  double distance = 0;  // m kept between footprints
  double range = 0;     // m between safety points (and from one to an obstacle) within which it acts
  double rate = 2;      // 1/s: how fast a barrier may be approached (both poles of the barrier's dynamics)
  double point = 0.5;   // where the safety point is (SafetyPoint)
};

// What a filter's factory gets for one vessel.
struct SafetyContext {
  const HullParameters& hull;
  const ActuatorLimits* limits;  // null: none
  double offset;                 // c: its safety point's body x (SafetyPoint)
  double reach;                  // of its own footprint about its safety point
  SafetyParameters parameters;
};

class SafetyFilter {
 public:
  virtual ~SafetyFilter() = default;
  // must keep no state between calls (RK4 calls it at stage states); allocates nothing
  virtual SafetyOutcome Filter(const SafetyObservation& observation, const ControlInput& command) const = 0;
};

struct SafetyFilterDefinition {
  std::string name;     // what flotilla/safety says
  std::string summary;  // one line
  std::function<std::unique_ptr<SafetyFilter>(const SafetyContext&)> make;
};

// The filter called `name`, or null; the names of all, built-in first ("cbf").
const SafetyFilterDefinition* FindSafetyFilter(const std::string& name);
std::vector<std::string> SafetyFilterNames();
// "none, cbf, ...": what flotilla/safety and --safety take, for messages
std::string SafetyFilterChoices();
// Adds a filter; throws std::invalid_argument for a taken or empty name or a missing factory.
void RegisterSafetyFilter(SafetyFilterDefinition filter);

// The built-in control-barrier-function filter (cbf_filter.cc).
SafetyFilterDefinition BarrierFilterDefinition();

}  // namespace flotilla

#endif  // FLOTILLA_SAFETY_FILTER_H_
