// A law library that misbehaves: code that runs as soon as it is loaded (it writes the file
// FLOTILLA_TEST_MARKER names), a law whose state is absurdly large, and one whose gain check throws.
#include <flotilla/law_api.h>

#include <cstdio>
#include <cstdlib>
#include <memory>
#include <stdexcept>

namespace {

__attribute__((constructor)) void MarkLoaded() {
  if (const char* path = std::getenv("FLOTILLA_TEST_MARKER")) {
    if (FILE* f = std::fopen(path, "w")) std::fclose(f);
  }
}

class HugeState final : public flotilla::FollowerController {
 public:
  int state_size() const override { return 100000000; }
  bool needs_relative_velocity() const override { return false; }
  flotilla::ControlInput Compute(const flotilla::FollowerObservation&, const double*, double*) const override { return {}; }
};

}  // namespace

FLOTILLA_LAW_LIBRARY(registrar) {
  flotilla::LawDefinition huge;
  huge.name = "huge-state";
  huge.summary = "state_size() = 1e8";
  huge.make = [](const flotilla::LawContext&) { return std::make_unique<HugeState>(); };
  registrar.Add(huge);
  flotilla::LawDefinition exploding;
  exploding.name = "exploding-check";
  exploding.gains = {"k"};
  exploding.summary = "its gain check throws";
  exploding.check = [](const flotilla::LawGains&) -> std::string { throw std::runtime_error("check exploded"); };
  exploding.make = [](const flotilla::LawContext&) { return std::make_unique<HugeState>(); };
  registrar.Add(exploding);
}
