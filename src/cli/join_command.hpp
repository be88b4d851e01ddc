// `impasto join OUTPUT CHUNKS... [--input IN] [--frames N] [--seam dissolve|cut]`: the chunks of a film
// painted with `paint --range A:B --overlap W` made one film again (src/farm/chunk_join), every frame
// checked to be there, with the input's frame rate and sound.
#pragma once

#include <string>
#include <vector>

#include <CLI/CLI.hpp>

namespace impasto::cli {

struct JoinOptions {
    std::string output;
    std::vector<std::string> chunks;
    std::string input;        // the clip that was painted: its frame count, frame rate and sound
    int frames = 0;           // the film's frame count when known better than the input states it; 0 = the input's
    std::string seam = "dissolve";
    bool quiet = false, progress = false;
};

void addJoinCommand(CLI::App& app, JoinOptions& options);
int runJoin(const JoinOptions& options);

}  // namespace impasto::cli
