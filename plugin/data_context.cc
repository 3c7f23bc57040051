#include "flotilla/data_context.h"

#include <cstdint>
#include <cstring>
#include <stdexcept>

namespace flotilla {
namespace {

// a finite value no model's user data holds by chance, then the address in two exact halves
constexpr double kTag = 0x1.f1071ab5c0ffeep-777;

}  // namespace

void SetDataContext(const mjModel* m, mjData* d, DataContext* context) {
  if (m->nuserdata < kDataContextSlots) throw std::logic_error("the model has no room for a data context (nuserdata)");
  mjtNum* slot = d->userdata + m->nuserdata - kDataContextSlots;
  const auto address = reinterpret_cast<uintptr_t>(context);
  slot[0] = kTag;
  slot[1] = static_cast<double>(static_cast<uint32_t>(address & 0xffffffffu));
  slot[2] = static_cast<double>(static_cast<uint32_t>(static_cast<uint64_t>(address) >> 32));
}

DataContext* GetDataContext(const mjModel* m, const mjData* d) {
  if (m->nuserdata < kDataContextSlots) return nullptr;
  const mjtNum* slot = d->userdata + m->nuserdata - kDataContextSlots;
  if (slot[0] != kTag) return nullptr;
  const uint64_t address = static_cast<uint64_t>(slot[1]) | (static_cast<uint64_t>(slot[2]) << 32);
  return reinterpret_cast<DataContext*>(static_cast<uintptr_t>(address));
}

}  // namespace flotilla
