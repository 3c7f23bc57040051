#include "flotilla/law_library.h"

#include <dlfcn.h>
#include <sys/stat.h>

#include <cxxabi.h>

#include <cerrno>
#include <cstring>
#include <map>
#include <mutex>

#include "flotilla/law_api.h"

namespace flotilla {
namespace {

// what one library's registration gave
class Collector final : public LawRegistrar {
 public:
  void Add(LawDefinition law) override { laws.push_back(std::move(law)); }
  void Fail(const std::string& message) override {
    if (failure.empty()) failure = message;
  }
  std::vector<LawDefinition> laws;
  std::string failure;
};

struct Loaded {
  std::mutex mutex;
  std::map<std::pair<dev_t, ino_t>, std::vector<std::string>> names;  // by file
  std::map<void*, std::string> handles;                              // the files loaded, by dlopen handle
};

Loaded& GetLoaded() {
  static Loaded* loaded = new Loaded;  // never destroyed, as the libraries are never unloaded
  return *loaded;
}

struct Handle {
  void* library = nullptr;
  ~Handle() {
    if (library) dlclose(library);
  }
};

}  // namespace

bool IsLawLibraryLoaded(const std::string& path) {
  struct stat file;
  if (path.empty() || stat(path.c_str(), &file) != 0) return false;
  Loaded& loaded = GetLoaded();
  std::lock_guard<std::mutex> lock(loaded.mutex);
  return loaded.names.count(std::make_pair(file.st_dev, file.st_ino)) > 0;
}

std::vector<std::string> LoadLawLibrary(const std::string& path) {
  const std::string what = "law library '" + path + "'";
  struct stat file;
  if (path.empty()) throw LawLibraryError("law library: the path is empty");
  if (stat(path.c_str(), &file) != 0) throw LawLibraryError(what + ": " + std::strerror(errno));
  if (!S_ISREG(file.st_mode)) throw LawLibraryError(what + ": not a regular file");
  Loaded& loaded = GetLoaded();
  std::lock_guard<std::mutex> lock(loaded.mutex);
  const auto key = std::make_pair(file.st_dev, file.st_ino);
  if (auto it = loaded.names.find(key); it != loaded.names.end()) return it->second;

  // dlopen searches the library path for a bare name: a path names this file
  const std::string open_path = path.find('/') == std::string::npos ? "./" + path : path;
  Handle handle;
  handle.library = dlopen(open_path.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!handle.library) {
    const char* error = dlerror();
    throw LawLibraryError(what + ": cannot be loaded: " + (error ? error : "unknown error"));
  }
  // dlopen hands back a loaded library for a path it has seen, even when the file was replaced since
  if (auto it = loaded.handles.find(handle.library); it != loaded.handles.end()) {
    dlclose(handle.library);
    handle.library = nullptr;
    throw LawLibraryError(what + ": another file was loaded from this path before ('" + it->second +
                          "'), and a process loads a library once: start a new process to load the new file");
  }
  auto version = reinterpret_cast<int (*)()>(dlsym(handle.library, "flotilla_law_api_version"));
  auto layout = reinterpret_cast<uint64_t (*)()>(dlsym(handle.library, "flotilla_law_api_layout"));
  auto enter = reinterpret_cast<void (*)(LawRegistrar*)>(dlsym(handle.library, "flotilla_register_laws"));
  if (!version || !layout || !enter) {
    throw LawLibraryError(what + ": not a Flotilla law library (no FLOTILLA_LAW_LIBRARY entry points: "
                          "flotilla_law_api_version, flotilla_law_api_layout, flotilla_register_laws)");
  }
  if (const int v = version(); v != FLOTILLA_LAW_API_VERSION) {
    throw LawLibraryError(what + ": built against law API version " + std::to_string(v) + ", and this Flotilla's is " +
                          std::to_string(FLOTILLA_LAW_API_VERSION) + ": rebuild the library against this Flotilla");
  }
  if (layout() != LawApiLayout()) {
    throw LawLibraryError(what + ": built against law API version " + std::to_string(FLOTILLA_LAW_API_VERSION) +
                          " with different type sizes (another Flotilla build or compiler): rebuild the library "
                          "against this Flotilla");
  }
  Collector collector;
  enter(&collector);
  if (!collector.failure.empty()) throw LawLibraryError(what + ": registering its laws failed: " + collector.failure);
  if (collector.laws.empty()) {
    throw LawLibraryError(what + ": registers no laws (a law registers through FLOTILLA_LAW_LIBRARY's registrar; "
                          "RegisterLaw or LawRegistration inside a library reach the library's own copy)");
  }
  std::vector<std::string> names;
  for (LawDefinition& law : collector.laws) {
    names.push_back(law.name);
    // a check that throws is a refusal that names the law and its library, not a bare what()
    if (law.check) {
      law.check = [check = std::move(law.check), origin = "law '" + law.name + "' of " + what](const LawGains& gains) {
        try {
          return check(gains);
        } catch (const std::exception& e) {
          return origin + ": its gain check threw: " + e.what();
        } catch (abi::__forced_unwind&) {
          throw;  // a thread being ended
        } catch (...) {
          return origin + ": its gain check threw an exception that is not a std::exception";
        }
      };
    }
  }
  try {
    RegisterLaws(std::move(collector.laws));
  } catch (const std::invalid_argument& e) {
    throw LawLibraryError(what + ": " + e.what());
  }
  loaded.handles.emplace(handle.library, path);
  handle.library = nullptr;  // its code is in the registry now: never unloaded
  loaded.names.emplace(key, names);
  return names;
}

}  // namespace flotilla
