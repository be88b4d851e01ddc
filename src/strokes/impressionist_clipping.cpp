#include "strokes/impressionist_clipping.hpp"

#include <cmath>

#include <opencv2/imgproc.hpp>

#include "base/error.hpp"
#include "strokes/impressionist_sampling.hpp"
#include "strokes/parallel_tasks.hpp"

namespace impasto {

cv::Mat impressionistIntensity(const cv::Mat& rgb8) {
    if (rgb8.empty() || rgb8.depth() != CV_8U || (rgb8.channels() != 3 && rgb8.channels() != 4))
        throw Error("impressionist: expected an 8-bit RGB or RGBA frame");
    // §3.A step 1, [Foley84] weights; an alpha channel gets weight 0. In float: no 8-bit rounding.
    cv::Mat weights = cv::Mat::zeros(1, rgb8.channels(), CV_32F);
    weights.at<float>(0, 0) = 0.30f;
    weights.at<float>(0, 1) = 0.59f;
    weights.at<float>(0, 2) = 0.11f;
    cv::Mat f, intensity;
    rgb8.convertTo(f, CV_32F);
    cv::transform(f, intensity, weights);
    return intensity;
}

cv::Mat clippingMagnitude(const cv::Mat& intensity, float sigma) {
    if (intensity.type() != CV_32F) throw Error("clippingMagnitude: expected a CV_32F intensity image");
    // A fresh output: blurring into a header that shares the caller's intensity would overwrite it.
    cv::Mat blurred;
    if (sigma > 0.f)
        cv::GaussianBlur(intensity, blurred, cv::Size(0, 0), sigma, sigma, cv::BORDER_REPLICATE);
    else
        blurred = intensity;
    cv::Mat gx, gy, magnitude;
    cv::Sobel(blurred, gx, CV_32F, 1, 0, 3, 1.0, 0.0, cv::BORDER_REPLICATE);
    cv::Sobel(blurred, gy, CV_32F, 0, 1, 3, 1.0, 0.0, cv::BORDER_REPLICATE);
    cv::magnitude(gx, gy, magnitude);
    return magnitude;
}

namespace {

// One half of Appendix A: the distance from the centre, whose magnitude is `atCentre`, to the clipped
// end along `dir`.
float growHalf(glm::vec2 centre, float atCentre, glm::vec2 dir, float halfLength,
               const BilinearReader<float>& magnitude, bool peaksOnly) {
    float last = atCentre;
    float reached = 0.f;
    bool climbed = false;
    while (reached < halfLength) {
        // Unit steps; the last one may be shorter so the stroke reaches exactly half its length.
        const float next = std::min(reached + 1.f, halfLength);
        const float sample = magnitude(centre + dir * next);
        if (sample < last && (!peaksOnly || climbed)) break;  // step f: an edge lies between
        if (sample > last) climbed = true;
        reached = next;
        last = sample;
        if (halfLength - reached < 1e-3f) break;
    }
    return reached;
}

float follow(float running, float sample, Following f) {
    const bool small = running >= 0.f && std::abs(sample - running) <= f.follow;
    return small ? running + (sample - running) * f.weight : sample;
}

// Appendix A for one stroke, reading the magnitude through `read`.
void clipWith(ImpressionistStroke& s, const BilinearReader<float>& read, const ImpressionistParams& p,
              Following following) {
    const glm::vec2 dir = s.direction;
    const float half = 0.5f * s.length;
    if (!p.clip) {
        s.end1 = s.centre + dir * half;
        s.end2 = s.centre - dir * half;
        return;
    }
    // Ends never cross the centre: a stroke clipped to nothing is still drawn as a disc of its radius.
    const float atCentre = read(s.centre);
    s.reach1 = follow(s.reach1, growHalf(s.centre, atCentre, dir, half, read, p.clipAtPeaksOnly), following);
    s.reach2 = follow(s.reach2, growHalf(s.centre, atCentre, -dir, half, read, p.clipAtPeaksOnly), following);
    s.end1 = s.centre + dir * s.reach1;
    s.end2 = s.centre - dir * s.reach2;
}

}  // namespace

void clipStroke(ImpressionistStroke& s, const cv::Mat& magnitude, const ImpressionistParams& p, Following following) {
    clipWith(s, BilinearReader<float>(magnitude), p, following);
}

void clipStrokes(std::span<ImpressionistStroke> strokes, const cv::Mat& magnitude, const ImpressionistParams& p,
                 Following following) {
    if (p.clip && magnitude.type() != CV_32F) throw Error("clipStrokes: expected a CV_32F magnitude image");
    const BilinearReader<float> read(magnitude);
    forEachItem(
        strokes, kStrokesPerTask,
        [&](const ImpressionistStroke& s) {
            if (p.clip) read.prefetch(s.centre);
        },
        [&](ImpressionistStroke& s) { clipWith(s, read, p, following); });
}

}  // namespace impasto
