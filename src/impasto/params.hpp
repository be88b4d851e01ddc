// Every parameter of a painting, with the defaults a newcomer gets. Plain data: no Vulkan, no OpenCV.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

namespace impasto {

enum class Style { Curly, Impressionist };
enum class ColourSpace { Rgb, Hsv };
enum class Tessellation { Fixed, Adaptive };  // Fixed = Chen 2011 §3.3: 4 samples per B-spline segment

// Region detail classes (Chen 2011 §3): from the summed edge magnitude of each layer region.
enum class DetailClass : uint8_t { Textureless = 0, Middle = 1, High = 2 };

// Tensor field construction (Chen 2011 §3.1).
struct FieldParams {
    float edgeThreshold = 0.2f;   // Sobel magnitude P (luminance in [0,1]) below which a pixel holds no tensor
    int regionPx = 4;             // side of a pyramid base region
    float fillSigma = 1.0f;       // radial weight exp(-d/sigma) of the 5x5 fill window, d in regions
    float detailMiddle = 0.15f;   // mean P over a layer region at or above which it is "middle-detailed"
    float detailHigh = 0.30f;     // ... and "highly detailed"
};

// Brush properties of one painting layer (Chen 2011 §3.3, after Hertzmann 1998).
struct LayerParams {
    std::string name;
    float cellPx = 16.f;            // anchor grid spacing and region size of this layer
    float widthPx = 16.f;           // stroke width
    float stepPx = 8.f;             // length of one travel step
    int minSteps = 2;               // colour and angle stops are ignored before this many steps
    int maxSteps = 16;
    float colourThreshold = 40.f;   // stop when the colour differs more than this (0-255 RGB distance, or HSV)
    ColourSpace colourSpace = ColourSpace::Rgb;
    float cutoffDeg = 30.f;         // stop when two successive directions differ more than this
    int fieldLevel = 1;             // pyramid level whose tensors guide this layer (0 = finest)
    float blurSigma = 4.f;          // blur of the reference image that strokes take colours from
    DetailClass minDetail = DetailClass::Textureless;  // regions below this class get no anchors here
};

struct LightParams {
    glm::vec3 direction{-0.4f, -0.5f, 0.77f};  // towards the light, in image space (x right, y down, z up)
    float bumpStrength = 1.5f;                 // scales the height differences of the bump normal
    float diffuse = 0.55f;
    float specular = 0.12f;
    float shininess = 24.f;
};

struct CurlyParams {
    FieldParams field;
    std::vector<LayerParams> layers;  // coarse to fine
    float anchorJitter = 0.3f;        // anchors move up to this fraction of a cell from the grid centre
    Tessellation tessellation = Tessellation::Adaptive;
    float adaptiveTolerancePx = 0.35f;  // adaptive: max distance of the curve from a quad's chord
    float adaptiveMaxLengthPx = 48.f;   // adaptive: longest quad along the stroke
    int brushCount = 4;               // procedural brush styles in use
    LightParams light;
};

// Feature tracking between consecutive frames (Chen 2011 §3.2.2): Harris corners matched by SIFT
// descriptors as in the paper, or tracked by pyramidal Lucas-Kanade.
enum class TrackerKind { Sift, Klt };

struct TrackerParams {
    TrackerKind kind = TrackerKind::Klt;
    int maxCorners = 500;           // strongest Harris corners kept per frame
    float cornerFraction = 0.2f;    // corner threshold = this x the frame's strongest response (Fig. 6: max/5)
    float minSpacingPx = 10.f;      // no two kept corners closer than this
    float ratio = 0.75f;            // SIFT: Lowe's ratio test, best / second-best descriptor distance
    float forwardBackwardPx = 1.0f; // KLT: largest round-trip error of a forward then backward track
    int kltWindow = 21;             // KLT: side of the search window in pixels
    int kltLevels = 3;              // KLT: pyramid levels above the full-size image
};

// Frame-to-frame coherence of the curly style (Chen 2011 §3.2, §3.4) and what video users ask for
// beyond the paper: fades instead of pops, steady colours, optional deliberate boil.
struct CoherenceParams {
    bool enabled = true;             // false: every frame painted from scratch (the flickering baseline)
    float reshapeWeight = 0.5f;      // §3.4: weight of the previous frame's shape in the blend
    int fadeFrames = 4;              // new strokes fade in and retiring strokes fade out over this many frames
    float colourSmoothing = 0.3f;    // weight of this frame's colour in a stroke's running colour
    float minAnchorSpacing = 0.3f;   // density: a stroke closer than this x cellPx to an older one retires
    float boilPx = 0.f;              // deliberate per-frame anchor jitter (0 = steady)
    int minMatches = 8;              // fewer feature matches than this: tracking is lost, anchors stay
    float cutThreshold = 0.45f;      // Bhattacharyya distance of colour histograms above which a cut repaints
};

struct PaintParams {
    Style style = Style::Curly;
    uint64_t seed = 1;
    glm::vec3 canvas{1.0f, 1.0f, 1.0f};  // canvas colour under the strokes, in [0,1]
    CurlyParams curly;
    TrackerParams tracker;
    CoherenceParams coherence;
};

// The default three layers: coarse strokes everywhere, finer ones only where the image has detail.
std::vector<LayerParams> defaultCurlyLayers();
PaintParams defaultParams();

}  // namespace impasto
