// A run's checkpoint: the scene it belongs to, its settings and its whole state (the simulation's
// and the runner's), and how far its trajectory.csv had got, in one binary file written
// atomically. `flotilla run --resume` continues from it exactly: the same bytes as a run never
// stopped. The format: docs/checkpoint.md.
#ifndef FLOTILLA_CHECKPOINT_H_
#define FLOTILLA_CHECKPOINT_H_

#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>

#include "flotilla/runner.h"
#include "flotilla/settings.h"
#include "flotilla/simulation.h"

namespace flotilla {

// a checkpoint that cannot be read or does not belong to what it is used with; the message names
// the file and the reason
class CheckpointError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct Checkpoint {
  std::string flotilla_version;  // SerializeCheckpoint writes its own
  std::string scene_path, scene_fnv1a64;  // the scene file as the run named it, and its bytes' hash
  std::string working_directory;          // where the run was started (a relative scene path is from there)
  bool allow_scene_libraries = false;
  SettingValues settings;  // every setting of the schema as the run used it (RunSettingValues); ResumedSettings sets them
  double checkpoint_every = 0;  // s: the run's interval, kept when it is resumed
  SimulationState simulation;
  RunnerState runner;
  uint64_t csv_bytes = 0;   // trajectory.csv's length at the checkpoint
  uint64_t csv_fnv1a64 = 0;  // and the hash of those bytes
};

// the checkpoint's time step (its setting dt; NaN when it has none)
double CheckpointTimestep(const Checkpoint& checkpoint);

// the file's bytes: a header, the fields in a fixed order (little-endian, doubles as their bits),
// and the FNV-1a hash of all before it
std::string SerializeCheckpoint(const Checkpoint& checkpoint);
// throws CheckpointError naming `path` when the bytes are not a whole checkpoint of this format
// and of this Flotilla version
Checkpoint ParseCheckpoint(std::string_view bytes, const std::string& path);

// The file at `path`, read whole and parsed: a regular file (not a link, a FIFO or a directory) of
// at most 64 GiB. Throws CheckpointError naming it (a missing one: "no checkpoint to resume from").
Checkpoint ReadCheckpointFile(const std::string& path);

// Throws CheckpointError unless the checkpoint fits the scene as loaded (same file hash, same
// agents) and the settings as built.
void CheckCheckpointFits(const Checkpoint& checkpoint, const Scene& scene, const std::string& path);

}  // namespace flotilla

#endif  // FLOTILLA_CHECKPOINT_H_
