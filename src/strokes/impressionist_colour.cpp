#include "strokes/impressionist_colour.hpp"

#include <algorithm>

#include <glm/common.hpp>
#include <opencv2/imgproc.hpp>

#include "base/error.hpp"
#include "strokes/impressionist_sampling.hpp"
#include "strokes/parallel_tasks.hpp"

namespace impasto {

cv::Mat impressionistColourSource(const cv::Mat& rgb8) {
    if (rgb8.empty() || rgb8.depth() != CV_8U || (rgb8.channels() != 3 && rgb8.channels() != 4))
        throw Error("impressionist: expected an 8-bit RGB or RGBA frame");
    cv::Mat rgb = rgb8;
    if (rgb8.channels() == 4) cv::cvtColor(rgb8, rgb, cv::COLOR_RGBA2RGB);
    cv::Mat f;
    rgb.convertTo(f, CV_32FC3);
    return f;
}

namespace {

// An 8-bit source read as floats, as a float one would be (impressionist_sampling.hpp).
template <class T>
using ColourReader = BilinearReader<T, cv::Vec3f>;

template <class T>
glm::vec3 sampleAt(const ImpressionistStroke& s, const ColourReader<T>& source) {
    const cv::Vec3f c = source(s.centre);
    return {c[0], c[1], c[2]};
}

glm::vec3 perturb(const ImpressionistStroke& s, glm::vec3 sample, float ceiling) {
    return glm::clamp((sample + s.dColour) * s.dIntensity, 0.f, ceiling) / 255.f;
}

template <class T>
void colourWith(std::span<ImpressionistStroke> strokes, const ColourReader<T>& source, Following following,
                float ceiling) {
    forEachItem(
        strokes, kStrokesPerTask, [&](const ImpressionistStroke& s) { source.prefetch(s.centre); },
        [&](ImpressionistStroke& s) {
            const glm::vec3 sample = sampleAt(s, source);
            const glm::vec3 change = glm::abs(sample - s.sampledColour);
            const bool small = s.sampledColour.x >= 0.f && std::max({change.x, change.y, change.z}) <= following.follow;
            s.sampledColour = small ? s.sampledColour + (sample - s.sampledColour) * following.weight : sample;
            s.colour = perturb(s, s.sampledColour, ceiling);
        });
}

}  // namespace

glm::vec3 strokeColour(const ImpressionistStroke& s, const cv::Mat& source, float ceiling) {
    const glm::vec3 sample = source.depth() == CV_8U ? sampleAt(s, ColourReader<cv::Vec3b>(source))
                                                     : sampleAt(s, ColourReader<cv::Vec3f>(source));
    return perturb(s, sample, ceiling);
}

void colourStrokes(std::span<ImpressionistStroke> strokes, const cv::Mat& source, Following following,
                   float ceiling) {
    if (source.type() != CV_32FC3 && source.type() != CV_8UC3)
        throw Error("colourStrokes: expected a CV_32FC3 or CV_8UC3 colour source");
    if (source.depth() == CV_8U)
        colourWith(strokes, ColourReader<cv::Vec3b>(source), following, ceiling);
    else
        colourWith(strokes, ColourReader<cv::Vec3f>(source), following, ceiling);
}

}  // namespace impasto
