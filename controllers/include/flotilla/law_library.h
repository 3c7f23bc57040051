// Loading law libraries (law_api.h): shared objects that register formation laws by name.
#ifndef FLOTILLA_LAW_LIBRARY_H_
#define FLOTILLA_LAW_LIBRARY_H_

#include <stdexcept>
#include <string>
#include <vector>

namespace flotilla {

class LawLibraryError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Loads the library at `path` and registers its laws, all or none; returns their names. Loading
// the same file again returns the same names. Throws LawLibraryError naming the file: missing,
// not loadable, not a law library, built against another API version, registering no laws, or a
// law refused by the registry (a taken name ...). A loaded library stays loaded.
std::vector<std::string> LoadLawLibrary(const std::string& path);

// Whether the file at `path` was loaded by LoadLawLibrary (the same file, by device and inode).
bool IsLawLibraryLoaded(const std::string& path);

}  // namespace flotilla

#endif  // FLOTILLA_LAW_LIBRARY_H_
