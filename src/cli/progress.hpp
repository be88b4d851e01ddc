// Progress of a long paint on stderr: frame i/N, frames per second, time left. Shown when stderr
// is a terminal or --progress asks for it; --quiet silences it.
#pragma once

#include <chrono>
#include <cstdio>
#include <string>

namespace impasto::cli {

class Progress {
public:
    Progress(bool enabled, int total) : enabled_(enabled), total_(total), start_(std::chrono::steady_clock::now()) {}
    ~Progress() { done(); }

    void frame(int done);
    void done();

private:
    bool enabled_;
    int total_;  // <= 0 when unknown
    bool printed_ = false;
    std::chrono::steady_clock::time_point start_;
};

}  // namespace impasto::cli
