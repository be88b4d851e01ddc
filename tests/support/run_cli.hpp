// Runs the impasto executable as a user would and captures what it says.
#pragma once

#include <filesystem>
#include <string>

namespace impasto::testing {

struct CliRun {
    int exitCode = -1;
    std::string out, err;
};

// args: appended to the executable's path as they are (quote them yourself). The child runs with
// IMPASTO_VALIDATION=1, and any validation message in its stderr fails the calling test.
CliRun runImpasto(const std::string& args);

// A path in single quotes for the shell command line runImpasto() builds.
// (Appended rather than "'" + ... + "'": GCC 12 warns falsely of an overlapping memcpy there, bug 105329.)
inline std::string quoted(const std::filesystem::path& p) {
    std::string q(1, '\'');
    q += p.string();
    q += '\'';
    return q;
}

// A fresh empty folder for one test.
std::filesystem::path freshDir(const std::string& name);

std::string readFile(const std::filesystem::path& p);
int lineCount(const std::string& text);

}  // namespace impasto::testing
