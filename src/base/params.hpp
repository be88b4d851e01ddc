// Every parameter of a painting, with the defaults a newcomer gets. Plain data: no Vulkan, no OpenCV.
// What each member means, its unit and the values it accepts: its line in src/config/param_table.cpp,
// which the config files, `impasto config --describe` and the range checks all read. The comments here
// say why a default is what it is, where that takes more than a line.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

namespace impasto {

enum class Style { Curly, Impressionist };
enum class ColourSpace { Rgb, Hsv };
enum class Tessellation { Fixed, Adaptive };  // Fixed = Chen 2011 §3.3: 4 samples per B-spline segment
// Where a piece of the work that either side can do is done (TrackerParams::harrisOn,
// CurlyParams::referencesOn, ImpressionistParams::hiddenStrokesOn). Auto: on the GPU where the device
// is a GPU, on the CPU on a CPU driver, whose "GPU" is the same cores (frame/compute_side.hpp decides);
// Gpu: on the GPU on any device (the tests run that side on lavapipe so); Cpu: on the CPU on any device.
enum class ComputeSide { Auto, Cpu, Gpu };

// Region detail classes (Chen 2011 §3): from the summed edge magnitude of each layer region.
enum class DetailClass : uint8_t { Textureless = 0, Middle = 1, High = 2 };

// Tensor field construction (Chen 2011 §3.1).
struct FieldParams {
    float edgeThreshold = 0.2f;
    int regionPx = 4;
    float fillSigma = 1.0f;
    float detailMiddle = 0.15f;
    float detailHigh = 0.30f;
    float blurSigma = 0.f;
    // A pixel keeps the frame before's verdict (a tensor or none) unless P passes the threshold by this
    // fraction either way; 0 = each frame on its own. Set by the impressionist style from
    // nearZeroHysteresis, not read from the curly style's config.
    float edgeHysteresis = 0.f;
};

// Brush properties of one painting layer (Chen 2011 §3.3, after Hertzmann 1998).
struct LayerParams {
    std::string name;
    float cellPx = 16.f;
    float widthPx = 16.f;
    float stepPx = 8.f;
    int minSteps = 2;
    int maxSteps = 16;
    float colourThreshold = 40.f;
    ColourSpace colourSpace = ColourSpace::Rgb;
    float cutoffDeg = 30.f;
    int fieldLevel = 1;
    float blurSigma = 4.f;
    DetailClass minDetail = DetailClass::Textureless;
    // The artist's brushes this layer paints with (Chen 2011 Fig. 10: a broad brush for the coarse
    // layer, a fine one for detail), by name, comma-separated; "procedural" names the built-in set.
    // Empty: every user brush where there are any, else the procedural ones.
    std::string brushes;
};

// One of the artist's brushes (--brush-dir), as pixels: the tools read the files, the core none.
// The stroke's long axis runs along x. Either alpha and relief (grey, width x height each, from a
// NAME_alpha.png + NAME_height.png pair), or an RGBA texture (rgba, width x height x 4, from NAME.png:
// its colour multiplies the stroke colour, Litwinowicz 1997 Color Plates 7-8; its alpha is the mask and
// its luminance the relief).
struct UserBrush {
    std::string name;
    int width = 0, height = 0;
    std::vector<uint8_t> alpha, relief;
    std::vector<uint8_t> rgba;
};

struct LightParams {
    glm::vec3 direction{-0.4f, -0.5f, 0.77f};
    float bumpStrength = 1.5f;
    float diffuse = 0.55f;
    float specular = 0.12f;
    float shininess = 24.f;
};

// The default three layers: coarse strokes everywhere, finer ones only where the image has detail.
std::vector<LayerParams> defaultCurlyLayers();

struct CurlyParams {
    FieldParams field;
    // Where the tensor field is computed: the GPU's compute passes or their host twin, which gives the
    // same field to float rounding (src/field/host_tensor_field.hpp). A CPU driver's compute shaders
    // run slower on the cores than the host's code, and beside the tracking they take its cores.
    ComputeSide fieldOn = ComputeSide::Auto;
    std::vector<LayerParams> layers = defaultCurlyLayers();
    // Where the tracer's reference images (each layer's blurred frame) are made; the same levels either
    // side where both sides of the frame are even (src/frame/gpu_reference_images.hpp). A frame with
    // colours of more than 8 bits has them made by the CPU whatever this says.
    ComputeSide referencesOn = ComputeSide::Auto;
    float anchorJitter = 0.3f;
    Tessellation tessellation = Tessellation::Adaptive;
    float adaptiveTolerancePx = 0.35f;
    float adaptiveMaxLengthPx = 48.f;
    int brushCount = 4;
    // The artist's brushes, after the brushCount procedural ones in the brush atlas (both styles).
    std::vector<UserBrush> userBrushes;
    LightParams light;
};

// Feature tracking between consecutive frames (Chen 2011 §3.2.2): Harris corners matched by SIFT
// descriptors as in the paper, or tracked by pyramidal Lucas-Kanade.
enum class TrackerKind { Sift, Klt };

struct TrackerParams {
    TrackerKind kind = TrackerKind::Klt;
    int maxCorners = 500;
    float cornerFraction = 0.2f;
    float minSpacingPx = 10.f;
    float ratio = 0.75f;
    float forwardBackwardPx = 1.0f;
    int kltWindow = 21;
    int kltLevels = 3;
    // Where the KLT tracker's Harris response is computed; both sides give the same bits, so the same
    // corners and the same painting (src/frame/gpu_harris.hpp). SIFT describes the corners at once and
    // always takes them from the CPU.
    ComputeSide harrisOn = ComputeSide::Auto;
};

// Frame-to-frame coherence of the curly style (Chen 2011 §3.2, §3.4) and what video users ask for
// beyond the paper: fades instead of pops, steady colours, optional deliberate boil.
struct CoherenceParams {
    bool enabled = true;
    float reshapeWeight = 0.5f;
    float reshapeTolerance = 0.5f;  // a fresh trace that close to the carried shape differs by sensor noise
    float stopHysteresis = 0.5f;    // so that noise does not flip a carried stroke's length frame to frame
    int fadeFrames = 6;
    // A stroke end's memory: one frame's longer trace is noise, and growing then cutting back flickers.
    int growFrames = 3;
    int misfitFrames = 2;
    float colourSmoothing = 0.3f;
    float minAnchorSpacing = 0.3f;
    float boilPx = 0.f;
    int minMatches = 8;
    float cutThreshold = 0.45f;
};

// The impressionist style (Litwinowicz 1997). Defaults are the paper's (Table 1, §3.A-C).
enum class ImpressionistBrush { Antialiased, Textured };  // §3.A: antialiased lines, or RGBA brush textures
enum class GradientFill { ThinPlate, PullPush };          // §3.B fill of near-zero gradients: the paper's TPS,
                                                          // or the tensor pull-push pyramid (fast)
enum class FlowMethod { DisUltrafast, DisFast, DisMedium, Farneback };  // §3.C dense optical flow

struct ImpressionistParams {
    float spacingPx = 2.f;
    float radiusMin = 1.5f;
    float radiusMax = 2.0f;
    float lengthMin = 4.f;
    float lengthMax = 10.f;
    float colourJitter = 15.f;
    float intensityMin = 0.85f;
    float intensityMax = 1.15f;
    float angleJitterDeg = 15.f;
    float clipBlurSigma = 1.5f;
    float orientationExtraRadiusPx = 4.f;
    float nearZeroGradient = 3.f;
    // Not in the paper, whose test is for clean images: on a frame with sensor noise a gradient weaker than
    // this many times the noise's own (the standard deviation of one blurred Sobel component, from the
    // noise measured on the frame before) points where the noise does, and counts as near zero too.
    // 0 = the paper's test alone.
    float directionToNoise = 16.f;
    // Also not in the paper: a pixel's verdict (near zero or not) holds until its gradient passes the
    // threshold by this fraction either way. Gradients at the threshold, common on smooth shading, would
    // otherwise flip with the noise every frame, and every direction filled from them would turn.
    float nearZeroHysteresis = 0.25f;
    bool constantAngle = false;
    float angleDeg = 45.f;
    GradientFill gradientFill = GradientFill::PullPush;
    int thinPlatePoints = 400;
    bool clip = true;
    bool clipAtPeaksOnly = false;
    float endExtendPx = 1.0f;
    ImpressionistBrush brush = ImpressionistBrush::Antialiased;
    // The brushes of textured strokes, as a layer's brushes names them. Where there are user brushes,
    // the strokes are textured with them whatever `brush` says.
    std::string brushes;
    float maxTriangleAreaPx2 = 2.0f;
    float closenessPx = 0.25f;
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
    // Not in the paper either: new strokes fade in and deleted ones fade out over this many frames
    // instead of popping (0 = pop). Shorter than the curly style's fade: longer ones make a moving
    // camera's clip less steady than popping does (bench/README.md).
    int fadeFrames = 2;
    // Not in the paper: where the strokes that later opaque ones cover entirely are dealt with, with the
    // same pixels either way (paint/hidden_strokes.hpp). Cpu: found and left out of the draw; Gpu: drawn
    // and painted over. A CPU driver pays for every quad, and there leaving them out is much cheaper;
    // a GPU draws them for next to nothing, and there the CPU would only add to the frame's CPU stages.
    ComputeSide hiddenStrokesOn = ComputeSide::Auto;
};

struct PaintParams {
    Style style = Style::Curly;
    uint64_t seed = 1;
    glm::vec3 canvas{1.0f, 1.0f, 1.0f};
    CurlyParams curly;
    TrackerParams tracker;
    CoherenceParams coherence;
    ImpressionistParams impressionist;
};

PaintParams defaultParams();  // PaintParams{}

// The brush atlas layers a list of brush names (a layer's `brushes`) picks from: procedural brush i is
// atlas layer i, user brush j is layer brushCount + j. Throws Error for a name that is neither
// "procedural" nor a user brush's.
std::vector<uint32_t> brushChoice(const std::string& names, const CurlyParams& curly, const char* where);

}  // namespace impasto
