#include "io/media_backend.hpp"

#include "io/module_loader.hpp"

namespace impasto {
namespace {

const MediaBackend* loadBackend() {
    using Entry = const MediaBackend* (*)();
    const auto entry = reinterpret_cast<Entry>(loadModuleEntry("libimpasto_media.so", IMPASTO_MEDIA_ENTRY,
                                                               IMPASTO_MEDIA_MODULE,
                                                               "the media module that reads and writes this format"));
    return entry();
}

}  // namespace

const MediaBackend& mediaBackend() {
    static const MediaBackend* backend = loadBackend();
    return *backend;
}

}  // namespace impasto
