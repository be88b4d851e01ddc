// The named parameter sets: each spells what it changes from the defaults of params.hpp.
#include <string>
#include <vector>

#include "base/error.hpp"
#include "config/config.hpp"

namespace impasto {
namespace {

struct Preset {
    const char* name;
    PaintParams params;
};

const std::vector<Preset>& presets() {
    static const std::vector<Preset> table{
        {"default", {}},

        // Coarse to fine, as the default layers: coarse layers stop on a smaller turn and tolerate more
        // colour change (Chen 2011 §3.3). The widths stay a little above the cell so neighbours overlap.
        {"fine",
         {.curly = {.layers = {
              {.name = "coarse", .cellPx = 10.f, .widthPx = 15.f, .stepPx = 6.f, .maxSteps = 12,
               .colourThreshold = 34.f, .cutoffDeg = 30.f, .fieldLevel = 1, .blurSigma = 3.5f,
               .minDetail = DetailClass::Textureless},
              {.name = "middle", .cellPx = 8.f, .widthPx = 8.5f, .stepPx = 3.5f, .maxSteps = 12,
               .colourThreshold = 24.f, .cutoffDeg = 42.f, .fieldLevel = 1, .blurSigma = 2.f,
               .minDetail = DetailClass::Middle},
              {.name = "fine", .cellPx = 4.5f, .widthPx = 5.f, .stepPx = 2.f, .maxSteps = 10,
               .colourThreshold = 16.f, .cutoffDeg = 55.f, .fieldLevel = 0, .blurSigma = 1.f,
               .minDetail = DetailClass::Middle},
              {.name = "detail", .cellPx = 3.f, .widthPx = 3.2f, .stepPx = 1.5f, .maxSteps = 8,
               .colourThreshold = 12.f, .cutoffDeg = 65.f, .fieldLevel = 0, .blurSigma = 0.7f,
               .minDetail = DetailClass::High},
          }}}},

        {"bold",
         {.curly = {.layers = {
                        {.name = "coarse", .cellPx = 32.f, .widthPx = 34.f, .stepPx = 12.f, .maxSteps = 20,
                         .colourThreshold = 48.f, .cutoffDeg = 22.f, .fieldLevel = 3, .blurSigma = 7.f,
                         .minDetail = DetailClass::Textureless},
                        {.name = "middle", .cellPx = 16.f, .widthPx = 17.f, .stepPx = 6.f, .maxSteps = 18,
                         .colourThreshold = 34.f, .cutoffDeg = 32.f, .fieldLevel = 2, .blurSigma = 4.f,
                         .minDetail = DetailClass::Middle},
                        {.name = "fine", .cellPx = 8.f, .widthPx = 8.5f, .stepPx = 3.5f, .maxSteps = 14,
                         .colourThreshold = 24.f, .cutoffDeg = 45.f, .fieldLevel = 1, .blurSigma = 2.f,
                         .minDetail = DetailClass::High},
                    },
                    .adaptiveMaxLengthPx = 64.f,
                    .light = {.bumpStrength = 2.6f}}}},

        // What the paper describes literally: 4 samples per B-spline segment (§3.3) and anchors at the
        // centres of the grid regions (§3.2.1).
        {"paper", {.curly = {.anchorJitter = 0.f, .tessellation = Tessellation::Fixed}}},

        // Litwinowicz 1997, Table 1 and §3: the settings of Color Plates 2-5 with every stage on.
        {"impressionist", {.style = Style::Impressionist}},

        // Table 1, Color Plates 6-8: fatter and longer strokes.
        {"fat",
         {.style = Style::Impressionist,
          .impressionist = {.radiusMin = 4.0f, .radiusMax = 4.5f, .lengthMin = 8.f, .lengthMax = 20.f}}},

        // §3.C and §4: Color Plate 5 exactly: radius 1.5-2.0, length 4-10, spacing 2 (76,800 strokes at
        // 640x480), maximal area 2.0, closeness 0.25, clipped, gradient-normal with the paper's
        // thin-plate fill; every addition beyond the paper off.
        {"plate5",
         {.style = Style::Impressionist,
          .impressionist = {.directionToNoise = 0.f,    // the paper's near-zero test alone, frame by frame
                            .nearZeroHysteresis = 0.f,
                            .gradientFill = GradientFill::ThinPlate,
                            .coverRadiusPx = 0.f,       // new strokes by the area bound alone
                            .redundantFraction = 0.f,   // deletion by the closeness test alone
                            .flowNoisePx = 0.f,         // every displacement as the flow gives it
                            .flowTextureToNoise = 0.f,  // ... wherever the frame is flat, too
                            .colourFollow = 0.f,        // colours and directions re-sampled every frame
                            .angleFollowDeg = 0.f,
                            .clipFollowPx = 0.f,
                            .fadeFrames = 0}}},         // strokes pop in and out

        // §4: "a fatter brush stroke radius of 8" gave Color Plate 6. Lengths from Table 1's plates 6-8
        // column; the initial spacing and the area bound grow with the radius so the stroke count stays
        // sane while every pixel is still covered (a radius-8 disc spans 16 px).
        {"plate6",
         {.style = Style::Impressionist,
          .impressionist = {.spacingPx = 4.f,
                            .radiusMin = 8.f,
                            .radiusMax = 8.f,
                            .lengthMin = 8.f,
                            .lengthMax = 20.f,
                            .maxTriangleAreaPx2 = 8.f,
                            .closenessPx = 0.5f,
                            .coverRadiusPx = 3.1f}}},  // the gap bound grows with the spacing (1.55 px at 2)
    };
    return table;
}

}  // namespace

std::vector<std::string> presetNames() {
    std::vector<std::string> names;
    for (const Preset& p : presets()) names.emplace_back(p.name);
    return names;
}

PaintParams presetParams(const std::string& name) {
    for (const Preset& p : presets())
        if (name == p.name) return p.params;
    std::string known;
    for (const auto& n : presetNames()) known += (known.empty() ? "" : ", ") + n;
    throw UsageError("unknown preset '" + name + "': known presets are " + known);
}

}  // namespace impasto
