#include "config/config.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>
#include <utility>

#include "base/error.hpp"

namespace impasto {
using nlohmann::json;

namespace {

template <class E>
using EnumNames = std::vector<std::pair<E, const char*>>;

const EnumNames<Style> kStyles{{Style::Curly, "curly"}, {Style::Impressionist, "impressionist"}};
const EnumNames<ColourSpace> kColourSpaces{{ColourSpace::Rgb, "rgb"}, {ColourSpace::Hsv, "hsv"}};
const EnumNames<Tessellation> kTessellations{{Tessellation::Fixed, "fixed"}, {Tessellation::Adaptive, "adaptive"}};
const EnumNames<DetailClass> kDetailClasses{
    {DetailClass::Textureless, "textureless"}, {DetailClass::Middle, "middle"}, {DetailClass::High, "high"}};
const EnumNames<TrackerKind> kTrackerKinds{{TrackerKind::Sift, "sift"}, {TrackerKind::Klt, "klt"}};
const EnumNames<ImpressionistBrush> kBrushes{{ImpressionistBrush::Antialiased, "antialiased"},
                                             {ImpressionistBrush::Textured, "textured"}};
const EnumNames<GradientFill> kGradientFills{{GradientFill::ThinPlate, "thinplate"},
                                             {GradientFill::PullPush, "pullpush"}};
const EnumNames<FlowMethod> kFlowMethods{{FlowMethod::DisUltrafast, "dis-ultrafast"},
                                         {FlowMethod::DisFast, "dis-fast"},
                                         {FlowMethod::DisMedium, "dis-medium"},
                                         {FlowMethod::Farneback, "farneback"}};

template <class E>
std::string nameOf(const EnumNames<E>& names, E value) {
    for (const auto& [v, n] : names)
        if (v == value) return n;
    return "?";
}

std::string typeName(const json& v) { return v.type_name(); }

// Walks one JSON object, remembers which keys were taken, and reports the leftovers as unknown, so a typo
// in a config file is an error rather than a silently ignored setting.
class ObjectReader {
public:
    ObjectReader(const json& object, std::string path) : object_(object), path_(std::move(path)) {
        if (!object_.is_object()) throw UsageError("config: '" + where() + "' must be an object (got " +
                                                   typeName(object_) + ")");
    }

    std::string keyPath(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }

    const json* take(const std::string& key) {
        taken_.insert(key);
        const auto it = object_.find(key);
        return it == object_.end() ? nullptr : &*it;
    }

    void read(const std::string& key, float& out) {
        if (const json* v = take(key)) out = float(number(*v, key));
    }

    void read(const std::string& key, bool& out) {
        const json* v = take(key);
        if (!v) return;
        if (!v->is_boolean()) throw wrongType(key, "true or false", *v);
        out = v->get<bool>();
    }

    void read(const std::string& key, int& out) {
        if (const json* v = take(key)) out = integer(*v, key);
    }

    void read(const std::string& key, uint64_t& out) {
        const json* v = take(key);
        if (!v) return;
        if (v->is_number_unsigned()) {
            out = v->get<uint64_t>();
        } else if (v->is_number_integer() && v->get<int64_t>() >= 0) {
            out = uint64_t(v->get<int64_t>());
        } else {
            throw wrongType(key, "a non-negative integer", *v);
        }
    }

    void read(const std::string& key, std::string& out) {
        const json* v = take(key);
        if (!v) return;
        if (!v->is_string()) throw wrongType(key, "a string", *v);
        out = v->get<std::string>();
    }

    void read(const std::string& key, glm::vec3& out) {
        const json* v = take(key);
        if (!v) return;
        if (!v->is_array() || v->size() != 3) throw wrongType(key, "an array of 3 numbers", *v);
        for (int i = 0; i < 3; ++i) out[i] = float(number((*v)[size_t(i)], key));
    }

    void readColour(const std::string& key, glm::vec3& out) {
        const json* v = take(key);
        if (!v) return;
        if (!v->is_string()) throw wrongType(key, "a colour string \"#RRGGBB\"", *v);
        out = parseHexColour(v->get<std::string>());
    }

