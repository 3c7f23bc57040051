// libFuzzer target: a checkpoint file's body -> ParseCheckpoint. The fuzzer's bytes are framed as
// a checkpoint of this version (magic, format, version) and given the right checksum, so that
// the parser's every field is reached, not only its header. A body that parses must serialise
// back to the same bytes (the format has one encoding per value).
#include <cstdint>
#include <cstdlib>
#include <string>

#include "flotilla/checkpoint.h"
#include "flotilla/hash.h"

namespace {

void U64(std::string* out, uint64_t x) {
  for (int i = 0; i < 8; ++i) out->push_back(static_cast<char>((x >> (8 * i)) & 0xff));
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::string bytes = "FLOTILLA CHECKPOINT\n";
  U64(&bytes, 6);  // the format
  const std::string version = FLOTILLA_VERSION;
  U64(&bytes, version.size());
  bytes += version;
  bytes.append(reinterpret_cast<const char*>(data), size);
  U64(&bytes, flotilla::Fnv1a64(bytes));
  try {
    const flotilla::Checkpoint c = flotilla::ParseCheckpoint(bytes, "fuzz");
    if (flotilla::SerializeCheckpoint(c) != bytes) std::abort();  // a value read is not the value written
  } catch (const flotilla::CheckpointError&) {
  }
  return 0;
}
