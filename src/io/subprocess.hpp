// Runs an external program (ffprobe, ffmpeg) with an argument vector, never through a shell, so that
// file names with spaces or quotes need no escaping.
#pragma once

#include <optional>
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

// A program running beside the caller, its stdout and stderr appended to a log file. Destroyed while it
// still runs, it is sent SIGTERM and reaped, so a caller that fails leaves no orphan behind.
class ChildProcess {
public:
    // argv[0] is looked up on $PATH; `setEnv` ("NAME=value") are added to the caller's environment and
    // `unsetEnv` (names) left out of it. Error when the program or the log cannot be opened.
    ChildProcess(const std::vector<std::string>& argv, const std::string& logPath,
                 const std::vector<std::string>& setEnv = {}, const std::vector<std::string>& unsetEnv = {});
    ~ChildProcess();
    ChildProcess(const ChildProcess&) = delete;
    ChildProcess& operator=(const ChildProcess&) = delete;

    // Without blocking: its exit status once it has ended (128 + signal when killed), else nullopt.
    std::optional<int> poll();
    int pid() const { return pid_; }

private:
    int pid_ = -1;
    std::optional<int> status_;
};

}  // namespace impasto
