// Writes a clip whose motion is known: a virtual camera moving over a photo (src/eval/known_motion.hpp),
// as PNG frames or a video, so that `impasto paint` and `impasto eval` can be run on it by hand or by
// bench/curly_coherence.sh.
//   impasto_known_motion_clip PHOTO WxH FRAMES walk|fast|slow OUT
//     walk: the default hand-held walk (pan 3,1.5 px, zoom 1%, roll 0.3 deg a frame, growing keystone)
//     fast: pan 9,-6 px, zoom 2%, roll 1 deg a frame; slow: pan 0.3,0.2 px a frame
//     OUT: a printf pattern (frames/%05d.png) or a video file
#include <cstdio>
#include <exception>
#include <regex>
#include <string>

#include "eval/known_motion.hpp"

using namespace impasto;

int main(int argc, char** argv) {
    if (argc != 6) {
        std::fprintf(stderr, "usage: %s PHOTO WxH FRAMES walk|fast|slow OUT\n", argv[0]);
        return 2;
    }
    std::smatch m;
    const std::string size = argv[2], kind = argv[4];
    if (!std::regex_match(size, m, std::regex("([0-9]+)x([0-9]+)"))) {
        std::fprintf(stderr, "known_motion_clip: size must be WxH, not %s\n", argv[2]);
        return 2;
    }
    CameraPath path;
    if (kind == "fast") path = CameraPath{{9.0, -6.0}, 0.02, 1.0, {0, 0}, 2};
    else if (kind == "slow") path = CameraPath{{0.3, 0.2}, 0.0, 0.0, {0, 0}, 2};
    else if (kind != "walk") {
        std::fprintf(stderr, "known_motion_clip: unknown camera path '%s': expected walk, fast or slow\n", argv[4]);
        return 2;
    }
    try {
        const int frames = std::stoi(argv[3]);
        const auto clip = makeKnownMotionClip(argv[1], {std::stoi(m[1]), std::stoi(m[2])}, frames, path);
        writeClip(clip.frames, argv[5], 25.0);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "known_motion_clip: %s\n", e.what());
        return 1;
    }
    return 0;
}
