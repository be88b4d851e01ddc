// Outputs appear whole or not at all: a crash, a full disk or a failed encoder must never leave a
// half-written file under the name a user (or the next tool in a pipeline) will read.
#pragma once

#include <string>

namespace impasto {

// Owns a temporary file next to the target, in the same folder so that the final rename() stays on one
// file system and is atomic. The temporary name keeps the target's extension, because image writers pick
// the format from it. Not committed ⇒ the destructor removes the temporary and the target stays as it was.
class AtomicFile {
public:
    explicit AtomicFile(std::string targetPath);
    ~AtomicFile();
    AtomicFile(const AtomicFile&) = delete;
    AtomicFile& operator=(const AtomicFile&) = delete;

    const std::string& targetPath() const { return target_; }
    const std::string& tempPath() const { return temp_; }  // write here, then commit()

    // Renames the temporary over the target; throws impasto::Error (and removes the temporary) on failure.
    void commit();
    // Removes the temporary now, e.g. after a failed write; safe to call twice.
    void discard() noexcept;

private:
    std::string target_;
    std::string temp_;
    bool done_ = false;
};

// Writes text (JSON, CSV ...) to path through an AtomicFile.
void writeTextAtomic(const std::string& path, const std::string& text);

// Before long work: Error (exit 1) when `path` could not be written — its folder missing, not a
// folder or not writable, or the path itself an existing folder. Creates nothing.
void checkWritableTarget(const std::string& path);

// A folder for files written frame by frame, made before any work: UsageError (exit 2) "OPTION 'dir' is
// a file, not a folder", Error (exit 1) when it cannot be created.
void prepareOutputFolder(const std::string& dir, const std::string& option);

}  // namespace impasto
