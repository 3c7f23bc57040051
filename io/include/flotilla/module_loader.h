// Parts of Flotilla that pull in many shared libraries (the renderer: OSMesa and FFmpeg; MPI)
// are modules, opened on first use rather than at every start of the program.
#ifndef FLOTILLA_MODULE_LOADER_H_
#define FLOTILLA_MODULE_LOADER_H_

#include <string>

namespace flotilla {

// Opens module `file_name` (RTLD_NOW, RTLD_GLOBAL when `global`, never closed) from the executable's directory (the build
// tree) or, installed, from ../lib/flotilla beside it; the variable `env`, when set, names the
// file instead. Returns the address of its `entry` symbol. Throws std::runtime_error naming each
// file tried and what the dynamic loader said.
// `global`: its libraries' symbols for what they open in turn (Open MPI's components).
void* OpenModule(const std::string& file_name, const char* env, const char* entry, bool global = false);

// Throws OpenModule's error when none of the files it would try exists: a cheap early check
// before a long run that opens the module at its end.
void CheckModuleExists(const std::string& file_name, const char* env);

}  // namespace flotilla

#endif  // FLOTILLA_MODULE_LOADER_H_