    template <class E>
    void readEnum(const std::string& key, const EnumNames<E>& names, E& out) {
        const json* v = take(key);
        if (!v) return;
        std::string choices;
        for (const auto& [value, name] : names) {
            if (v->is_string() && v->get<std::string>() == name) {
                out = value;
                return;
            }
            choices += (choices.empty() ? "" : ", ") + std::string(name);
        }
        throw UsageError("config: '" + keyPath(key) + "' must be one of " + choices + " (got " + v->dump() + ")");
    }

    // Every key of the object that no read() asked for.
    void rejectUnknownKeys() const {
        for (const auto& [key, value] : object_.items())
            if (!taken_.count(key)) throw UsageError("config: unknown key '" + keyPath(key) + "'");
    }

    UsageError wrongType(const std::string& key, const std::string& expected, const json& got) const {
        return UsageError("config: '" + keyPath(key) + "' must be " + expected + " (got " + typeName(got) + ")");
    }

private:
    std::string where() const { return path_.empty() ? "(top level)" : path_; }

    double number(const json& v, const std::string& key) const {
        if (!v.is_number()) throw wrongType(key, "a number", v);
        const double d = v.get<double>();
        if (!std::isfinite(d)) throw wrongType(key, "a finite number", v);
        return d;
    }

    int integer(const json& v, const std::string& key) const {
        if (v.is_number_integer()) {
            const int64_t i = v.get<int64_t>();
            if (i >= std::numeric_limits<int>::min() && i <= std::numeric_limits<int>::max()) return int(i);
        } else if (v.is_number_float()) {
            // 3.0 is an integer to a person writing a config by hand.
            const double d = v.get<double>();
            if (d == std::floor(d) && std::abs(d) < 1e9) return int(d);
        }
        throw wrongType(key, "an integer", v);
    }

