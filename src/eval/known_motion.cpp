#include "eval/known_motion.hpp"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "base/error.hpp"
#include "io/frame_sink.hpp"
#include "io/image_io.hpp"
#include "strokes/rng.hpp"

namespace impasto {
namespace {

cv::Matx33d translation(double x, double y) { return {1, 0, x, 0, 1, y, 0, 0, 1}; }
cv::Matx33d scaling(double s) { return {s, 0, 0, 0, s, 0, 0, 0, 1}; }
cv::Matx33d rotation(double radians) {
    const double c = std::cos(radians), s = std::sin(radians);
    return {c, -s, 0, s, c, 0, 0, 0, 1};
}

// Frame t's pixels to world coordinates: world units are output pixels at t = 0, centred on the view's
// starting centre. The keystone acts in the frame's centred coordinates, then zoom, roll and pan.
cv::Matx33d frameToWorld(const CameraPath& path, cv::Size size, int t) {
    const double zoom = std::pow(1.0 + path.zoomPerFrame, t);
    const double roll = path.rotationDegPerFrame * t * CV_PI / 180.0;
    const cv::Matx33d keystone(1, 0, 0, 0, 1, 0, path.perspectivePerFrame.x * t, path.perspectivePerFrame.y * t, 1);
    const cv::Point2d centre((size.width - 1) / 2.0, (size.height - 1) / 2.0);
    return translation(path.panPerFrame.x * t, path.panPerFrame.y * t) * rotation(roll) * scaling(1.0 / zoom) *
           keystone * translation(-centre.x, -centre.y);
}

}  // namespace

cv::Point2d applyHomography(const cv::Matx33d& h, cv::Point2d p) {
    const cv::Vec3d q = h * cv::Vec3d(p.x, p.y, 1.0);
    return {q[0] / q[2], q[1] / q[2]};
}

KnownMotionClip makeKnownMotionClip(const std::string& photoPath, cv::Size size, int frames, const CameraPath& path) {
    const cv::Mat original = readImageRgb8(photoPath);
    KnownMotionClip clip;

    // How far from the world origin any view reaches decides how large the photo must be.
    double reachX = 0, reachY = 0;
    std::vector<cv::Matx33d> toWorld;
    for (int t = 0; t < frames; ++t) {
        toWorld.push_back(frameToWorld(path, size, t));
        for (cv::Point2d corner : {cv::Point2d(-0.5, -0.5), cv::Point2d(size.width - 0.5, -0.5),
                                   cv::Point2d(-0.5, size.height - 0.5),
                                   cv::Point2d(size.width - 0.5, size.height - 0.5)}) {
            const cv::Point2d w = applyHomography(toWorld.back(), corner);
            reachX = std::max(reachX, std::abs(w.x));
            reachY = std::max(reachY, std::abs(w.y));
        }
    }
    // One world unit becomes one photo pixel; 2 px of margin keep bilinear taps off the edge.
    const double factor = std::max((2 * reachX + 6) / original.cols, (2 * reachY + 6) / original.rows);
    const cv::Size photoSize(int(std::ceil(original.cols * factor)), int(std::ceil(original.rows * factor)));
    cv::resize(original, clip.photo, photoSize, 0, 0, factor < 1 ? cv::INTER_AREA : cv::INTER_CUBIC);
    const cv::Matx33d worldToPhoto = translation((photoSize.width - 1) / 2.0, (photoSize.height - 1) / 2.0);

    const int n = std::max(1, path.supersample);
    // Pixel i of the output covers supersampled pixels n*i .. n*i+n-1, whose centres average to n*i + (n-1)/2.
    const cv::Matx33d superToFrame(1.0 / n, 0, -(n - 1) / (2.0 * n), 0, 1.0 / n, -(n - 1) / (2.0 * n), 0, 0, 1);
    for (int t = 0; t < frames; ++t) {
        clip.toPhoto.push_back(worldToPhoto * toWorld[size_t(t)]);
        cv::Mat big, frame;
        cv::warpPerspective(clip.photo, big, clip.toPhoto.back() * superToFrame, {size.width * n, size.height * n},
                            cv::INTER_LINEAR | cv::WARP_INVERSE_MAP, cv::BORDER_REPLICATE);
        if (n > 1)
            cv::resize(big, frame, size, 0, 0, cv::INTER_AREA);  // an exact n x n box average
        else
            frame = big;
        clip.frames.push_back(frame);
    }
    for (int t = 0; t + 1 < frames; ++t)
        clip.toNext.push_back(clip.toPhoto[size_t(t) + 1].inv() * clip.toPhoto[size_t(t)]);
    return clip;
}

cv::Mat addSensorNoise(const cv::Mat& rgb8, double sigma, uint64_t seed) {
    CV_Assert(rgb8.depth() == CV_8U);
    StrokeRng rng(seed);
    auto uniform = [&] { return (double(rng.next() >> 11) + 0.5) * (1.0 / 9007199254740992.0); };  // (0, 1)
    cv::Mat out = rgb8.clone();
    const int values = out.cols * out.channels();
    for (int y = 0; y < out.rows; ++y) {
        uint8_t* row = out.ptr<uint8_t>(y);
        for (int i = 0; i < values; i += 2) {
            // Box-Muller: two independent normals per pair of uniforms.
            const double r = sigma * std::sqrt(-2.0 * std::log(uniform())), a = 2.0 * CV_PI * uniform();
            row[i] = cv::saturate_cast<uint8_t>(std::lround(row[i] + r * std::cos(a)));
            if (i + 1 < values) row[i + 1] = cv::saturate_cast<uint8_t>(std::lround(row[i + 1] + r * std::sin(a)));
        }
    }
    return out;
}

std::vector<cv::Mat> stillWithNoise(const cv::Mat& rgb8, int frames, double sigma) {
    std::vector<cv::Mat> clip;
    for (int t = 0; t < frames; ++t) clip.push_back(addSensorNoise(rgb8, sigma, uint64_t(t) + 1));
    return clip;
}

void writeClip(const std::vector<cv::Mat>& frames, const std::string& path, double fps) {
    if (frames.empty()) throw Error("cannot write '" + path + "': the clip has no frames");
    VideoInfo info;
    info.width = frames.front().cols;
    info.height = frames.front().rows;
    info.fps = fps;
    auto sink = FrameSink::create(path, info);
    for (const auto& f : frames) sink->write(f);
    sink->finish();
}

cv::Matx33d cameraStep(cv::Size size) {
    const double cx = size.width / 2.0, cy = size.height / 2.0;
    const double zoom = 1.02, angle = 0.7 * CV_PI / 180.0;
    const cv::Matx33d centre(1, 0, -cx, 0, 1, -cy, 0, 0, 1);
    const cv::Matx33d turn(zoom * std::cos(angle), -zoom * std::sin(angle), 0, zoom * std::sin(angle),
                           zoom * std::cos(angle), 0, 0, 0, 1);
    const cv::Matx33d back(1, 0, cx + 6.0, 0, 1, cy - 4.0, 0, 0, 1);  // pan (6, -4) px
    const double scale = 1024.0 / size.width;                          // same tilt at every size
    const cv::Matx33d tilt(1, 0, 0, 0, 1, 0, 1.5e-5 * scale, -1.0e-5 * scale, 1);
    return back * tilt * turn * centre;
}

}  // namespace impasto
