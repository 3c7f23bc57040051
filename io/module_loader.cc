#include "flotilla/module_loader.h"

#include <dlfcn.h>
#include <unistd.h>

#include <climits>
#include <cstdlib>
#include <filesystem>
#include <stdexcept>
#include <vector>

namespace flotilla {

namespace {

std::vector<std::string> Candidates(const std::string& file_name, const char* env) {
  std::vector<std::string> candidates;
  if (const char* file = std::getenv(env); file && *file) {
    candidates.push_back(file);
  } else {
    char self[PATH_MAX];
    const ssize_t n = readlink("/proc/self/exe", self, sizeof(self) - 1);
    const std::string here = n > 0 ? std::filesystem::path(std::string(self, static_cast<size_t>(n))).parent_path().string() : ".";
    candidates = {here + "/" + file_name, here + "/" FLOTILLA_MODULE_RELATIVE "/" + file_name};
  }
  return candidates;
}

}  // namespace

void CheckModuleExists(const std::string& file_name, const char* env) {
  std::string tried;
  for (const std::string& file : Candidates(file_name, env)) {
    if (std::filesystem::exists(file)) return;
    tried += (tried.empty() ? "" : "; ") + file + ": no such file";
  }
  throw std::runtime_error("cannot load " + file_name + ": " + tried);
}

void* OpenModule(const std::string& file_name, const char* env, const char* entry, bool global) {
  const std::vector<std::string> candidates = Candidates(file_name, env);
  std::string tried;
  for (const std::string& file : candidates) {
    if (!std::filesystem::exists(file)) {
      tried += (tried.empty() ? "" : "; ") + file + ": no such file";
      continue;
    }
    // never closed: its code (vtables among it) is in use until the process ends
    void* handle = dlopen(file.c_str(), RTLD_NOW | (global ? RTLD_GLOBAL : RTLD_LOCAL));
    if (!handle) {
      const char* why = dlerror();
      tried += (tried.empty() ? "" : "; ") + std::string(why ? why : file + ": cannot be loaded");
      continue;
    }
    void* symbol = dlsym(handle, entry);
    if (!symbol) throw std::runtime_error(file + ": is not Flotilla's " + file_name + " (no " + entry + ")");
    return symbol;
  }
  throw std::runtime_error("cannot load " + file_name + ": " + tried);
}

}  // namespace flotilla