    const json& object_;
    std::string path_;
    std::set<std::string> taken_;
};

void require(bool ok, const std::string& keyPath, const std::string& rule) {
    if (!ok) throw UsageError("config: '" + keyPath + "' must be " + rule);
}

void readField(ObjectReader& r, FieldParams& f) {
    r.read("edgeThreshold", f.edgeThreshold);
    r.read("regionPx", f.regionPx);
    r.read("fillSigma", f.fillSigma);
    r.read("detailMiddle", f.detailMiddle);
    r.read("detailHigh", f.detailHigh);
    r.read("blurSigma", f.blurSigma);
    r.rejectUnknownKeys();
    require(f.edgeThreshold >= 0.f, r.keyPath("edgeThreshold"), ">= 0");
    require(f.regionPx >= 1, r.keyPath("regionPx"), ">= 1");
    require(f.fillSigma > 0.f, r.keyPath("fillSigma"), "> 0");
    require(f.detailHigh >= f.detailMiddle, r.keyPath("detailHigh"), ">= detailMiddle");
    require(f.blurSigma >= 0.f && f.blurSigma <= 32.f, r.keyPath("blurSigma"), "in [0, 32]");
}

void readLayer(ObjectReader& r, LayerParams& l) {
    r.read("name", l.name);
    r.read("cellPx", l.cellPx);
    r.read("widthPx", l.widthPx);
    r.read("stepPx", l.stepPx);
    r.read("minSteps", l.minSteps);
    r.read("maxSteps", l.maxSteps);
    r.read("colourThreshold", l.colourThreshold);
    r.readEnum("colourSpace", kColourSpaces, l.colourSpace);
    r.read("cutoffDeg", l.cutoffDeg);
    r.read("fieldLevel", l.fieldLevel);
    r.read("blurSigma", l.blurSigma);
    r.readEnum("minDetail", kDetailClasses, l.minDetail);
    r.rejectUnknownKeys();
    require(l.cellPx >= 1.f, r.keyPath("cellPx"), ">= 1");
    require(l.widthPx > 0.f, r.keyPath("widthPx"), "> 0");
    require(l.stepPx > 0.f, r.keyPath("stepPx"), "> 0");
    require(l.minSteps >= 0, r.keyPath("minSteps"), ">= 0");
    require(l.maxSteps >= std::max(1, l.minSteps), r.keyPath("maxSteps"), ">= 1 and >= minSteps");
    require(l.colourThreshold >= 0.f, r.keyPath("colourThreshold"), ">= 0");
    require(l.cutoffDeg > 0.f && l.cutoffDeg <= 180.f, r.keyPath("cutoffDeg"), "in (0, 180]");
    require(l.fieldLevel >= 0, r.keyPath("fieldLevel"), ">= 0");
    require(l.blurSigma >= 0.f, r.keyPath("blurSigma"), ">= 0");
}

void readLight(ObjectReader& r, LightParams& l) {
    r.read("direction", l.direction);
    r.read("bumpStrength", l.bumpStrength);
    r.read("diffuse", l.diffuse);
    r.read("specular", l.specular);
    r.read("shininess", l.shininess);
    r.rejectUnknownKeys();
    require(l.direction.x != 0.f || l.direction.y != 0.f || l.direction.z != 0.f, r.keyPath("direction"),
            "a non-zero vector");
    require(l.shininess > 0.f, r.keyPath("shininess"), "> 0");
}

void readCurly(ObjectReader& r, CurlyParams& c) {
    if (const json* f = r.take("field")) {
        ObjectReader fr(*f, r.keyPath("field"));
        readField(fr, c.field);
    }
    if (const json* layers = r.take("layers")) {
        if (!layers->is_array()) throw r.wrongType("layers", "an array of layer objects", *layers);
        if (layers->empty()) throw UsageError("config: '" + r.keyPath("layers") + "' must hold at least one layer");
        std::vector<LayerParams> result;
        for (size_t i = 0; i < layers->size(); ++i) {
            LayerParams layer = i < c.layers.size() ? c.layers[i] : LayerParams{};
            ObjectReader lr((*layers)[i], r.keyPath("layers") + "[" + std::to_string(i) + "]");
            readLayer(lr, layer);
            result.push_back(layer);
        }
        c.layers = std::move(result);
    }
    r.read("anchorJitter", c.anchorJitter);
    r.readEnum("tessellation", kTessellations, c.tessellation);
    r.read("adaptiveTolerancePx", c.adaptiveTolerancePx);
    r.read("adaptiveMaxLengthPx", c.adaptiveMaxLengthPx);
    r.read("brushCount", c.brushCount);
    if (const json* light = r.take("light")) {
        ObjectReader lr(*light, r.keyPath("light"));
        readLight(lr, c.light);
    }
    r.rejectUnknownKeys();
    require(c.anchorJitter >= 0.f && c.anchorJitter <= 1.f, r.keyPath("anchorJitter"), "in [0, 1]");
    require(c.adaptiveTolerancePx > 0.f, r.keyPath("adaptiveTolerancePx"), "> 0");
    require(c.adaptiveMaxLengthPx > 0.f, r.keyPath("adaptiveMaxLengthPx"), "> 0");
    require(c.brushCount >= 1 && c.brushCount <= 64, r.keyPath("brushCount"), "in [1, 64]");
}

void readTracker(ObjectReader& r, TrackerParams& t) {
    r.readEnum("kind", kTrackerKinds, t.kind);
    r.read("maxCorners", t.maxCorners);
    r.read("cornerFraction", t.cornerFraction);
    r.read("minSpacingPx", t.minSpacingPx);
    r.read("ratio", t.ratio);
    r.read("forwardBackwardPx", t.forwardBackwardPx);
    r.read("kltWindow", t.kltWindow);
    r.read("kltLevels", t.kltLevels);
    r.rejectUnknownKeys();
    require(t.maxCorners >= 1, r.keyPath("maxCorners"), ">= 1");
    require(t.cornerFraction > 0.f && t.cornerFraction <= 1.f, r.keyPath("cornerFraction"), "in (0, 1]");
    require(t.minSpacingPx >= 0.f, r.keyPath("minSpacingPx"), ">= 0");
    require(t.ratio > 0.f && t.ratio <= 1.f, r.keyPath("ratio"), "in (0, 1]");
    require(t.forwardBackwardPx > 0.f, r.keyPath("forwardBackwardPx"), "> 0");
    require(t.kltWindow >= 3, r.keyPath("kltWindow"), ">= 3");
    require(t.kltLevels >= 0, r.keyPath("kltLevels"), ">= 0");
}

void readCoherence(ObjectReader& r, CoherenceParams& c) {
    r.read("enabled", c.enabled);
    r.read("reshapeWeight", c.reshapeWeight);
    r.read("reshapeTolerance", c.reshapeTolerance);
    r.read("stopHysteresis", c.stopHysteresis);
    r.read("fadeFrames", c.fadeFrames);
    r.read("growFrames", c.growFrames);
    r.read("misfitFrames", c.misfitFrames);
    r.read("colourSmoothing", c.colourSmoothing);
    r.read("minAnchorSpacing", c.minAnchorSpacing);
    r.read("boilPx", c.boilPx);
    r.read("minMatches", c.minMatches);
    r.read("cutThreshold", c.cutThreshold);
    r.rejectUnknownKeys();
    require(c.reshapeWeight >= 0.f && c.reshapeWeight <= 1.f, r.keyPath("reshapeWeight"), "in [0, 1]");
    require(c.reshapeTolerance >= 0.f, r.keyPath("reshapeTolerance"), ">= 0");
    require(c.stopHysteresis >= 0.f && c.stopHysteresis < 1.f, r.keyPath("stopHysteresis"), "in [0, 1)");
    require(c.fadeFrames >= 0, r.keyPath("fadeFrames"), ">= 0");
    require(c.growFrames >= 1, r.keyPath("growFrames"), ">= 1");
    require(c.misfitFrames >= 1, r.keyPath("misfitFrames"), ">= 1");
    require(c.colourSmoothing > 0.f && c.colourSmoothing <= 1.f, r.keyPath("colourSmoothing"), "in (0, 1]");
    require(c.minAnchorSpacing >= 0.f && c.minAnchorSpacing < 1.f, r.keyPath("minAnchorSpacing"), "in [0, 1)");
    require(c.boilPx >= 0.f, r.keyPath("boilPx"), ">= 0");
    require(c.minMatches >= 3, r.keyPath("minMatches"), ">= 3");
    require(c.cutThreshold > 0.f && c.cutThreshold <= 1.f, r.keyPath("cutThreshold"), "in (0, 1]");
}

void readImpressionist(ObjectReader& r, ImpressionistParams& m) {
    r.read("spacingPx", m.spacingPx);
    r.read("radiusMin", m.radiusMin);
    r.read("radiusMax", m.radiusMax);
    r.read("lengthMin", m.lengthMin);
    r.read("lengthMax", m.lengthMax);
    r.read("colourJitter", m.colourJitter);
    r.read("intensityMin", m.intensityMin);
    r.read("intensityMax", m.intensityMax);
    r.read("angleJitterDeg", m.angleJitterDeg);
    r.read("clipBlurSigma", m.clipBlurSigma);
    r.read("orientationExtraRadiusPx", m.orientationExtraRadiusPx);
    r.read("nearZeroGradient", m.nearZeroGradient);
    r.read("directionToNoise", m.directionToNoise);
    r.read("nearZeroHysteresis", m.nearZeroHysteresis);
    r.read("constantAngle", m.constantAngle);
    r.read("angleDeg", m.angleDeg);
    r.readEnum("gradientFill", kGradientFills, m.gradientFill);
    r.read("thinPlatePoints", m.thinPlatePoints);
    r.read("clip", m.clip);
    r.read("clipAtPeaksOnly", m.clipAtPeaksOnly);
    r.read("endExtendPx", m.endExtendPx);
    r.readEnum("brush", kBrushes, m.brush);
    r.read("maxTriangleAreaPx2", m.maxTriangleAreaPx2);
    r.read("closenessPx", m.closenessPx);
    r.read("coverRadiusPx", m.coverRadiusPx);
    r.read("redundantFraction", m.redundantFraction);
    r.readEnum("flow", kFlowMethods, m.flow);
    r.read("flowNoisePx", m.flowNoisePx);
    r.read("flowTextureToNoise", m.flowTextureToNoise);
    r.read("colourFollow", m.colourFollow);
    r.read("angleFollowDeg", m.angleFollowDeg);
    r.read("clipFollowPx", m.clipFollowPx);
    r.read("followWeight", m.followWeight);
    r.rejectUnknownKeys();
    require(m.spacingPx >= 1.f, r.keyPath("spacingPx"), ">= 1");
    require(m.radiusMin > 0.f, r.keyPath("radiusMin"), "> 0");
    require(m.radiusMax >= m.radiusMin, r.keyPath("radiusMax"), ">= radiusMin");
    require(m.lengthMin >= 0.f, r.keyPath("lengthMin"), ">= 0");
    require(m.lengthMax >= m.lengthMin, r.keyPath("lengthMax"), ">= lengthMin");
    require(m.colourJitter >= 0.f && m.colourJitter <= 255.f, r.keyPath("colourJitter"), "in [0, 255]");
    require(m.intensityMin > 0.f, r.keyPath("intensityMin"), "> 0");
    require(m.intensityMax >= m.intensityMin, r.keyPath("intensityMax"), ">= intensityMin");
    require(m.angleJitterDeg >= 0.f && m.angleJitterDeg <= 90.f, r.keyPath("angleJitterDeg"), "in [0, 90]");
    require(m.clipBlurSigma >= 0.f, r.keyPath("clipBlurSigma"), ">= 0");
    require(m.orientationExtraRadiusPx >= 0.f, r.keyPath("orientationExtraRadiusPx"), ">= 0");
    require(m.nearZeroGradient >= 0.f, r.keyPath("nearZeroGradient"), ">= 0");
    require(m.directionToNoise >= 0.f && m.directionToNoise <= 100.f, r.keyPath("directionToNoise"), "in [0, 100]");
    require(m.nearZeroHysteresis >= 0.f && m.nearZeroHysteresis < 1.f, r.keyPath("nearZeroHysteresis"), "in [0, 1)");
    require(m.thinPlatePoints >= 3 && m.thinPlatePoints <= 4000, r.keyPath("thinPlatePoints"), "in [3, 4000]");
    require(m.endExtendPx >= 0.f, r.keyPath("endExtendPx"), ">= 0");
    require(m.maxTriangleAreaPx2 >= 0.25f, r.keyPath("maxTriangleAreaPx2"), ">= 0.25");
    require(m.closenessPx >= 0.f, r.keyPath("closenessPx"), ">= 0");
    require(m.coverRadiusPx == 0.f || m.coverRadiusPx >= 0.5f, r.keyPath("coverRadiusPx"), "0 (off) or >= 0.5");
    require(m.redundantFraction >= 0.f && m.redundantFraction < 1.f, r.keyPath("redundantFraction"), "in [0, 1)");
    require(m.flowNoisePx >= 0.f && m.flowNoisePx <= 2.f, r.keyPath("flowNoisePx"), "in [0, 2]");
    require(m.flowTextureToNoise >= 0.f && m.flowTextureToNoise <= 100.f, r.keyPath("flowTextureToNoise"),
            "in [0, 100]");
    require(m.colourFollow >= 0.f && m.colourFollow <= 255.f, r.keyPath("colourFollow"), "in [0, 255]");
    require(m.angleFollowDeg >= 0.f && m.angleFollowDeg <= 90.f, r.keyPath("angleFollowDeg"), "in [0, 90]");
    require(m.clipFollowPx >= 0.f, r.keyPath("clipFollowPx"), ">= 0");
    require(m.followWeight > 0.f && m.followWeight <= 1.f, r.keyPath("followWeight"), "in (0, 1]");
}

json impressionistToJson(const ImpressionistParams& m) {
    return json{{"spacingPx", m.spacingPx},
                {"radiusMin", m.radiusMin},
                {"radiusMax", m.radiusMax},
                {"lengthMin", m.lengthMin},
                {"lengthMax", m.lengthMax},
                {"colourJitter", m.colourJitter},
                {"intensityMin", m.intensityMin},
                {"intensityMax", m.intensityMax},
                {"angleJitterDeg", m.angleJitterDeg},
                {"clipBlurSigma", m.clipBlurSigma},
                {"orientationExtraRadiusPx", m.orientationExtraRadiusPx},
                {"nearZeroGradient", m.nearZeroGradient},
                {"directionToNoise", m.directionToNoise},
                {"nearZeroHysteresis", m.nearZeroHysteresis},
                {"constantAngle", m.constantAngle},
                {"angleDeg", m.angleDeg},
                {"gradientFill", nameOf(kGradientFills, m.gradientFill)},
                {"thinPlatePoints", m.thinPlatePoints},
                {"clip", m.clip},
                {"clipAtPeaksOnly", m.clipAtPeaksOnly},
                {"endExtendPx", m.endExtendPx},
                {"brush", nameOf(kBrushes, m.brush)},
                {"maxTriangleAreaPx2", m.maxTriangleAreaPx2},
                {"closenessPx", m.closenessPx},
                {"coverRadiusPx", m.coverRadiusPx},
                {"redundantFraction", m.redundantFraction},
                {"flow", nameOf(kFlowMethods, m.flow)},
                {"flowNoisePx", m.flowNoisePx},
                {"flowTextureToNoise", m.flowTextureToNoise},
                {"colourFollow", m.colourFollow},
                {"angleFollowDeg", m.angleFollowDeg},
                {"clipFollowPx", m.clipFollowPx},
                {"followWeight", m.followWeight}};
}

json coherenceToJson(const CoherenceParams& c) {
    return json{{"enabled", c.enabled},
                {"reshapeWeight", c.reshapeWeight},
                {"reshapeTolerance", c.reshapeTolerance},
                {"stopHysteresis", c.stopHysteresis},
                {"fadeFrames", c.fadeFrames},
                {"growFrames", c.growFrames},
                {"misfitFrames", c.misfitFrames},
                {"colourSmoothing", c.colourSmoothing},
                {"minAnchorSpacing", c.minAnchorSpacing},
                {"boilPx", c.boilPx},
                {"minMatches", c.minMatches},
                {"cutThreshold", c.cutThreshold}};
}

json trackerToJson(const TrackerParams& t) {
    return json{{"kind", nameOf(kTrackerKinds, t.kind)},
                {"maxCorners", t.maxCorners},
                {"cornerFraction", t.cornerFraction},
                {"minSpacingPx", t.minSpacingPx},
                {"ratio", t.ratio},
                {"forwardBackwardPx", t.forwardBackwardPx},
                {"kltWindow", t.kltWindow},
                {"kltLevels", t.kltLevels}};
}

json layerToJson(const LayerParams& l) {
    return json{{"name", l.name},
                {"cellPx", l.cellPx},
                {"widthPx", l.widthPx},
                {"stepPx", l.stepPx},
                {"minSteps", l.minSteps},
                {"maxSteps", l.maxSteps},
                {"colourThreshold", l.colourThreshold},
                {"colourSpace", nameOf(kColourSpaces, l.colourSpace)},
                {"cutoffDeg", l.cutoffDeg},
                {"fieldLevel", l.fieldLevel},
                {"blurSigma", l.blurSigma},
                {"minDetail", nameOf(kDetailClasses, l.minDetail)}};
}

LayerParams makeLayer(const char* name, float cellPx, float widthPx, float stepPx, int maxSteps,
                      float colourThreshold, float cutoffDeg, int fieldLevel, float blurSigma,
                      DetailClass minDetail) {
    LayerParams l;
    l.name = name;
    l.cellPx = cellPx;
    l.widthPx = widthPx;
    l.stepPx = stepPx;
    l.minSteps = 2;
    l.maxSteps = maxSteps;
    l.colourThreshold = colourThreshold;
    l.cutoffDeg = cutoffDeg;
    l.fieldLevel = fieldLevel;
    l.blurSigma = blurSigma;
    l.minDetail = minDetail;
    return l;
}

// Coarse to fine, as in defaultCurlyLayers(): coarse layers stop on a smaller turn and tolerate more
// colour change (Chen 2011 §3.3). The widths stay a little above the cell so neighbours overlap.
PaintParams finePreset() {
    PaintParams p = defaultParams();
    p.curly.layers = {
        makeLayer("coarse", 10.f, 15.f, 6.f, 12, 34.f, 30.f, 1, 3.5f, DetailClass::Textureless),
        makeLayer("middle", 8.f, 8.5f, 3.5f, 12, 24.f, 42.f, 1, 2.f, DetailClass::Middle),
        makeLayer("fine", 4.5f, 5.f, 2.f, 10, 16.f, 55.f, 0, 1.f, DetailClass::Middle),
        makeLayer("detail", 3.f, 3.2f, 1.5f, 8, 12.f, 65.f, 0, 0.7f, DetailClass::High),
    };
    return p;
}

PaintParams boldPreset() {
    PaintParams p = defaultParams();
    p.curly.layers = {
        makeLayer("coarse", 32.f, 34.f, 12.f, 20, 48.f, 22.f, 3, 7.f, DetailClass::Textureless),
        makeLayer("middle", 16.f, 17.f, 6.f, 18, 34.f, 32.f, 2, 4.f, DetailClass::Middle),
        makeLayer("fine", 8.f, 8.5f, 3.5f, 14, 24.f, 45.f, 1, 2.f, DetailClass::High),
    };
    p.curly.light.bumpStrength = 2.6f;
    p.curly.adaptiveMaxLengthPx = 64.f;
    return p;
}

// What the paper describes literally: 4 samples per B-spline segment (§3.3) and anchors at the centres
// of the grid regions (§3.2.1).
PaintParams paperPreset() {
    PaintParams p = defaultParams();
    p.curly.tessellation = Tessellation::Fixed;
    p.curly.anchorJitter = 0.f;
    return p;
}

// Litwinowicz 1997, Table 1 and §3: the settings of Color Plates 2-5 with every stage on.
PaintParams impressionistPreset() {
    PaintParams p = defaultParams();
    p.style = Style::Impressionist;
    p.impressionist = ImpressionistParams{};
    return p;
}

// Table 1, Color Plates 6-8: fatter and longer strokes.
PaintParams fatPreset() {
    PaintParams p = impressionistPreset();
    p.impressionist.radiusMin = 4.0f;
    p.impressionist.radiusMax = 4.5f;
    p.impressionist.lengthMin = 8.f;
    p.impressionist.lengthMax = 20.f;
    return p;
}

// §4: "a fatter brush stroke radius of 8" gave Color Plate 6. Lengths from Table 1's plates 6-8 column;
// the initial spacing and the area bound grow with the radius so the stroke count stays sane while
// every pixel is still covered (a radius-8 disc spans 16 px).
PaintParams plate6Preset() {
    PaintParams p = fatPreset();
    p.impressionist.radiusMin = 8.f;
    p.impressionist.radiusMax = 8.f;
    p.impressionist.spacingPx = 4.f;
    p.impressionist.maxTriangleAreaPx2 = 8.f;
    p.impressionist.coverRadiusPx = 3.1f;  // the gap bound grows with the spacing too (1.55 px at spacing 2)
    p.impressionist.closenessPx = 0.5f;
    return p;
}

// §3.C and §4: Color Plate 5 exactly — radius 1.5-2.0, length 4-10, spacing 2 (76,800 strokes at
// 640x480), maximal area 2.0, closeness 0.25, clipped, gradient-normal with the paper's thin-plate fill.
PaintParams plate5Preset() {
    PaintParams p = impressionistPreset();
    p.impressionist.gradientFill = GradientFill::ThinPlate;
    p.impressionist.flowNoisePx = 0.f;   // every displacement as the flow gives it
    p.impressionist.flowTextureToNoise = 0.f;  // ... wherever the frame is flat, too
    p.impressionist.directionToNoise = 0.f;    // the paper's near-zero test alone, frame by frame
    p.impressionist.nearZeroHysteresis = 0.f;
    p.impressionist.coverRadiusPx = 0.f;      // new strokes by the area bound alone
    p.impressionist.redundantFraction = 0.f;  // deletion by the closeness test alone
    p.impressionist.colourFollow = 0.f;  // colours and directions re-sampled every frame, as the paper does
    p.impressionist.angleFollowDeg = 0.f;
    p.impressionist.clipFollowPx = 0.f;
    return p;
}

int hexDigit(char c) {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
}

}  // namespace

nlohmann::json toJson(const PaintParams& p) {
    const CurlyParams& c = p.curly;
    json layers = json::array();
    for (const auto& l : c.layers) layers.push_back(layerToJson(l));
    const auto& d = c.light.direction;
    return json{
        {"style", nameOf(kStyles, p.style)},
        {"seed", p.seed},
        {"canvas", toHexColour(p.canvas)},
        {"curly",
         {{"field",
           {{"edgeThreshold", c.field.edgeThreshold},
            {"regionPx", c.field.regionPx},
            {"fillSigma", c.field.fillSigma},
            {"detailMiddle", c.field.detailMiddle},
            {"detailHigh", c.field.detailHigh},
            {"blurSigma", c.field.blurSigma}}},
          {"layers", layers},
          {"anchorJitter", c.anchorJitter},
          {"tessellation", nameOf(kTessellations, c.tessellation)},
          {"adaptiveTolerancePx", c.adaptiveTolerancePx},
          {"adaptiveMaxLengthPx", c.adaptiveMaxLengthPx},
          {"brushCount", c.brushCount},
          {"light",
           {{"direction", json::array({d.x, d.y, d.z})},
            {"bumpStrength", c.light.bumpStrength},
            {"diffuse", c.light.diffuse},
            {"specular", c.light.specular},
            {"shininess", c.light.shininess}}}}},
        {"tracker", trackerToJson(p.tracker)},
        {"coherence", coherenceToJson(p.coherence)},
        {"impressionist", impressionistToJson(p.impressionist)}};
}

PaintParams paramsFromJson(const nlohmann::json& j, PaintParams base) {
    ObjectReader r(j, "");
    std::string preset;
    r.read("preset", preset);
    PaintParams p = preset.empty() ? std::move(base) : presetParams(preset);
    r.readEnum("style", kStyles, p.style);
    r.read("seed", p.seed);
    r.readColour("canvas", p.canvas);
    if (const json* curly = r.take("curly")) {
        ObjectReader cr(*curly, "curly");
        readCurly(cr, p.curly);
    }
    if (const json* tracker = r.take("tracker")) {
        ObjectReader tr(*tracker, "tracker");
        readTracker(tr, p.tracker);
    }
    if (const json* coherence = r.take("coherence")) {
        ObjectReader cr(*coherence, "coherence");
        readCoherence(cr, p.coherence);
    }
    if (const json* impressionist = r.take("impressionist")) {
        ObjectReader ir(*impressionist, "impressionist");
        readImpressionist(ir, p.impressionist);
    }
    r.rejectUnknownKeys();
    return p;
}

PaintParams loadConfigFile(const std::string& path, PaintParams base) {
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) throw UsageError("cannot read config '" + path + "': no such file");
    // A folder opens as an empty stream and would be reported as "malformed JSON at byte 1".
    if (std::filesystem::is_directory(path, ec)) throw UsageError("--config '" + path + "' is a folder, not a JSON file");
    std::ifstream in(path, std::ios::binary);
    if (!in) throw UsageError("cannot read config '" + path + "': cannot open the file");
    std::stringstream text;
    text << in.rdbuf();

