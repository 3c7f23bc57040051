// A law library built against another law API version.
#include <cstdint>

extern "C" __attribute__((visibility("default"))) int flotilla_law_api_version() { return 999; }
extern "C" __attribute__((visibility("default"))) uint64_t flotilla_law_api_layout() { return 0; }
extern "C" __attribute__((visibility("default"))) void flotilla_register_laws(void*) {}
