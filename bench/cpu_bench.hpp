// What the CPU bench tools (cpu_stages, impressionist_mesh) share: callgrind's start and stop, and their
// arguments and input, FRAMES.rgb WIDTH HEIGHT [FRAMES], the raw RGB frames bench/cpu_bench.sh writes.
#pragma once

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <vector>

#include <opencv2/core/mat.hpp>
#if __has_include(<valgrind/callgrind.h>)
#include <valgrind/callgrind.h>
#else  // without valgrind's headers (apt-get install valgrind) the counts cover the whole run
#define CALLGRIND_START_INSTRUMENTATION
#define CALLGRIND_STOP_INSTRUMENTATION
#endif

namespace impasto::bench {

// The frames; on bad arguments or input, one line on stderr and exit code 2 (usage) or 1 (input).
inline std::vector<cv::Mat> readRawFrames(int argc, char** argv, const char* tool, int defaultFrames) {
    if (argc < 4) {
        std::fprintf(stderr, "usage: %s FRAMES.rgb WIDTH HEIGHT [FRAMES]\n", tool);
        std::exit(2);
    }
    const int width = std::atoi(argv[2]), height = std::atoi(argv[3]);
    const int wanted = argc > 4 ? std::atoi(argv[4]) : defaultFrames;
    if (width < 16 || height < 16 || wanted < 2) {
        std::fprintf(stderr, "%s: need WIDTH, HEIGHT >= 16 and at least 2 frames\n", tool);
        std::exit(2);
    }
    std::ifstream in(argv[1], std::ios::binary);
    if (!in) {
        std::fprintf(stderr, "%s: cannot read %s\n", tool, argv[1]);
        std::exit(1);
    }
    std::vector<cv::Mat> frames;
    for (int i = 0; i < wanted; ++i) {
        cv::Mat rgb(height, width, CV_8UC3);
        if (!in.read(reinterpret_cast<char*>(rgb.data), std::streamsize(rgb.total() * 3))) break;
        frames.push_back(rgb);
    }
    if (frames.size() < 2) {
        std::fprintf(stderr, "%s: %s holds fewer than 2 frames of %dx%d RGB\n", tool, argv[1], width, height);
        std::exit(1);
    }
    return frames;
}

}  // namespace impasto::bench