    json j;
    try {
        j = json::parse(text.str());
    } catch (const json::parse_error& e) {
        // what() starts with "[json.exception.parse_error.101] "; the rest is the readable part.
        std::string reason = e.what();
        if (const size_t cut = reason.find("] "); cut != std::string::npos) reason = reason.substr(cut + 2);
        throw UsageError("config '" + path + "': malformed JSON at byte " + std::to_string(e.byte) + ": " + reason);
    }
    try {
        return paramsFromJson(j, std::move(base));
    } catch (const UsageError& e) {
        // "config: unknown key 'x'" becomes "config 'file.json': unknown key 'x'".
        std::string reason = e.what();
        if (reason.rfind("config: ", 0) == 0) reason = reason.substr(8);
        throw UsageError("config '" + path + "': " + reason);
    }
}

std::vector<std::string> presetNames() {
    return {"default", "fine", "bold", "paper", "impressionist", "fat", "plate5", "plate6"};
}

PaintParams presetParams(const std::string& name) {
    if (name == "default") return defaultParams();
    if (name == "fine") return finePreset();
    if (name == "bold") return boldPreset();
    if (name == "paper") return paperPreset();
    if (name == "impressionist") return impressionistPreset();
    if (name == "fat") return fatPreset();
    if (name == "plate5") return plate5Preset();
    if (name == "plate6") return plate6Preset();
    std::string known;
    for (const auto& n : presetNames()) known += (known.empty() ? "" : ", ") + n;
    throw UsageError("unknown preset '" + name + "': known presets are " + known);
}

glm::vec3 parseHexColour(const std::string& text) {
    const std::string digits = !text.empty() && text[0] == '#' ? text.substr(1) : text;
    const auto invalid = [&] { return UsageError("invalid colour '" + text + "': expected #RRGGBB"); };
    if (digits.size() != 6) throw invalid();
    glm::vec3 rgb;
    for (int ch = 0; ch < 3; ++ch) {
        const int hi = hexDigit(digits[size_t(2 * ch)]), lo = hexDigit(digits[size_t(2 * ch + 1)]);
        if (hi < 0 || lo < 0) throw invalid();
        rgb[ch] = float(hi * 16 + lo) / 255.f;
    }
    return rgb;
}

std::string toHexColour(glm::vec3 rgb) {
    char buf[8];
    const auto byte = [](float v) { return int(std::lround(std::clamp(v, 0.f, 1.f) * 255.f)); };
    std::snprintf(buf, sizeof buf, "#%02X%02X%02X", byte(rgb.r), byte(rgb.g), byte(rgb.b));
    return buf;
}

}  // namespace impasto
