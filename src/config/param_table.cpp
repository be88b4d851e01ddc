#include "config/param_table.hpp"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <type_traits>

#include "config/config.hpp"
#include "config/enum_names.hpp"

namespace impasto {
using nlohmann::json;

namespace {

template <class M>
struct MemberOf;
template <class S, class T>
struct MemberOf<T S::*> {
    using Owner = S;
    using Type = T;
};

template <auto M>
auto& member(void* owner) {
    return static_cast<typename MemberOf<decltype(M)>::Owner*>(owner)->*M;
}
template <auto M>
const auto& member(const void* owner) {
    return static_cast<const typename MemberOf<decltype(M)>::Owner*>(owner)->*M;
}

template <class T>
constexpr ParamKind kindOf() {
    if constexpr (std::is_same_v<T, float>) return ParamKind::Number;
    else if constexpr (std::is_same_v<T, int>) return ParamKind::Integer;
    else if constexpr (std::is_same_v<T, bool>) return ParamKind::Flag;
    else if constexpr (std::is_same_v<T, uint64_t>) return ParamKind::Seed;
    else if constexpr (std::is_same_v<T, std::string>) return ParamKind::Text;
    else if constexpr (std::is_same_v<T, glm::vec3>) return ParamKind::Vector3;
    else if constexpr (std::is_enum_v<T>) return ParamKind::Choice;
    else static_assert(sizeof(T) == 0, "a parameter of a kind the table does not know");
}

template <class T>
json toValue(const T& v) {
    if constexpr (std::is_same_v<T, glm::vec3>) return json::array({v.x, v.y, v.z});
    else if constexpr (std::is_enum_v<T>) return enumName(v);
    else return v;
}

// From a value the reader has checked against the kind.
template <class T>
void fromValue(const json& j, T& out) {
    if constexpr (std::is_same_v<T, float>) out = float(j.get<double>());
    else if constexpr (std::is_same_v<T, glm::vec3>)
        for (int i = 0; i < 3; ++i) out[i] = float(j[size_t(i)].get<double>());
    else if constexpr (std::is_enum_v<T>) out = *enumFromName<T>(j.get<std::string>());
    else out = j.get<T>();
}

// "> 0", ">= 1", "in [0, 1)", "in (0, 180]" as an interval. The tables' rules are written by hand, so
// one this cannot read is a programming error, caught by the first use of the table.
ParamBounds boundsOf(const char* rule) {
    ParamBounds b;
    const std::string r = rule;
    char* end = nullptr;
    if (r.rfind(">= ", 0) == 0 || r.rfind("> ", 0) == 0) {
        b.minOpen = r[1] != '=';
        const char* number = r.c_str() + (b.minOpen ? 2 : 3);
        b.min = std::strtod(number, &end);
        if (end != number && *end == '\0') return b;
    } else if (r.rfind("in ", 0) == 0 && r.size() > 4 && (r[3] == '[' || r[3] == '(') &&
               (r.back() == ']' || r.back() == ')')) {
        b.minOpen = r[3] == '(';
        b.maxOpen = r.back() == ')';
        const char* number = r.c_str() + 4;
        b.min = std::strtod(number, &end);
        if (end != number && end[0] == ',' && end[1] == ' ') {
            number = end + 2;
            b.max = std::strtod(number, &end);
            if (end != number && end + 1 == r.c_str() + r.size()) return b;
        }
    }
    throw std::logic_error(std::string("parameter table: cannot read the rule '") + rule + "'");
}

template <auto M>
ParamDesc param(const char* key, const char* rule, const char* doc) {
    using T = typename MemberOf<decltype(M)>::Type;
    ParamDesc d;
    d.key = key;
    d.kind = kindOf<T>();
    d.doc = doc;
    d.rule = rule;
    if (rule) d.bounds = boundsOf(rule);
    if constexpr (std::is_enum_v<T>)
        for (const auto& n : enumNames<T>()) d.choices.emplace_back(n.name);
    d.get = [](const void* owner) { return toValue(member<M>(owner)); };
    d.set = [](void* owner, const json& v) { fromValue(v, member<M>(owner)); };
    return d;
}

// A rule beyond an interval: `holds` tests it, `bounds` (nullptr = none) is the interval part.
ParamDesc checked(ParamDesc d, const char* bounds, const char* rule, bool (*holds)(const void*)) {
    d.bounds = bounds ? boundsOf(bounds) : ParamBounds{};
    d.rule = rule;
    d.holds = holds;
    return d;
}

template <auto M>
ParamDesc colour(const char* key, const char* doc) {
    ParamDesc d;
    d.key = key;
    d.kind = ParamKind::Colour;
    d.doc = doc;
    d.get = [](const void* owner) { return json(toHexColour(member<M>(owner))); };
    d.set = [](void* owner, const json& v) { member<M>(owner) = parseHexColour(v.get<std::string>()); };
    return d;
}

template <auto M>
ParamDesc group(const char* key, const std::vector<ParamDesc>& members, const char* doc) {
    ParamDesc d;
    d.key = key;
    d.kind = ParamKind::Group;
    d.doc = doc;
    d.members = &members;
    d.at = [](void* owner) -> void* { return &member<M>(owner); };
    return d;
}

template <auto M>
ParamDesc list(const char* key, const char* item, const std::vector<ParamDesc>& members, const char* doc) {
    using Vector = typename MemberOf<decltype(M)>::Type;
    ParamDesc d = group<M>(key, members, doc);
    d.kind = ParamKind::List;
    d.item = item;
    d.size = [](const void* v) { return static_cast<const Vector*>(v)->size(); };
    d.resize = [](void* v, size_t n) { static_cast<Vector*>(v)->resize(n); };
    d.element = [](void* v, size_t i) -> void* { return &(*static_cast<Vector*>(v))[i]; };
    return d;
}

// Each parameter's name is written once, as the member: the JSON key is its spelling. Every table
// below opens with `using S = TheStruct;`.
#define PARAM(m, rule, doc) param<&S::m>(#m, rule, doc)
#define CHECKED(m, bounds, rule, test, doc)                                      \
    checked(PARAM(m, nullptr, doc), bounds, rule, [](const void* owner) {        \
        [[maybe_unused]] const S& s = *static_cast<const S*>(owner);             \
        return bool(test);                                                       \
    })
#define COLOUR(m, doc) colour<&S::m>(#m, doc)
#define GROUP(m, members, doc) group<&S::m>(#m, members, doc)
#define LIST(m, item, members, doc) list<&S::m>(#m, item, members, doc)

const std::vector<ParamDesc>& fieldTable() {
    using S = FieldParams;
    static const std::vector<ParamDesc> table{
        PARAM(edgeThreshold, ">= 0", "Sobel magnitude P (luminance in [0, 1]) below which a pixel holds no tensor"),
        PARAM(regionPx, ">= 1", "side of a pyramid base region, px"),
        PARAM(fillSigma, "> 0", "radial weight exp(-d / sigma) of the 5x5 fill window, d in regions"),
        PARAM(detailMiddle, nullptr, "mean P over a layer region at or above which it is middle-detailed"),
        CHECKED(detailHigh, nullptr, ">= detailMiddle", s.detailHigh >= s.detailMiddle,
                "mean P over a layer region at or above which it is highly detailed"),
        PARAM(blurSigma, "in [0, 32]", "Gaussian blur of the luminance before the gradient, px (0 = none)"),
    };
    return table;
}

const std::vector<ParamDesc>& layerTable() {
    using S = LayerParams;
    static const std::vector<ParamDesc> table{
        PARAM(name, nullptr, "the layer's name in reports and debug views"),
        PARAM(cellPx, ">= 1", "anchor grid spacing and region size of this layer, px"),
        PARAM(widthPx, "> 0", "stroke width, px"),
        PARAM(stepPx, "> 0", "length of one travel step, px"),
        PARAM(minSteps, ">= 0", "steps before the colour and angle stops apply"),
        CHECKED(maxSteps, ">= 1", ">= 1 and >= minSteps", s.maxSteps >= std::max(1, s.minSteps),
                "most steps a stroke travels"),
        PARAM(colourThreshold, ">= 0", "stop when the colour differs more than this (0-255 RGB distance, or HSV)"),
        PARAM(colourSpace, nullptr, "the space colourThreshold measures the difference in"),
        PARAM(cutoffDeg, "in (0, 180]", "stop when two successive directions differ more than this, degrees"),
        PARAM(fieldLevel, ">= 0", "pyramid level whose tensors guide this layer (0 = finest)"),
        PARAM(blurSigma, ">= 0", "blur of the reference image that strokes take colours from, px"),
        PARAM(minDetail, nullptr, "regions below this detail class get no anchors in this layer"),
        PARAM(brushes, nullptr,
              "the --brush-dir brushes this layer paints with, by name, comma-separated (\"procedural\": the "
              "built-in ones); empty = every user brush, or the procedural ones without --brush-dir"),
    };
    return table;
}

const std::vector<ParamDesc>& lightTable() {
    using S = LightParams;
    static const std::vector<ParamDesc> table{
        CHECKED(direction, nullptr, "a non-zero vector",
                s.direction.x != 0.f || s.direction.y != 0.f || s.direction.z != 0.f,
                "towards the light, in image space (x right, y down, z up)"),
        PARAM(bumpStrength, nullptr, "scales the height differences of the bump normal"),
        PARAM(diffuse, nullptr, "weight of the diffuse term of the paint's lighting"),
        PARAM(specular, nullptr, "weight of the specular term"),
        PARAM(shininess, "> 0", "exponent of the specular term"),
    };
    return table;
}

const std::vector<ParamDesc>& curlyTable() {
    using S = CurlyParams;
    static const std::vector<ParamDesc> table{
        GROUP(field, fieldTable(), "tensor field construction (Chen 2011 §3.1)"),
        PARAM(fieldOn, nullptr, "where the tensor field is computed (the same field to float rounding either way); "
                                "auto: on a GPU device's GPU, else on the host"),
        LIST(layers, "layer", layerTable(), "painting layers, coarse to fine (Chen 2011 §3.3)"),
        PARAM(anchorJitter, "in [0, 1]", "anchors move up to this fraction of a cell from the grid centre"),
        PARAM(tessellation, nullptr,
              "fixed: 4 samples per B-spline segment (Chen 2011 §3.3); adaptive: quads by the two bounds below"),
        PARAM(adaptiveTolerancePx, "> 0", "adaptive: largest distance of the curve from a quad's chord, px"),
        PARAM(adaptiveMaxLengthPx, "> 0", "adaptive: longest quad along the stroke, px"),
        PARAM(brushCount, "in [1, 64]", "procedural brush styles in use"),
        PARAM(referencesOn, nullptr, "where the tracer's reference images are blurred (the same levels either way "
                                     "on even sides); auto: on a GPU device's GPU, else on the CPU"),
        GROUP(light, lightTable(), "bump-mapped lighting of the paint"),
    };
    return table;
}

const std::vector<ParamDesc>& trackerTable() {
    using S = TrackerParams;
    static const std::vector<ParamDesc> table{
        PARAM(kind, nullptr, "sift: Harris corners matched by SIFT descriptors (Chen 2011 §3.2.2); klt: Lucas-Kanade"),
        PARAM(maxCorners, ">= 1", "strongest Harris corners kept per frame"),
        PARAM(cornerFraction, "in (0, 1]", "corner threshold = this x the frame's strongest response (Fig. 6: max/5)"),
        PARAM(minSpacingPx, ">= 0", "no two kept corners closer than this, px"),
        PARAM(ratio, "in (0, 1]", "SIFT: Lowe's ratio test, best / second-best descriptor distance"),
        PARAM(forwardBackwardPx, "> 0", "KLT: largest round-trip error of a forward then backward track, px"),
        PARAM(kltWindow, ">= 3", "KLT: side of the search window, px"),
        PARAM(kltLevels, ">= 0", "KLT: pyramid levels above the full-size image"),
        PARAM(harrisOn, nullptr, "KLT: where the corners' Harris response is computed (the same bits either way); "
                                 "auto: on a GPU device's GPU, else on the CPU"),
    };
    return table;
}

const std::vector<ParamDesc>& coherenceTable() {
    using S = CoherenceParams;
    static const std::vector<ParamDesc> table{
        PARAM(enabled, nullptr, "false: every frame painted from scratch (the flickering baseline)"),
        PARAM(reshapeWeight, "in [0, 1]", "weight of the previous frame's shape in the blend (Chen 2011 §3.4)"),
        PARAM(reshapeTolerance, ">= 0",
              "x stroke width: fresh traces closer than this to the carried shape barely move it (0 = plain blend)"),
        PARAM(stopHysteresis, "in [0, 1)",
              "a carried stroke's stop thresholds are eased by this share up to its old length, tightened beyond"),
        PARAM(fadeFrames, ">= 0", "new strokes fade in and retiring strokes fade out over this many frames"),
        PARAM(growFrames, ">= 1", "frames in a row a fresh trace must reach a step further before the stroke grows"),
        PARAM(misfitFrames, ">= 1", "frames in a row a carried shape must misfit before it is cut back or re-traced"),
        PARAM(colourSmoothing, "in (0, 1]", "weight of this frame's colour in a stroke's running colour"),
        PARAM(minAnchorSpacing, "in [0, 1)", "a stroke closer than this x cellPx to an older one retires"),
        PARAM(boilPx, ">= 0", "deliberate per-frame anchor jitter, px (0 = steady)"),
        PARAM(minMatches, ">= 3", "fewer feature matches than this: tracking is lost, anchors stay"),
        PARAM(cutThreshold, "in (0, 1]", "Bhattacharyya distance of colour histograms above which a cut repaints"),
    };
    return table;
}

const std::vector<ParamDesc>& impressionistTable() {
    using S = ImpressionistParams;
    static const std::vector<ParamDesc> table{
        PARAM(spacingPx, ">= 1", "initial stroke centres every this many px in x and y (Litwinowicz 1997 §3.A)"),
        PARAM(radiusMin, "> 0", "smallest brush radius (or texture offset), px (Table 1)"),
        CHECKED(radiusMax, nullptr, ">= radiusMin", s.radiusMax >= s.radiusMin, "largest brush radius, px"),
        PARAM(lengthMin, ">= 0", "shortest stroke length, px (Table 1)"),
        CHECKED(lengthMax, nullptr, ">= lengthMin", s.lengthMax >= s.lengthMin, "longest stroke length, px"),
        PARAM(colourJitter, "in [0, 255]", "dr, dg, db drawn from [-this, this] on the 0..255 scale (§3.A)"),
        PARAM(intensityMin, "> 0", "the perturbed colour is scaled by at least this (§3.A)"),
        CHECKED(intensityMax, nullptr, ">= intensityMin", s.intensityMax >= s.intensityMin,
                "... and at most this"),
        PARAM(angleJitterDeg, "in [0, 90]", "dtheta drawn from [-this, this], degrees (§3.A)"),
        PARAM(clipBlurSigma, ">= 0", "the Gaussian of the edge finding, sigma in px (§3.A step 2)"),
        PARAM(orientationExtraRadiusPx, ">= 0",
              "the orientation blur's radius exceeds the clipping one by this, px (§3.B)"),
        PARAM(nearZeroGradient, ">= 0", "|Gx| and |Gy| both below this (3x3 Sobel, 0..255): no direction (§3.B)"),
        PARAM(directionToNoise, "in [0, 100]",
              "a gradient weaker than this x the frame's noise counts as near zero too (0 = the paper's test)"),
        PARAM(nearZeroHysteresis, "in [0, 1)",
              "a pixel's near-zero verdict holds until its gradient passes the threshold by this fraction"),
        PARAM(constantAngle, nullptr, "every stroke at angleDeg (+ its dtheta), as Color Plates 2-3"),
        PARAM(angleDeg, nullptr, "the angle of constantAngle, degrees"),
        PARAM(gradientFill, nullptr, "fill of near-zero gradients: the paper's thin-plate spline, or pull-push (fast)"),
        PARAM(thinPlatePoints, "in [3, 4000]", "thinplate: good gradients kept as spline centres (cost ~ this^3)"),
        PARAM(clip, nullptr, "clip strokes to edges (§3.A; false = Color Plate 2)"),
        PARAM(clipAtPeaksOnly, nullptr,
              "false: stop at any decrease of the Sobel magnitude (Appendix A); true: only past a peak"),
        PARAM(endExtendPx, ">= 0", "strokes are drawn this far past the clipped end points, px (§3.A)"),
        PARAM(brush, nullptr, "antialiased lines, or RGBA brush textures (§3.A)"),
        PARAM(brushes, nullptr,
              "textured strokes' --brush-dir brushes, by name, comma-separated (\"procedural\": the built-in "
              "ones); with --brush-dir the strokes are textured with them (empty = all)"),
        PARAM(maxTriangleAreaPx2, ">= 0.25",
              "Delaunay triangles larger than this get new strokes, px² (§3.C; only along the frame sides "
              "unless coverRadiusPx is 0)"),
        PARAM(closenessPx, ">= 0", "of two strokes closer than this, the one further back goes, px (§3.C)"),
        CHECKED(coverRadiusPx, ">= 0", "0 (off) or >= 0.5", s.coverRadiusPx == 0.f || s.coverRadiusPx >= 0.5f,
                "new strokes where a point lies further than this from every centre, px (0 = the area rule)"),
        PARAM(redundantFraction, "in [0, 1)",
              "a stroke goes if removing it leaves every triangle within this fraction of the bounds (0 = off)"),
        PARAM(flow, nullptr, "dense optical flow that moves the strokes (§3.C)"),
        PARAM(flowNoisePx, "in [0, 2]", "a flow displacement shorter than this stays put, px (0 = every one)"),
        PARAM(flowTextureToNoise, "in [0, 100]",
              "where texture is weaker than this x the noise's, strokes move with the shared motion (0 = off)"),
        PARAM(colourFollow, "in [0, 255]",
              "a colour change up to this (0..255, any channel) is blended in, a larger one taken at once"),
        PARAM(angleFollowDeg, "in [0, 90]", "a turn of the field direction up to this is blended in, degrees"),
        PARAM(clipFollowPx, ">= 0", "a move of a clipped half-length up to this is blended in, px"),
        PARAM(followWeight, "in (0, 1]", "weight of a new sample in those running values (~ the last 1 / this frames)"),
        PARAM(fadeFrames, ">= 0", "new strokes fade in and deleted ones fade out over this many frames (0 = pop)"),
        PARAM(hiddenStrokesOn, nullptr,
              "strokes later opaque ones cover, entirely or in part: cpu = left out of the draw, the others drawn "
              "over the part of their quads that shows; gpu = every quad drawn whole and painted over (the same "
              "painting but for the rounding of the interpolated values); auto: gpu on a GPU device, else cpu"),
    };
    return table;
}

const std::vector<ParamDesc>& paintTable() {
    using S = PaintParams;
    static const std::vector<ParamDesc> table{
        PARAM(style, nullptr, "curly (Chen 2011) or impressionist (Litwinowicz 1997)"),
        PARAM(seed, nullptr, "random seed: the same input, seed and device give the same painting"),
        COLOUR(canvas, "canvas colour under the strokes"),
        GROUP(curly, curlyTable(), "the curly style (Chen 2011)"),
        GROUP(tracker, trackerTable(), "feature tracking between consecutive frames (Chen 2011 §3.2.2)"),
        GROUP(coherence, coherenceTable(), "frame-to-frame coherence (Chen 2011 §3.2, §3.4)"),
        GROUP(impressionist, impressionistTable(), "the impressionist style (Litwinowicz 1997)"),
    };
    return table;
}

#undef PARAM
#undef CHECKED
#undef COLOUR
#undef GROUP
#undef LIST

// A value as a person reads it: floats at float precision ("0.3", not 0.30000001192092896).
std::string shortValue(const json& v) {
    if (v.is_number_float()) {
        char buf[32];
        std::snprintf(buf, sizeof buf, "%g", double(float(v.get<double>())));
        return buf;
    }
    if (v.is_array()) {
        std::string s;
        for (const json& e : v) s += (s.empty() ? "" : ", ") + shortValue(e);
        return "[" + s + "]";
    }
    return v.is_string() ? v.get<std::string>() : v.dump();
}

std::string kindText(const ParamDesc& d) {
    switch (d.kind) {
        case ParamKind::Number: return "number";
        case ParamKind::Integer: return "integer";
        case ParamKind::Flag: return "true or false";
        case ParamKind::Seed: return "integer >= 0";
        case ParamKind::Text: return "text";
        case ParamKind::Vector3: return "[x, y, z]";
        case ParamKind::Colour: return "#RRGGBB";
        case ParamKind::Choice: {
            std::string s;
            for (const std::string& c : d.choices) s += (s.empty() ? "" : " | ") + c;
            return s;
        }
        case ParamKind::Group: return "group";
        case ParamKind::List: return std::string("list of ") + d.item;
    }
    return "?";
}

// owners: the struct in each element of the list the path runs through (one owner outside lists).
void describe(const std::vector<ParamDesc>& table, const std::string& prefix, const std::vector<void*>& owners,
              std::string& out) {
    for (const ParamDesc& d : table) {
        const std::string path = prefix + d.key;
        if (d.kind == ParamKind::Group || d.kind == ParamKind::List) {
            out += "\n" + path + (d.kind == ParamKind::List ? "[]" : "") + ": " + d.doc + "\n";
            std::vector<void*> inner;
            for (void* o : owners) {
                void* nested = d.at(o);
                if (d.kind == ParamKind::Group) {
                    inner.push_back(nested);
                } else {
                    for (size_t i = 0; i < d.size(nested); ++i) inner.push_back(d.element(nested, i));
                }
            }
            describe(*d.members, path + (d.kind == ParamKind::List ? "[]." : "."), inner, out);
            continue;
        }
        std::string values;
        for (const void* o : owners) values += (values.empty() ? "" : ", ") + shortValue(d.get(o));
        const std::string kind = kindText(d) + (d.rule ? std::string(" ") + d.rule : "");
        out += "  " + path + std::string(path.size() < 40 ? 40 - path.size() : 0, ' ') + " = " + values + "  (" + kind +
               ")\n      " + d.doc + "\n";
    }
}

}  // namespace

const std::vector<ParamDesc>& paintParamTable() { return paintTable(); }

std::string describeParams(const PaintParams& values) {
    std::string out;
    // at() only finds a member's address; nothing here writes through it.
    describe(paintParamTable(), "", {const_cast<PaintParams*>(&values)}, out);
    return out;
}

}  // namespace impasto
