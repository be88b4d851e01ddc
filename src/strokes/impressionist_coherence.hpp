// Frame-to-frame coherence of the impressionist style (Litwinowicz 1997 §3.C): strokes ride the dense
// optical flow; a Delaunay triangulation of their centres (plus the image corners) adds strokes where
// they grew sparse and deletes them where they piled up (beyond the paper, by default: sparse means a gap
// wider than coverRadiusPx, and a stroke the mesh does not need goes too); new strokes are spread through
// the old drawing order. The CPU keeps this list; colour, orientation and clipping are re-sampled every frame.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <vector>

#include <opencv2/core/mat.hpp>
#include <opencv2/core/matx.hpp>

#include "base/params.hpp"
#include "strokes/impressionist_delaunay.hpp"
#include "strokes/impressionist_orientation.hpp"
#include "strokes/impressionist_stroke.hpp"

namespace impasto {

struct ImpressionistUpdateStats {
    size_t movedOut = 0;  // pushed out of the frame by the flow
    size_t added = 0;     // new strokes from the split rule (area bound, coverRadiusPx)
    size_t deleted = 0;   // closer than closenessPx to a stroke in front of them, or not needed (redundantFraction)
    int refineRounds = 0;
    double triangulateMs = 0.0;  // move + Delaunay + add + delete + reorder
    double orientationMs = 0.0;
    double clippingMs = 0.0;     // edge image + clipping
    double colourMs = 0.0;
};

// A stroke moveAddDelete took out (pushed out of the frame or deleted), as it was before the move: as
// the last frame painted it.
struct RemovedStroke {
    ImpressionistStroke stroke;
    // The nearest stroke before it in the last frame's order that stays, by id; none: nothing before it stays.
    std::optional<uint32_t> after;
};

// What a frame's strokes are shaded from. The CPU makes all three from the frame (prepareShading);
// the GPU path can fill them from its own passes.
struct ImpressionistShading {
    cv::Mat colourSource;  // CV_32FC3 RGB 0..255 (impressionistColourSource), or the CV_8UC3 RGB frame
    // The most a perturbed colour may be, on 0..255: white for an 8-bit frame; a frame of more depth
    // (colourSource passing 255 where it holds more than white) keeps its highlights.
    float colourCeiling = 255.f;
    cv::Mat directions;    // CV_32FC2 unit stroke directions (orientationField); empty if constantAngle
    // Or the filled tensor pyramid (the pull-push, GPU or host side), sampled at each stroke's centre;
    // used when it has levels, in place of `directions`.
    TensorPyramid field;
    cv::Mat magnitude;     // CV_32F Sobel magnitude for clipping (clippingMagnitude); empty if !clip
};

class ImpressionistStrokeSet {
public:
    static inline const cv::Matx23f kNoMotion{1, 0, 0, 0, 1, 0};

    ImpressionistStrokeSet(ImpressionistParams params, uint64_t seed, GradientFillHook pullPush = {});

    // A fresh painting of rgb8 (the first frame, or after a cut): the initial grid in random order.
    ImpressionistUpdateStats restart(const cv::Mat& rgb8);

    // The next frame: flow (CV_32FC2, previous -> current, pixels, the frame's size) moves the centres;
    // then add, delete, reorder (§3.C), and shade from rgb8. `shared` is the part of the motion the
    // whole frame shares (dominantMotion of the tracked features, previous -> current frame): every centre follows
    // it exactly, however slow, and only the flow's local rest goes through the noise dead zone
    // (flowNoisePx). The identity leaves all of the motion local.
    ImpressionistUpdateStats advance(const cv::Mat& rgb8, const cv::Mat& flow, const cv::Matx23f& shared = kNoMotion);

    // The halves of restart() and advance(), for a caller that shades from GPU-made images: place() is the
    // fresh grid without shading.
    void place(int width, int height);
    // `removed`, if given, gets the strokes it takes out, in the last frame's order.
    ImpressionistUpdateStats moveAddDelete(const cv::Mat& flow, const cv::Matx23f& shared = kNoMotion,
                                           std::vector<RemovedStroke>* removed = nullptr);
    void shade(const ImpressionistShading& shading, ImpressionistUpdateStats* stats = nullptr);
    // moveAddDelete, then shade from what makeShading returns, with the same strokes as the two calls.
    // The mesh work is mostly one thread's; makeShading (the frame's fields) runs beside it, then the
    // strokes that stay are shaded in chunks on every thread that comes free, and the new ones last. Its
    // colour, orientation and clipping times are summed over the threads they ran on; triangulateMs is
    // the move's and the mesh's own.
    ImpressionistUpdateStats advance(const cv::Mat& flow, const cv::Matx23f& shared,
                                     const std::function<ImpressionistShading()>& makeShading,
                                     std::vector<RemovedStroke>* removed = nullptr);
    ImpressionistShading prepareShading(const cv::Mat& rgb8, ImpressionistUpdateStats* stats = nullptr) const;

    // Drawing order: index 0 is drawn first (the back).
    const std::vector<ImpressionistStroke>& strokes() const { return strokes_; }
    uint32_t nextId() const { return nextId_; }
    int width() const { return width_; }
    int height() const { return height_; }

private:
    ImpressionistParams params_;
    uint64_t seed_;
    GradientFillHook pullPush_;
    std::vector<ImpressionistStroke> strokes_;
    uint32_t nextId_ = 0;
    uint64_t frame_ = 0;
    int width_ = 0, height_ = 0;
    // moveAddDelete's record of the strokes it takes out, kept between frames so that it allocates
    // nothing: per place in the last order, the stroke's centre before the move, its id, whether it
    // goes; and per stroke still in the frame after the move, its place in the last order.
    struct LastPlace {
        glm::vec2 centre;
        uint32_t id;
        bool gone;
    };
    std::vector<LastPlace> last_;
    std::vector<size_t> lastIndex_;
    // The strokes that stay as the last frame shaded them, while advance() shades them before it knows
    // which of them go: a deleted one is taken out as it was last painted.
    std::vector<ImpressionistStroke> unshaded_;
    // moveAddDelete's steps: the centres moved (and those pushed out taken out), what the mesh adds and
    // deletes, and the new drawing order; `shading`, when given, shades the new strokes.
    struct Moved;
    struct Plan;
    Moved moveCentres(const cv::Mat& flow, const cv::Matx23f& shared, std::vector<RemovedStroke>* removed,
                      ImpressionistUpdateStats& stats);
    Plan planAddDelete(const Moved& moved, ImpressionistUpdateStats& stats);
    void reorder(Plan& plan, Moved& moved, std::vector<RemovedStroke>* removed, const ImpressionistShading* shading,
                 ImpressionistUpdateStats& stats);
    void shadeStrokes(const ImpressionistShading& shading, std::span<ImpressionistStroke> strokes,
                      ImpressionistUpdateStats* stats) const;
    // The Delaunay mesh of the centres, kept from frame to frame, and per stroke its vertex there (-1:
    // none yet); place() starts it afresh.
    std::optional<StrokeMesh> mesh_;
    std::vector<int> vertex_;
};

}  // namespace impasto
