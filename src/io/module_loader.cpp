#include "io/module_loader.hpp"

#include <dlfcn.h>

#include <filesystem>
#include <system_error>
#include <vector>

#include "base/error.hpp"

namespace impasto {
namespace fs = std::filesystem;

void* loadModuleEntry(const std::string& fileName, const char* entry, const std::string& buildPath,
                      const std::string& what) {
    std::vector<fs::path> candidates;
    std::error_code ec;
    const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
    if (!ec) {
        candidates.push_back(exe.parent_path() / fileName);
        candidates.push_back(exe.parent_path().parent_path() / "lib" / "impasto" / fileName);
    }
    if (!buildPath.empty()) candidates.push_back(buildPath);
    std::string tried;
    for (const fs::path& path : candidates) {
        if (!fs::exists(path, ec)) continue;
        void* module = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
        if (!module) {
            tried += std::string(tried.empty() ? "" : "; ") + dlerror();
            continue;
        }
        if (void* symbol = dlsym(module, entry)) return symbol;
        tried += std::string(tried.empty() ? "" : "; ") + path.string() + " has no " + entry;
    }
    if (tried.empty())
        tried = "no " + fileName + " beside " + exe.string() + ", in ../lib/impasto" +
                (buildPath.empty() ? std::string() : " or at " + buildPath);
    throw Error("cannot load " + what + ": " + tried);
}

}  // namespace impasto
