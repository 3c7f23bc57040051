// What an engine's mjData carries for MuJoCo's process-wide callbacks (mjcb_passive,
// mjcb_control), so that each finds its own parts from the (m, d) MuJoCo hands it: no registry,
// nothing per thread. The last kDataContextSlots entries of d->userdata hold a tag and the
// context's address; the engine makes room for them (nuserdata) in the models it compiles.
#ifndef FLOTILLA_DATA_CONTEXT_H_
#define FLOTILLA_DATA_CONTEXT_H_

#include <mujoco/mujoco.h>

#include "flotilla/vessel_state.h"

namespace flotilla {

class Hydrodynamics;

struct DataContext {
  const Hydrodynamics* hydrodynamics = nullptr;  // what mjcb_passive applies to d
  int first_vessel = 0;                          // d's vessel k is the fleet's first_vessel + k
  void (*control)(void* target, const mjModel* m, mjData* d, int first_vessel) = nullptr;  // mjcb_control's
  void* control_target = nullptr;
  long passives = 0, controls = 0;  // how many times each was applied to d (one each per forward pass)
  const KnownHeading* headings = nullptr;  // by vessel k, what the engine computed this stage, or null
};

inline constexpr int kDataContextSlots = 3;

// Writes the tag and the address into d's last slots; m->nuserdata must be at least
// kDataContextSlots (throws std::logic_error otherwise). The context must outlive d's steps.
void SetDataContext(const mjModel* m, mjData* d, DataContext* context);
// d's context, or null when d carries none (data a user made and steps by hand)
DataContext* GetDataContext(const mjModel* m, const mjData* d);

}  // namespace flotilla

#endif  // FLOTILLA_DATA_CONTEXT_H_
