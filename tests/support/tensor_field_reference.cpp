#include "support/tensor_field_reference.hpp"

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>

namespace impasto::reference {
namespace {

struct Entry {
    glm::vec2 t{0.f};
    bool has = false;
    TensorSource source = TensorSource::None;
};
using Level = std::vector<Entry>;

glm::vec2 normalized(glm::vec2 t) {
    float len = glm::length(t);
    return len > 1e-12f ? t / len : glm::vec2(0.f);
}

}  // namespace

ReferenceField computeTensorField(const cv::Mat& rgb8, const FieldParams& params,
                                  const std::vector<int>& layerCellPx) {
    const int W = rgb8.cols, H = rgb8.rows;
    std::vector<float> luma(size_t(W) * H);
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) {
            cv::Vec3b c = rgb8.at<cv::Vec3b>(y, x);
            luma[size_t(y) * W + x] = (0.299f * c[0] + 0.587f * c[1] + 0.114f * c[2]) / 255.f;
        }
    auto I = [&](int x, int y) {
        return luma[size_t(std::clamp(y, 0, H - 1)) * W + size_t(std::clamp(x, 0, W - 1))];
    };

    ReferenceField out;
    out.pixelTensor.resize(size_t(W) * H);
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) {
            // Chen 2011 eq. 1-5.
            float gx = 2 * I(x + 1, y) - 2 * I(x - 1, y) + I(x + 1, y + 1) - I(x - 1, y + 1) + I(x + 1, y - 1) -
                       I(x - 1, y - 1);
            float gy = I(x - 1, y + 1) + 2 * I(x, y + 1) + I(x + 1, y + 1) - I(x - 1, y - 1) - 2 * I(x, y - 1) -
                       I(x + 1, y - 1);
            float P = std::sqrt(gx * gx + gy * gy);
            float theta = std::atan2(gy, gx);
            bool strong = P > params.edgeThreshold;
            glm::vec2 t = strong ? P * glm::vec2(std::cos(2 * theta), std::sin(2 * theta)) : glm::vec2(0.f);
            out.pixelTensor[size_t(y) * W + x] = {t, P, strong ? 1.f : 0.f};
        }

    auto regionSums = [&](int cell, int rx, int ry) {
        std::vector<glm::vec4> sums(size_t(rx) * ry, glm::vec4(0.f));
        for (int y = 0; y < H; ++y)
            for (int x = 0; x < W; ++x) sums[size_t(y / cell) * rx + x / cell] += out.pixelTensor[size_t(y) * W + x];
        return sums;
    };

    // Pyramid base: normalised region sums.
    const int region = std::max(1, params.regionPx);
    std::vector<int> ws{(W + region - 1) / region}, hs{(H + region - 1) / region};
    while (ws.back() > 1 || hs.back() > 1) {
        ws.push_back((ws.back() + 1) / 2);
        hs.push_back((hs.back() + 1) / 2);
    }
    const size_t levels = ws.size();
    std::vector<Level> raw(levels), filled(levels);
    {
        auto sums = regionSums(region, ws[0], hs[0]);
        raw[0].resize(sums.size());
        for (size_t i = 0; i < sums.size(); ++i) {
            glm::vec2 t = normalized({sums[i].x, sums[i].y});
            if (sums[i].w > 0 && glm::dot(t, t) > 0) raw[0][i] = {t, true, TensorSource::Edges};
        }
    }
    // Pull: fill from the 5x5 window, then a binomial low-pass and subsample.
    const float taps[4] = {1, 3, 3, 1};
    for (size_t k = 0; k < levels; ++k) {
        int w = ws[k], h = hs[k];
        filled[k].resize(size_t(w) * h);
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) {
                const Entry& own = raw[k][size_t(y) * w + x];
                if (own.has) {
                    filled[k][size_t(y) * w + x] = own;
                    continue;
                }
                glm::vec2 sum(0.f);
                float weight = 0;
                for (int dy = -2; dy <= 2; ++dy)
                    for (int dx = -2; dx <= 2; ++dx) {
                        int qx = x + dx, qy = y + dy;
                        if (qx < 0 || qy < 0 || qx >= w || qy >= h) continue;
                        const Entry& n = raw[k][size_t(qy) * w + qx];
                        if (!n.has) continue;
                        float kk = std::exp(-std::sqrt(float(dx * dx + dy * dy)) / params.fillSigma);
                        sum += kk * n.t;
                        weight += kk;
                    }
                glm::vec2 t = normalized(sum);
                if (weight > 0 && glm::dot(t, t) > 0) filled[k][size_t(y) * w + x] = {t, true, TensorSource::Fill};
            }
        if (k + 1 == levels) break;
        int pw = ws[k + 1], ph = hs[k + 1];
        raw[k + 1].resize(size_t(pw) * ph);
        for (int y = 0; y < ph; ++y)
            for (int x = 0; x < pw; ++x) {
                glm::vec2 sum(0.f);
                float weight = 0;
                for (int j = 0; j < 4; ++j)
                    for (int i = 0; i < 4; ++i) {
                        int cx = 2 * x + i - 1, cy = 2 * y + j - 1;
                        if (cx < 0 || cy < 0 || cx >= w || cy >= h) continue;
                        const Entry& n = filled[k][size_t(cy) * w + cx];
                        if (!n.has) continue;
                        sum += taps[i] * taps[j] * n.t;
                        weight += taps[i] * taps[j];
                    }
                glm::vec2 t = normalized(sum);
                if (weight > 0 && glm::dot(t, t) > 0) raw[k + 1][size_t(y) * pw + x] = {t, true, TensorSource::Pull};
            }
    }
    // Push: top down, empty regions take the bilinear value of the level above.
    for (size_t k = levels - 1; k-- > 0;) {
        int w = ws[k], h = hs[k], pw = ws[k + 1], ph = hs[k + 1];
        auto parent = [&](int x, int y) {
            return filled[k + 1][size_t(std::clamp(y, 0, ph - 1)) * pw + size_t(std::clamp(x, 0, pw - 1))].t;
        };
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) {
                Entry& e = filled[k][size_t(y) * w + x];
                if (e.has) continue;
                float fx = (x + 0.5f) * 0.5f - 0.5f, fy = (y + 0.5f) * 0.5f - 0.5f;
                int px = int(std::floor(fx)), py = int(std::floor(fy));
                float tx = fx - px, ty = fy - py;
                glm::vec2 a = parent(px, py) * (1 - tx) + parent(px + 1, py) * tx;
                glm::vec2 b = parent(px, py + 1) * (1 - tx) + parent(px + 1, py + 1) * tx;
                e = {a * (1 - ty) + b * ty, true, TensorSource::Push};
            }
    }
    out.pyramid.imageWidth = W;
    out.pyramid.imageHeight = H;
    float regionPx = float(region);
    for (size_t k = 0; k < levels; ++k) {
        TensorLevel l;
        l.width = ws[k];
        l.height = hs[k];
        l.regionPx = regionPx;
        for (const Entry& e : filled[k]) {
            l.tensor.push_back(e.t);
            l.source.push_back(e.has ? e.source : TensorSource::None);
        }
        out.pyramid.levels.push_back(std::move(l));
        regionPx *= 2;
    }
    // Detail classes per layer from the mean edge magnitude of its regions.
    for (int cell : layerCellPx) {
        int rx = (W + cell - 1) / cell, ry = (H + cell - 1) / cell;
        auto sums = regionSums(cell, rx, ry);
        DetailMap m;
        m.width = rx;
        m.height = ry;
        m.cellPx = float(cell);
        for (int y = 0; y < ry; ++y)
            for (int x = 0; x < rx; ++x) {
                int w = std::min(cell, W - x * cell), h = std::min(cell, H - y * cell);
                float mean = sums[size_t(y) * rx + x].z / float(w * h);
                m.meanMagnitude.push_back(mean);
                m.cls.push_back(mean >= params.detailHigh     ? DetailClass::High
                                : mean >= params.detailMiddle ? DetailClass::Middle
                                                              : DetailClass::Textureless);
            }
        out.detail.push_back(std::move(m));
    }
    return out;
}

}  // namespace impasto::reference
