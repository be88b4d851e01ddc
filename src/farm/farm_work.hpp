// A farm run's work folder, on storage every node sees at the same path: the plan (plan.json), the two
// job scripts every scheduler runs (paint.sbatch: one chunk per array task; join.sbatch), their logs
// (logs/), and the painted chunks (chunk_000/f_000000.png ..., with the film's frame numbers). A chunk
// is painted into a hidden folder of its own and renamed into place when whole, so a chunk folder is
// complete or absent, and a task that dies leaves nothing the join would read.
#pragma once

#include <string>
#include <vector>

#include "farm/chunk_plan.hpp"

namespace impasto {

struct FarmPlan {
    std::string input, output;      // absolute paths
    int chunksAsked = 0, overlap = 0;
    std::vector<std::string> look;  // the `impasto paint` options every chunk is painted with
    int frames = 0;                 // the film's, counted
    double fps = 25;
    std::vector<int> cuts;          // scene cuts found
    std::vector<Chunk> chunks;

    // Same input, output, chunks, overlap and look: a rerun of the same farm command.
    bool sameRequest(const FarmPlan& o) const;
};

class FarmWork {
public:
    explicit FarmWork(std::string folder);

    const std::string& folder() const { return folder_; }
    std::string planPath() const;
    std::string paintScript() const;
    std::string joinScript() const;
    std::string logFolder() const;
    std::string chunkFolder(int k) const;
    std::string chunkPattern(int k) const;  // chunk_003/f_%06d.png

    // The plan of an earlier run, if the folder holds one; Error when it cannot be read.
    bool readPlan(FarmPlan& plan) const;
    // Creates the folder and logs/, writes plan.json and both scripts (atomically). `impasto` is the
    // program the tasks run, by absolute path.
    void write(const FarmPlan& plan, const std::string& impasto) const;

    // Chunks whose folder holds every frame they paint; a chunk folder with files missing is removed
    // (and said in `notes`), so that it is painted again.
    std::vector<bool> paintedChunks(const FarmPlan& plan, std::vector<std::string>& notes) const;
    // Frames painted so far, of whole chunks and of those being painted: for progress lines. Only the
    // folders being painted are listed, so a long film's chunks cost no scans of the shared storage.
    int framesOnDisk(const FarmPlan& plan) const;

private:
    std::string folder_;
};

// `text` in single quotes for bash, any quote inside closed, escaped and reopened.
std::string shellQuote(const std::string& text);

}  // namespace impasto
