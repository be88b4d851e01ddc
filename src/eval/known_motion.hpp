// Clips whose truth is known: a virtual camera moving over a real photo with chosen homographies, and
// stills repeated with sensor noise. The tests check the coherence metrics of DESIGN.md against these, and
// `impasto bench` paints them beside real clips.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace impasto {

// How the camera moves per frame, in pixels of the output frame. Defaults: a diagonal pan, a slow zoom in,
// a slight roll and a mild keystone that grows over time, like a hand-held camera walking forward.
struct CameraPath {
    cv::Point2d panPerFrame{3.0, 1.5};
    double zoomPerFrame = 0.01;        // the view is 1% closer every frame (scale 1.01^t)
    double rotationDegPerFrame = 0.3;
    cv::Point2d perspectivePerFrame{2e-6, 1e-6};  // the homography's bottom row, per pixel, grows by this
    int supersample = 2;  // render at n times the size and average n x n blocks: less aliasing than plain bilinear
};

struct KnownMotionClip {
    std::vector<cv::Mat> frames;       // CV_8UC3, RGB
    std::vector<cv::Matx33d> toNext;   // toNext[t] maps pixel coordinates of frame t to frame t+1 (frames - 1)
    std::vector<cv::Matx33d> toPhoto;  // frame t's pixel coordinates to those of `photo`
    cv::Mat photo;                     // the photo as resampled so that every view lies inside it
};

// The photo is resampled (area-averaged when shrinking, cubic when growing) so that every frame's view stays
// at least 2 px inside it: no frame shows a border. Throws impasto::Error when the photo cannot be read.
KnownMotionClip makeKnownMotionClip(const std::string& photoPath, cv::Size size, int frames,
                                    const CameraPath& path = {});

// Applies a homography to a point.
// A hand-held camera's small step as a homography of frame coordinates: pan (6, -4) px, zoom 1.02 and
// 0.7 degrees of rotation about the centre, mild perspective (scaled so every size tilts alike).
cv::Matx33d cameraStep(cv::Size size);

cv::Point2d applyHomography(const cv::Matx33d& h, cv::Point2d p);

// Independent Gaussian noise of standard deviation sigma (0-255 scale) on every channel, rounded and clamped;
// the same seed gives the same noise on every platform.
cv::Mat addSensorNoise(const cv::Mat& rgb8, double sigma, uint64_t seed);

// `frames` copies of the still, each with its own noise (seeds 1, 2, ...).
std::vector<cv::Mat> stillWithNoise(const cv::Mat& rgb8, int frames, double sigma);

// Writes the frames through FrameSink (a video or a printf pattern).
void writeClip(const std::vector<cv::Mat>& frames, const std::string& path, double fps);

}  // namespace impasto
