#include "paint/stroke_quads.hpp"

#include <algorithm>
#include <bit>
#include <cmath>

#include <glm/geometric.hpp>

#include "base/error.hpp"
#include "base/float_to_int.hpp"
#include "strokes/bspline.hpp"
#include "strokes/curly_planner.hpp"

namespace impasto {
namespace {

glm::vec2 across(glm::vec2 tangent) { return {-tangent.y, tangent.x}; }

void appendStroke(const Stroke& s, const std::vector<CurveSample>& samples, std::vector<QuadInstance>& out,
                  std::vector<glm::vec4>* wideColours) {
    if (samples.empty()) return;
    float halfWidth = 0.5f * s.widthPx;
    float cap = halfWidth;
    float length = samples.back().arcLength;
    uint32_t colour = packColour(s.colour, s.opacity);
    // The anchor C0, where the CPU took the stroke's colour.
    uint32_t colourAt = packColourPoint(s.controlPoints.empty() ? samples.front().position : s.controlPoints.front());
    auto quad = [&](glm::vec2 p0, glm::vec2 n0, float s0, glm::vec2 p1, glm::vec2 n1, float s1) {
        out.push_back({{p0, p1}, {n0, n1}, {s0, s1, length, halfWidth}, colour, s.brush, cap, colourAt});
        if (wideColours) wideColours->push_back(glm::vec4(s.colour, s.opacity));
    };
    const CurveSample& first = samples.front();
    const CurveSample& last = samples.back();
    // The end caps are not quads of their own: the first and last pieces reach on along the end
    // tangents by the cap's length (s < 0 and s > length map to the caps' zones of the brush). Each
    // quad costs the driver a setup and the blocks along its edges, so two fewer per stroke is a
    // third or more of a short stroke's quads.
    const glm::vec2 start = first.position - first.tangent * cap, end = last.position + last.tangent * cap;
    if (samples.size() == 1) {
        quad(start, across(first.tangent), -cap, end, across(last.tangent), length + cap);
        return;
    }
    for (size_t i = 0; i + 1 < samples.size(); ++i) {
        const CurveSample& a = samples[i];
        const CurveSample& b = samples[i + 1];
        const bool isFirst = i == 0, isLast = i + 2 == samples.size();
        quad(isFirst ? start : a.position, across(a.tangent), isFirst ? -cap : a.arcLength, isLast ? end : b.position,
             across(b.tangent), isLast ? length + cap : b.arcLength);
    }
}

}  // namespace

uint32_t packColour(glm::vec3 c, float opacity) {
    auto byte = [](float v) { return roundToUint(std::clamp(v, 0.f, 1.f) * 255.f); };
    return byte(c.r) | byte(c.g) << 8 | byte(c.b) << 16 | byte(opacity) << 24;
}

namespace {

constexpr float kTrimUnit = 64.f;  // 1/64 px
constexpr float kTrimReach = 511.f;

uint32_t packTrim(float lo, float hi) {
    const auto half = [](float v) { return uint32_t(uint16_t(int16_t(v))); };
    return half(std::floor(lo * kTrimUnit)) | half(std::ceil(hi * kTrimUnit)) << 16;
}

void unpackTrim(float packed, float& lo, float& hi) {
    const uint32_t bits = std::bit_cast<uint32_t>(packed);
    lo = float(int16_t(uint16_t(bits & 0xFFFFu))) / kTrimUnit;
    hi = float(int16_t(uint16_t(bits >> 16))) / kTrimUnit;
}

}  // namespace

bool setTrim(QuadInstance& q, const QuadTrim& t) {
    const auto within = [](float lo, float hi) { return lo >= -kTrimReach && hi <= kTrimReach && lo < hi; };
    if (!within(t.alongLo, t.alongHi) || !within(t.acrossLo, t.acrossHi)) {
        q.arc.y = q.arc.z = 0.f;
        return false;
    }
    q.arc.y = std::bit_cast<float>(packTrim(t.alongLo, t.alongHi));
    q.arc.z = std::bit_cast<float>(packTrim(t.acrossLo, t.acrossHi));
    return true;
}

std::optional<QuadTrim> trimOf(const QuadInstance& q) {
    if (std::bit_cast<uint32_t>(q.arc.y) == 0 && std::bit_cast<uint32_t>(q.arc.z) == 0) return std::nullopt;
    QuadTrim t;
    unpackTrim(q.arc.y, t.alongLo, t.alongHi);
    unpackTrim(q.arc.z, t.acrossLo, t.acrossHi);
    return t;
}

uint32_t packColourPoint(glm::vec2 p) {
    auto quarter = [](float v) { return roundToUint(std::clamp(v, 0.f, 16383.75f) * 4.f); };
    return quarter(p.x) | quarter(p.y) << 16;
}

QuadBatch buildQuads(const std::vector<Stroke>& strokes, int layers, const CurlyParams& params) {
    QuadBatch batch;
    buildQuads(strokes, layers, params, batch);
    return batch;
}

void buildQuads(const std::vector<Stroke>& strokes, int layers, const CurlyParams& params, QuadBatch& batch,
                const std::vector<const std::vector<CurveSample>*>* centreLines) {
    if (centreLines && centreLines->size() != strokes.size())
        throw Error("quads: " + std::to_string(centreLines->size()) + " centre lines for " +
                    std::to_string(strokes.size()) + " strokes");
    batch.kind = QuadKind::Subcurve;
    batch.quads.clear();
    batch.wideColours.clear();
    batch.layerStart.assign(size_t(layers) + 1, 0);
    batch.strokesPerLayer.assign(size_t(layers), 0);
    std::vector<CurveSample> sampled;  // reused for every stroke sampled here
    for (int layer = 0; layer < layers; ++layer) {
        batch.layerStart[size_t(layer)] = uint32_t(batch.quads.size());
        for (size_t i = 0; i < strokes.size(); ++i) {
            const Stroke& s = strokes[i];
            if (s.layer != layer) continue;
            const std::vector<CurveSample>* known = centreLines ? (*centreLines)[i] : nullptr;
            if (!known || known->empty()) {
                strokeCentreLine(s.controlPoints, params, sampled);
                known = &sampled;
            }
            appendStroke(s, *known, batch.quads, batch.wide ? &batch.wideColours : nullptr);
            ++batch.strokesPerLayer[size_t(layer)];
        }
    }
    batch.layerStart[size_t(layers)] = uint32_t(batch.quads.size());
}

}  // namespace impasto
