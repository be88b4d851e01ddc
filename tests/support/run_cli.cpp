#include "support/run_cli.hpp"

#include <sys/wait.h>

#include <cstdlib>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

namespace impasto::testing {
namespace {

constexpr const char* kValidationPrefix = "impasto: vulkan validation:";

}  // namespace

std::string readFile(const std::filesystem::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
}

int lineCount(const std::string& text) {
    int n = 0;
    for (char c : text) n += c == '\n';
    return n;
}

std::filesystem::path freshDir(const std::string& name) {
    auto dir = std::filesystem::temp_directory_path() / ("impasto_test_" + name + "_" + std::to_string(::getpid()));
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    return dir;
}

CliRun runImpasto(const std::string& args) {
    static int counter = 0;
    auto dir = std::filesystem::temp_directory_path();
    std::string tag = std::to_string(::getpid()) + "_" + std::to_string(counter++);
    auto outPath = dir / ("impasto_cli_out_" + tag), errPath = dir / ("impasto_cli_err_" + tag);
    // Validation with synchronization validation on in the child as in the tests themselves, whatever
    // the caller's environment says.
    std::string cmd = std::string("IMPASTO_VALIDATION=1 ") + IMPASTO_EXE + " " + args + " </dev/null >" +
                      outPath.string() + " 2>" + errPath.string();
    int status = std::system(cmd.c_str());
    CliRun r;
    r.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    r.out = readFile(outPath);
    r.err = readFile(errPath);
    std::filesystem::remove(outPath);
    std::filesystem::remove(errPath);
    // Any message of the validation layer fails the test that ran the command (gpu::Context prints each
    // as "impasto: vulkan validation: ...").
    for (size_t at = r.err.find(kValidationPrefix); at != std::string::npos; at = r.err.find(kValidationPrefix, at + 1))
        ADD_FAILURE() << "impasto " << args << " reported a validation message: "
                      << r.err.substr(at, r.err.find('\n', at) - at);
    return r;
}

}  // namespace impasto::testing
