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
    float blurSigma = 0.f;        // Gaussian blur of the luminance before the gradient (0 = none)
    // A pixel keeps the frame before's verdict (a tensor or none) unless P passes the threshold by this
    // fraction either way; 0 = each frame on its own. Set by the impressionist style from
    // nearZeroHysteresis, not read from the curly style's config.
    float edgeHysteresis = 0.f;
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
    float reshapeTolerance = 0.5f;   // x stroke width: fresh traces closer than this to the carried shape
                                     // barely move it (sensor noise); 0 = the paper's plain blend
    float stopHysteresis = 0.5f;     // a carried stroke's re-trace: stop thresholds eased by this share up to
                                     // its old length and tightened beyond, so noise does not flip lengths
    int fadeFrames = 6;              // new strokes fade in and retiring strokes fade out over this many frames
    int growFrames = 3;              // a carried stroke grows once its fresh trace has reached a whole step
                                     // further this many frames in a row (a stroke end's memory: one
                                     // frame's longer trace is noise, and growing then cutting back flickers)
    int misfitFrames = 2;            // a carried shape is cut back or re-traced once it has failed to fit
                                     // the frame this many frames in a row
    float colourSmoothing = 0.3f;    // weight of this frame's colour in a stroke's running colour
    float minAnchorSpacing = 0.3f;   // density: a stroke closer than this x cellPx to an older one retires
    float boilPx = 0.f;              // deliberate per-frame anchor jitter (0 = steady)
    int minMatches = 8;              // fewer feature matches than this: tracking is lost, anchors stay
    float cutThreshold = 0.45f;      // Bhattacharyya distance of colour histograms above which a cut repaints
};

// The impressionist style (Litwinowicz 1997). Defaults are the paper's (Table 1, §3.A-C).
enum class ImpressionistBrush { Antialiased, Textured };  // §3.A: antialiased lines, or RGBA brush textures
enum class GradientFill { ThinPlate, PullPush };          // §3.B fill of near-zero gradients: the paper's TPS,
                                                          // or the tensor pull-push pyramid (fast)
enum class FlowMethod { DisUltrafast, DisFast, DisMedium, Farneback };  // §3.C dense optical flow

