// The one exception type inside Impasto. The CLI turns it into a single line on stderr and the
// exit code it carries; the embedding API catches it at its boundary and returns a result instead.
#pragma once

#include <stdexcept>
#include <string>
#include <utility>

namespace impasto {

class Error : public std::runtime_error {
public:
    // exitCode: 1 = the work failed (I/O, device, data); 2 = the caller asked for something invalid.
    explicit Error(std::string msg, int exitCode = 1)
        : std::runtime_error(std::move(msg)), exitCode_(exitCode) {}

    int exitCode() const noexcept { return exitCode_; }

private:
    int exitCode_;
};

// A bad option, preset, config key or output name: nothing was attempted yet.
struct UsageError : Error {
    explicit UsageError(std::string msg) : Error(std::move(msg), 2) {}
};

}  // namespace impasto
