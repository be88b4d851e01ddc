// Runs the impasto executable as a user would and captures what it says.
#pragma once

#include <filesystem>
#include <string>

namespace impasto::testing {

struct CliRun {
    int exitCode = -1;
    std::string out, err;
};

// args: appended to the executable's path as they are (quote them yourself).
CliRun runImpasto(const std::string& args);

// A path in single quotes for the shell command line runImpasto() builds.
inline std::string quoted(const std::filesystem::path& p) { return "'" + p.string() + "'"; }

// A fresh empty folder for one test.
std::filesystem::path freshDir(const std::string& name);

std::string readFile(const std::filesystem::path& p);
int lineCount(const std::string& text);

}  // namespace impasto::testing