struct ImpressionistParams {
    float spacingPx = 2.f;            // §3.A: initial stroke centres every this many px in x and y
    float radiusMin = 1.5f;           // Table 1: brush radius (or texture offset) range, px
    float radiusMax = 2.0f;
    float lengthMin = 4.f;            // Table 1: stroke length range, px
    float lengthMax = 10.f;
    float colourJitter = 15.f;        // §3.A: dr, dg, db in [-this, this] on the 0..255 scale
    float intensityMin = 0.85f;       // §3.A: the perturbed colour is scaled by a value in this range
    float intensityMax = 1.15f;
    float angleJitterDeg = 15.f;      // §3.A: dtheta in [-this, this]
    float clipBlurSigma = 1.5f;       // §3.A step 2: the user's Gaussian for edge finding (sigma, px)
    float orientationExtraRadiusPx = 4.f;  // §3.B: the orientation blur's radius exceeds the clipping one by this
    float nearZeroGradient = 3.f;     // §3.B: |Gx| and |Gy| both below this (3x3 Sobel, 0..255) = no direction
    // Not in the paper, whose test is for clean images: on a frame with sensor noise a gradient weaker than
    // this many times the noise's own (the standard deviation of one blurred Sobel component, from the
    // noise measured on the frame before) points where the noise does, and counts as near zero too.
    // 0 = the paper's test alone.
    float directionToNoise = 16.f;
    // Also not in the paper: a pixel's verdict (near zero or not) holds until its gradient passes the
    // threshold by this fraction either way. Gradients at the threshold, common on smooth shading, would
    // otherwise flip with the noise every frame, and every direction filled from them would turn.
    float nearZeroHysteresis = 0.25f;
    bool constantAngle = false;       // Color Plates 2-3: every stroke at angleDeg (+ its dtheta)
    float angleDeg = 45.f;
    GradientFill gradientFill = GradientFill::PullPush;
    int thinPlatePoints = 400;        // ThinPlate: good gradients kept as spline centres (cost ~ this^3)
    bool clip = true;                 // §3.A: clip strokes to edges (false = Color Plate 2)
    bool clipAtPeaksOnly = false;     // false = Appendix A as written (stop at any decrease of the Sobel
                                      // magnitude); true = stop only after passing a magnitude peak
    float endExtendPx = 1.0f;         // §3.A: drawn this far past the clipped end points
    ImpressionistBrush brush = ImpressionistBrush::Antialiased;
    float maxTriangleAreaPx2 = 2.0f;  // §3.C: Delaunay triangles larger than this get new strokes (all of
                                      // them if coverRadiusPx is 0, else those along the frame sides)
    float closenessPx = 0.25f;        // §3.C: of two strokes closer than this, the one further back goes
    // Not in the paper (0 = the area rule everywhere, as in the plate5 preset): new strokes go where a
    // triangle of three stroke centres has a circumcircle wider than this radius, i.e. where a pixel lies
    // further than this from every centre (the area rule stays for the triangles along the frame sides,
    // whose guard vertices are not strokes). The paper's bound of 2 px² is exactly the area of the initial
    // grid's own triangles, and a disordered set of centres needs ~1.6x the grid's density before every
    // triangle is that small (area is a loose proxy for coverage: thin slivers count like fat gaps), so
    // wherever the flow's noise or a passing object stirs the centres the area rule adds strokes that
    // nothing takes out again: over a long clip the count creeps region by region (vtest.avi at 320x240:
    // 19,200 -> 48,862 in 900 frames). Bounding the gap itself keeps coverage tighter than the area rule
    // did (the grid's gap is spacing / sqrt 2 = 1.41 px; on vtest.avi the area rule left gaps up to
    // 1.66 px) at ~1.1-1.25x the grid's density; a stretching grid spreads by up to this / 1.41 before
    // it splits, instead of doubling at once.
    float coverRadiusPx = 1.55f;
    // Not in the paper (0 = off, as in plate5): the converse of the split rule. A stroke whose removal
    // alone would leave every re-triangulated triangle around it within this fraction of its bound
    // (circumradius <= this x coverRadiusPx, area <= this² x maxTriangleAreaPx2) is not needed and goes,
    // back of the display order first. Below 1 no deletion makes a triangle the split rule would split
    // again (no add/delete churn), and the grid is never thinned.
    float redundantFraction = 0.85f;
    FlowMethod flow = FlowMethod::DisFast;
    // Not in the paper, which had a smooth model-based flow: DIS on real video moves static pixels by a
    // few tenths of a pixel of noise. Centres taking those steps random-walk, open gaps the area rule
    // fills and never close (deletion needs 0.25 px), and the count creeps up; a displacement shorter than
    // this stays put instead. 0 = every displacement as measured.
    float flowNoisePx = 0.2f;
    // Not in the paper either: where the frame's texture is weaker than this many times what its own
    // noise gives (keepMeasurableFlow), the dense flow cannot be measured (flat areas, and lines along
    // their own direction) and strokes there move with the motion the frame shares instead.
    float flowTextureToNoise = 3.f;
    // Not in the paper either: on a still with sensor noise every stroke's sampled colour changes each frame.
    // A change no larger than this (0..255 scale, any channel) is blended into the stroke's running colour
    // with coherence.colourSmoothing; a larger one is the content changing and is taken at once.
    float colourFollow = 24.f;
    // The same for the orientation: a turn of the field direction by at most this many degrees is blended
    // into the stroke's running heading; noise in near-flat areas otherwise spins strokes every frame.
    float angleFollowDeg = 45.f;
    // And for the clipped ends: a clipped half-length that moved by at most this many px is blended in
    // (5 = half the longest default stroke: noise moves the stopping step by whole px, edges stay put).
    float clipFollowPx = 5.f;
    // The weight of a new sample in those running values: about the last 1 / this frames are averaged.
    float followWeight = 0.15f;
};

struct PaintParams {
    Style style = Style::Curly;
    uint64_t seed = 1;
    glm::vec3 canvas{1.0f, 1.0f, 1.0f};  // canvas colour under the strokes, in [0,1]
    CurlyParams curly;
    TrackerParams tracker;
    CoherenceParams coherence;
    ImpressionistParams impressionist;
};

// The default three layers: coarse strokes everywhere, finer ones only where the image has detail.
std::vector<LayerParams> defaultCurlyLayers();
PaintParams defaultParams();

}  // namespace impasto
