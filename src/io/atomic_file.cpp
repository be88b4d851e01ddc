#include "io/atomic_file.hpp"

#include <atomic>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <system_error>

#include <unistd.h>

#include "base/error.hpp"

namespace impasto {
namespace fs = std::filesystem;

namespace {

// Hidden (leading dot) so that folder scans for image sequences skip it; pid plus a counter so that
// two writers of the same target, in one process or in two, never share a temporary.
std::string temporaryNameFor(const fs::path& target) {
    static std::atomic<unsigned> counter{0};
    const std::string name = target.filename().string();
    const std::string tmpName = "." + name + ".tmp-" + std::to_string(::getpid()) + "-" +
                                std::to_string(counter.fetch_add(1)) + target.extension().string();
    return (target.parent_path() / tmpName).string();
}

}  // namespace

AtomicFile::AtomicFile(std::string targetPath)
    : target_(std::move(targetPath)), temp_(temporaryNameFor(fs::path(target_))) {}

AtomicFile::~AtomicFile() {
    if (!done_) discard();
}

void AtomicFile::discard() noexcept {
    std::error_code ignored;
    fs::remove(temp_, ignored);
    done_ = true;
}

void AtomicFile::commit() {
    if (done_) throw Error("cannot write '" + target_ + "': temporary file already committed or discarded");
    std::error_code ec;
    fs::rename(temp_, target_, ec);
    if (ec) {
        discard();
        throw Error("cannot write '" + target_ + "': " + ec.message());
    }
    done_ = true;
}

void writeTextAtomic(const std::string& path, const std::string& text) {
    AtomicFile file(path);
    {
        std::ofstream out(file.tempPath(), std::ios::binary | std::ios::trunc);
        if (!out) throw Error("cannot write '" + path + "': " + std::strerror(errno));
        out.write(text.data(), std::streamsize(text.size()));
        out.flush();
        if (!out) throw Error("cannot write '" + path + "': write failed (disk full?)");
    }
    file.commit();
}

void checkWritableTarget(const std::string& path) {
    namespace fs = std::filesystem;
    const fs::path target(path);
    const fs::path folder = target.parent_path().empty() ? fs::path(".") : target.parent_path();
    const std::string where = "cannot write '" + path + "': folder '" + folder.string() + "' ";
    std::error_code ec;
    const auto folderStatus = fs::status(folder, ec);
    if (!fs::exists(folderStatus)) throw Error(where + "does not exist");
    if (!fs::is_directory(folderStatus)) throw Error(where + "is not a folder");
    if (::access(folder.c_str(), W_OK | X_OK) != 0) throw Error(where + "is not writable");
    if (fs::is_directory(fs::status(target, ec))) throw Error("cannot write '" + path + "': it is an existing folder");
}

void prepareOutputFolder(const std::string& dir, const std::string& option) {
    std::error_code ec;
    if (fs::exists(dir, ec) && !fs::is_directory(dir, ec))
        throw UsageError(option + " '" + dir + "' is a file, not a folder");
    fs::create_directories(dir, ec);
    if (ec) throw Error("cannot create the " + option + " folder '" + dir + "': " + ec.message());
}

}  // namespace impasto
