#include "io/media_backend.hpp"

#include <dlfcn.h>

#include <filesystem>
#include <system_error>
#include <vector>

#include "base/error.hpp"

namespace impasto {
namespace fs = std::filesystem;

namespace {

const MediaBackend* loadBackend() {
    std::vector<fs::path> candidates;
    std::error_code ec;
    const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
    if (!ec) {
        candidates.push_back(exe.parent_path() / "libimpasto_media.so");
        candidates.push_back(exe.parent_path().parent_path() / "lib" / "impasto" / "libimpasto_media.so");
    }
    candidates.push_back(IMPASTO_MEDIA_MODULE);
    std::string tried;
    for (const fs::path& path : candidates) {
        if (!fs::exists(path, ec)) continue;
        void* module = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
        if (!module) {
            tried += std::string(tried.empty() ? "" : "; ") + dlerror();
            continue;
        }
        using Entry = const MediaBackend* (*)();
        const auto entry = reinterpret_cast<Entry>(dlsym(module, IMPASTO_MEDIA_ENTRY));
        if (entry) return entry();
        tried += std::string(tried.empty() ? "" : "; ") + path.string() + " has no " IMPASTO_MEDIA_ENTRY;
    }
    if (tried.empty()) tried = "no libimpasto_media.so beside " + exe.string() + " or in " IMPASTO_MEDIA_MODULE;
    throw Error("cannot load the media module that reads and writes this format: " + tried);
}

}  // namespace

const MediaBackend& mediaBackend() {
    static const MediaBackend* backend = loadBackend();
    return *backend;
}

}  // namespace impasto
