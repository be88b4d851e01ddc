// Stroke orientation (Litwinowicz 1997 §3.B): strokes run normal to the gradient of a smoothed image;
// where the gradient nearly vanishes its direction is meaningless and is interpolated from the good
// gradients around it.
//
// Orientations are axial (a stroke at θ is the stroke at θ + 180°), while gradients flip sign across
// every ridge and valley. So the fills interpolate the doubled angle (cos 2θ, sin 2θ) of the stroke
// direction rather than (Gx, Gy) as the paper does: averaging g and -g would give zero, averaging their
// doubled angles gives the shared orientation. (Up to the magnitude weighting this is the structure
// tensor the curly style's pull-push pyramid fills, so the GPU fill can stand in for ThinPlate.)
#pragma once

#include <functional>
#include <span>

#include <glm/vec2.hpp>
#include <opencv2/core/mat.hpp>

#include "base/params.hpp"
#include "field/tensor_pyramid.hpp"
#include "strokes/impressionist_stroke.hpp"

namespace impasto {

// §3.B: "a radius 4 pixels greater" than the clipping Gaussian. The paper blurs with a cubic B-spline
// approximation of the Gaussian; such a spline of standard deviation σ reaches zero at 2√3 σ, which is
// the radius we add orientationExtraRadiusPx to: σ_o = σ_clip + extra / (2√3) (1.5 px -> 2.65 px).
float orientationBlurSigma(const ImpressionistParams& params);

// (Gx, Gy), CV_32FC2: OpenCV's unnormalised 3x3 Sobel of the intensity (0..255, see
// impressionistIntensity) blurred with orientationBlurSigma. That scale is the one the paper's
// near-zero test |Gx| < 3 and |Gy| < 3 was tuned on (the classic [Jain95] mask).
cv::Mat orientationGradient(const cv::Mat& intensity, const ImpressionistParams& params);

// The standard deviation of one component of orientationGradient where the intensity is white noise of
// standard deviation 1: the root of the sum of squares of the blur-then-Sobel kernel.
float gradientNoiseGain(const ImpressionistParams& params);

// §3.B's near-zero threshold on frames with noise of standard deviation `noiseSigma` (0..255, as
// noiseSigma measures it; negative: not measured): nearZeroGradient, or directionToNoise times the
// noise's own gradient where that is larger.
float nearZeroThreshold(const ImpressionistParams& params, double noiseSigma);

// CV_8U, 255 where |Gx| < threshold and |Gy| < threshold (§3.B), else 0.
cv::Mat nearZeroGradientMask(const cv::Mat& gradient, float threshold);

// CV_32FC2 unit stroke directions (the gradient turned by +90°); (0, 0) where the gradient is exactly 0.
cv::Mat strokeDirections(const cv::Mat& gradient);

// A fill: gets the gradient and the near-zero mask, returns CV_32FC2 unit stroke directions at every
// pixel (sign free). The GPU tensor pull-push plugs in here.
using GradientFillHook = std::function<cv::Mat(const cv::Mat& gradient, const cv::Mat& nearZero)>;

// §3.B, [Franke79]: a thin-plate spline through the good doubled angles next to the near-zero regions.
// A global spline is O(n³) in its centres, so the good pixels within `reachPx` of a near-zero one are
// thinned on a grid to at most maxPoints (the strongest gradient per cell), solved once, evaluated on a
// grid of `evalStepPx` around the near-zero pixels and interpolated bilinearly between its nodes.
cv::Mat fillThinPlate(const cv::Mat& gradient, const cv::Mat& nearZero, int maxPoints, float fallbackAngleDeg = 45.f,
                      int evalStepPx = 4, int reachPx = 6);

// The CPU pull-push of the doubled angles (good pixels weight 1, near-zero 0; pull by 2x2 weighted means,
// push back where the weight is below 1): the reference for the GPU tensor pyramid.
cv::Mat fillPullPush(const cv::Mat& gradient, const cv::Mat& nearZero, float fallbackAngleDeg = 45.f);

// The whole of §3.B: gradient of the wider blur, near-zero test (nearZeroThreshold of `noiseSigma`),
// fill. PullPush uses `pullPush` when given (the GPU pyramid), else fillPullPush. Returns CV_32FC2 unit
// stroke directions.
cv::Mat orientationField(const cv::Mat& intensity, const ImpressionistParams& params, GradientFill fill,
                         const GradientFillHook& pullPush = {}, double noiseSigma = -1.0);

// The stroke orientation at px (radians): the direction field sampled bilinearly in doubled-angle form.
float sampleStrokeAngle(const cv::Mat& directions, glm::vec2 px);

// The stroke's direction at the field angle (or params.angleDeg when constantAngle, Color Plates 2-3) + dAngle.
// `directions` may be empty when constantAngle. The field angle is the stroke's running heading, which
// follows the sampled one as `following` says (follow in radians, the axial difference; 0 = the paper).
void orientStrokes(std::span<ImpressionistStroke> strokes, const cv::Mat& directions,
                   const ImpressionistParams& params, Following following = {});

// The same with the field sampled at each stroke's centre from the tensor pyramid's finest level (its
// tensor interpolated bilinearly, then turned into the stroke's doubled angle), instead of from a
// per-pixel direction image.
void orientStrokes(std::span<ImpressionistStroke> strokes, const TensorPyramid& field,
                   const ImpressionistParams& params, Following following = {});

// The doubled-angle stroke direction (cos 2φ, sin 2φ) the pyramid gives at px: the tensor
// P (cos 2θ, sin 2θ) of the gradient angle θ, turned by 90° (negated) and normalised; (1, 0) where it is 0
// (strokeDirectionOf's direction).
glm::vec2 doubledStrokeAt(const TensorPyramid& field, glm::vec2 px);

}  // namespace impasto
