// Runs an external program (ffprobe, ffmpeg) with an argument vector, never through a shell, so that
// file names with spaces or quotes need no escaping.
#pragma once

#include <string>
#include <vector>

namespace impasto {

// The full path of an executable named `name` on $PATH, or "" when there is none.
std::string findProgram(const std::string& name);

struct ProgramResult {
    int exitCode = -1;  // 128 + signal when it was killed; 127 when it could not be started
    std::string out, err;
};

// argv[0] is looked up on $PATH. stdin is /dev/null; stdout and stderr are captured.
ProgramResult runProgram(const std::vector<std::string>& argv);

}  // namespace impasto
