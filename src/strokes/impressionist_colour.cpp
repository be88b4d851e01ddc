#include "strokes/impressionist_colour.hpp"

#include <glm/common.hpp>
#include <opencv2/imgproc.hpp>

#include "impasto/error.hpp"
#include "strokes/impressionist_sampling.hpp"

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

glm::vec3 strokeColour(const ImpressionistStroke& s, const cv::Mat& source) {
    const cv::Vec3f c = sampleBilinear<cv::Vec3f>(source, s.centre);
    const glm::vec3 perturbed = (glm::vec3(c[0], c[1], c[2]) + s.dColour) * s.dIntensity;
    return glm::clamp(perturbed, 0.f, 255.f) / 255.f;
}

void colourStrokes(std::vector<ImpressionistStroke>& strokes, const cv::Mat& source) {
    if (source.type() != CV_32FC3) throw Error("colourStrokes: expected a CV_32FC3 colour source");
    for (auto& s : strokes) s.colour = strokeColour(s, source);
}

}  // namespace impasto
