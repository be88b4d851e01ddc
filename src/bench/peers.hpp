// Other painterly filters run on the same frames as ours, so that `impasto bench` can put their speed (and,
// through the frames they return, their steadiness) next to ours. Frames in and out are CV_8UC3, RGB order.
#pragma once

#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>

namespace impasto {

struct PeerResult {
    std::string name;                 // e.g. "gmic fx_brushify"
    std::vector<cv::Mat> frames;      // one per input frame, same size, CV_8UC3 RGB
    std::vector<double> msPerFrame;   // wall time of the filter alone, one per frame
    std::string skipped;              // non-empty (one line, why) when the peer could not run; frames empty
};

// All three throw impasto::Error for an input frame that is empty or not CV_8UC3.

// OpenCV contrib `xphoto::oilPainting(src, dst, 7, 1)`.
PeerResult runOilPainting(const std::vector<cv::Mat>& rgbFrames);

// OpenCV photo `cv::stylization` with its default sigma_s = 60, sigma_r = 0.45.
PeerResult runStylization(const std::vector<cv::Mat>& rgbFrames);

// The G'MIC command line, one process per frame, through PNG files in workDir (created when missing; the
// files are removed afterwards). Each frame's time is the whole process run, start-up included, because
// that is what a user of the command pays. Skipped, with the reason, when gmic is not on $PATH, when workDir
// holds a character gmic would substitute, or when gmic fails or returns another size; an image file that
// cannot be written or read back throws impasto::Error.
PeerResult runGmicBrushify(const std::vector<cv::Mat>& rgbFrames, const std::string& workDir);

}  // namespace impasto
