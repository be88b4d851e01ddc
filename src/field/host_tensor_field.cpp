#include "field/host_tensor_field.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

#include <glm/common.hpp>
#include <glm/geometric.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "base/error.hpp"

namespace impasto {
namespace {

// The w component of an entry: where its tensor came from (common.glsl's kFrom*, TensorSource's values).
constexpr float kFromEdges = float(TensorSource::Edges), kFromFill = float(TensorSource::Fill),
                kFromPull = float(TensorSource::Pull), kFromPush = float(TensorSource::Push);

glm::vec2 normalizedTensor(glm::vec2 t) {
    const float len = glm::length(t);
    return len > 1e-12f ? t / len : glm::vec2(0.f);
}

// pyramid.glsl's fillFrom, over the 5 x 5 entries around (x, y) of a level (none outside it).
glm::vec4 fillAt(const glm::vec4* raw, int w, int h, int x, int y, const std::array<float, 9>& weightAt) {
    const glm::vec4 own = raw[y * w + x];
    if (own.z > 0.f) return own;
    glm::vec2 sum(0.f);
    float weight = 0.f;
    for (int dy = -2; dy <= 2; ++dy) {
        const int ny = y + dy;
        if (ny < 0 || ny >= h) continue;
        for (int dx = -2; dx <= 2; ++dx) {
            const int nx = x + dx;
            if (nx < 0 || nx >= w) continue;
            const glm::vec4 n = raw[ny * w + nx];
            if (n.z <= 0.f) continue;
            const float k = weightAt[size_t(dx * dx + dy * dy)];
            sum += k * glm::vec2(n);
            weight += k;
        }
    }
    const glm::vec2 t = normalizedTensor(sum);
    return weight > 0.f && glm::dot(t, t) > 0.f ? glm::vec4(t, 1.f, kFromFill) : glm::vec4(0.f);
}

// pyramid.glsl's pulledAt: parent (x, y) from the 4 x 4 children around its 2 x 2.
glm::vec4 pullAt(const glm::vec4* child, int cw, int ch, int x, int y) {
    constexpr float kTaps[4] = {1.f, 3.f, 3.f, 1.f};
    glm::vec2 sum(0.f);
    float weight = 0.f;
    for (int j = 0; j < 4; ++j) {
        const int cy = 2 * y + j - 1;
        if (cy < 0 || cy >= ch) continue;
        for (int i = 0; i < 4; ++i) {
            const int cx = 2 * x + i - 1;
            if (cx < 0 || cx >= cw) continue;
            const glm::vec4 n = child[cy * cw + cx];
            if (n.z <= 0.f) continue;
            const float k = kTaps[i] * kTaps[j];
            sum += k * glm::vec2(n);
            weight += k;
        }
    }
    const glm::vec2 t = normalizedTensor(sum);
    return weight > 0.f && glm::dot(t, t) > 0.f ? glm::vec4(t, 1.f, kFromPull) : glm::vec4(0.f);
}

// pyramid.glsl's pushInto: an entry still without a tensor takes its parents' bilinear value.
void pushAt(glm::vec4* child, int cw, int x, int y, const glm::vec4* parent, int pw, int ph) {
    glm::vec4& e = child[y * cw + x];
    if (e.z > 0.f) return;
    const auto at = [&](int px, int py) {
        return glm::vec2(parent[std::clamp(py, 0, ph - 1) * pw + std::clamp(px, 0, pw - 1)]);
    };
    const glm::vec2 f = (glm::vec2(float(x), float(y)) + 0.5f) * 0.5f - 0.5f;
    const int px = int(std::floor(f.x)), py = int(std::floor(f.y));
    const glm::vec2 t = f - glm::vec2(float(px), float(py));
    const glm::vec2 a = glm::mix(at(px, py), at(px + 1, py), t.x);
    const glm::vec2 b = glm::mix(at(px, py + 1), at(px + 1, py + 1), t.x);
    e = glm::vec4(glm::mix(a, b, t.y), 1.f, kFromPush);
}

// sobel_tensor.comp's gradient (gx, gy) and magnitude P of a row, from the rows above and below it
// (the nearest pixel past a side); the inner pixels in a loop that vectorises.
[[gnu::target_clones("avx2", "default")]] void sobelRow(const float* __restrict above, const float* __restrict here,
                                                        const float* __restrict below, int w, float* __restrict gx,
                                                        float* __restrict gy, float* __restrict P) {
    // Pixel x between its neighbours l and r.
    const auto at = [=](int x, int l, int r) {
        const float sx = 2.f * (here[r] - here[l]) + (below[r] - below[l]) + (above[r] - above[l]);
        const float sy = (below[l] + 2.f * below[x] + below[r]) - (above[l] + 2.f * above[x] + above[r]);
        gx[x] = sx;
        gy[x] = sy;
        P[x] = std::sqrt(sx * sx + sy * sy);
    };
    at(0, 0, std::min(1, w - 1));
    for (int x = 1; x < w - 1; ++x) at(x, x - 1, x + 1);
    if (w > 1) at(w - 1, w - 2, w - 1);
}

// The tensor (gx^2 - gy^2, 2 gx gy) / P of each strong pixel (strong: 1, else 0), else 0. Divided
// under no condition, by 1 where the pixel is not strong, so that the loop vectorises.
[[gnu::target_clones("avx2", "default")]] void tensorRow(const float* __restrict gx, const float* __restrict gy,
                                                         const float* __restrict P, const float* __restrict strong,
                                                         int w, float* __restrict a, float* __restrict b) {
    for (int x = 0; x < w; ++x) {
        const bool keep = strong[x] != 0.f;
        const float d = keep ? P[x] : 1.f;
        const float qa = (gx[x] * gx[x] - gy[x] * gy[x]) / d, qb = 2.f * gx[x] * gy[x] / d;
        a[x] = keep ? qa : 0.f;
        b[x] = keep ? qb : 0.f;
    }
}

[[gnu::target_clones("avx2", "default")]] void addRow(const float* __restrict row, int w, float* __restrict sums) {
    for (int x = 0; x < w; ++x) sums[x] += row[x];
}

// Stripes for a cv::parallel_for_ over `items` whose body takes scratch rows: a few a thread, not
// OpenCV's default of one an item, which would allocate the scratch once an item.
double stripesFor(int items) { return double(std::clamp(4 * cv::getNumThreads(), 1, std::max(1, items))); }

// fn(y) for every row of a level, over OpenCV's threads where the level is large enough to pay for
// them; each row writes only its own entries.
template <class Fn>
void forRows(int rows, int columns, const Fn& fn) {
    constexpr int kEntriesPerTask = 4096;
    if (rows * columns < 2 * kEntriesPerTask) {
        for (int y = 0; y < rows; ++y) fn(y);
        return;
    }
    const int perTask = std::max(1, kEntriesPerTask / std::max(1, columns));
    cv::parallel_for_(cv::Range(0, (rows + perTask - 1) / perTask), [&](const cv::Range& range) {
        for (int y = range.start * perTask; y < std::min(rows, range.end * perTask); ++y) fn(y);
    });
}

}  // namespace

cv::Mat fieldLuminance(const cv::Mat& rgb8) {
    if (rgb8.type() != CV_8UC3) throw Error("fieldLuminance: expected a CV_8UC3 RGB frame");
    cv::Mat unit, luminance;
    rgb8.convertTo(unit, CV_32FC3, 1.0 / 255.0);
    cv::transform(unit, luminance, cv::Matx13f(0.299f, 0.587f, 0.114f));
    return luminance;
}

int32_t blurRadius(float sigma) { return int32_t(std::ceil(3.f * sigma)); }

cv::Mat blurLuminance(const cv::Mat& luminance, float sigma) {
    if (luminance.type() != CV_32F) throw Error("blurLuminance: expected a CV_32F luminance");
    if (!(sigma > 0.f)) return luminance;
    const int32_t radius = blurRadius(sigma);
    cv::Mat kernel(1, 2 * radius + 1, CV_32F);
    double sum = 0.0;
    for (int32_t i = -radius; i <= radius; ++i) sum += std::exp(-double(i * i) / (2.0 * double(sigma) * sigma));
    for (int32_t i = -radius; i <= radius; ++i)
        kernel.at<float>(0, i + radius) = float(std::exp(-double(i * i) / (2.0 * double(sigma) * sigma)) / sum);
    cv::Mat blurred;
    cv::sepFilter2D(luminance, blurred, CV_32F, kernel, kernel, cv::Point(-1, -1), 0.0, cv::BORDER_REPLICATE);
    return blurred;
}

std::array<float, 9> fillWeights(float fillSigma) {
    std::array<float, 9> w{};
    for (int d2 = 0; d2 < 9; ++d2) w[size_t(d2)] = std::exp(-std::sqrt(float(d2)) / fillSigma);
    return w;
}

TensorPyramid pyramidFromEntries(const float* entries, const std::vector<PyramidLevelLayout>& levels, uint32_t width,
                                 uint32_t height, int regionPx) {
    TensorPyramid out;
    out.imageWidth = int(width);
    out.imageHeight = int(height);
    float side = float(std::max(1, regionPx));
    for (const PyramidLevelLayout& l : levels) {
        TensorLevel level;
        level.width = int(l.width);
        level.height = int(l.height);
        level.regionPx = side;
        level.tensor.resize(size_t(l.width) * l.height);
        level.source.resize(level.tensor.size());
        for (size_t i = 0; i < level.tensor.size(); ++i) {
            const float* e = entries + 4 * (l.offset + i);
            level.tensor[i] = {e[0], e[1]};
            level.source[i] = e[2] > 0.f ? TensorSource(std::lround(e[3])) : TensorSource::None;
        }
        out.levels.push_back(std::move(level));
        side *= 2.f;
    }
    return out;
}

HostTensorField::HostTensorField(uint32_t width, uint32_t height, const FieldParams& params, FieldOutputs outputs,
                                 std::vector<uint32_t> layerCellPx)
    : width_(width),
      height_(height),
      params_(params),
      levels_(pyramidLayout(width, height, uint32_t(std::max(1, params.regionPx)))),
      readPyramid_(outputs != FieldOutputs::Magnitude),
      readMagnitude_(outputs != FieldOutputs::Pyramid) {
    if (readPyramid_) {
        for (uint32_t cell : layerCellPx) {
            cells_.push_back(std::max(1u, cell));
            layerSums_.emplace_back(size_t((width + cells_.back() - 1) / cells_.back()) *
                                    ((height + cells_.back() - 1) / cells_.back()));
            for (uint32_t ry = 0; ry * cells_.back() < height; ++ry) regionRows_.push_back({cells_.size() - 1, int(ry)});
        }
        const size_t entries = levels_.back().offset + 1;
        sums_.resize(size_t(levels_[0].width) * levels_[0].height);
        raw_.resize(entries);
        filled_.resize(entries);
    }
    if (params.edgeHysteresis > 0.f && readPyramid_) verdict_.assign(size_t(width) * height, 0);
}

void HostTensorField::compute(const cv::Mat& luminance) {
    if (luminance.type() != CV_32F || uint32_t(luminance.cols) != width_ || uint32_t(luminance.rows) != height_)
        throw Error("internal error: the host tensor field expects its size's CV_32F luminance");
    const cv::Mat intensity = blurLuminance(luminance, params_.blurSigma);
    const int w = int(width_), h = int(height_);
    const bool keepMagnitude = readMagnitude_ || !cells_.empty();
    if (keepMagnitude) magnitude_.create(h, w, CV_32F);
    if (forgetVerdicts_) std::fill(verdict_.begin(), verdict_.end(), uint8_t(0));
    forgetVerdicts_ = false;

    // sobel_tensor.comp, and region_sum.comp's sums over each region's pixels in rows; bands of whole
    // region rows, so each band writes only its own sums.
    const int side = std::max(1, params_.regionPx);
    const int regionsX = readPyramid_ ? int(levels_[0].width) : 0;
    const int bands = (h + side - 1) / side;
    const bool hysteresis = !verdict_.empty();
    const float threshold = params_.edgeThreshold, band = params_.edgeHysteresis;
    std::fill(sums_.begin(), sums_.end(), glm::vec4(0.f));
    cv::parallel_for_(cv::Range(0, bands), [&](const cv::Range& range) {
        std::vector<float> rows(6 * size_t(w));  // per stripe
        float *gx = rows.data(), *gy = gx + w, *P = gy + w, *a = P + w, *b = a + w, *strong = b + w;
        for (int y = range.start * side; y < std::min(h, range.end * side); ++y) {
            float* mag = keepMagnitude ? magnitude_.ptr<float>(y) : P;
            sobelRow(intensity.ptr<float>(std::max(0, y - 1)), intensity.ptr<float>(y),
                     intensity.ptr<float>(std::min(h - 1, y + 1)), w, gx, gy, mag);
            if (!readPyramid_) continue;
            if (hysteresis) {
                uint8_t* verdict = verdict_.data() + size_t(y) * size_t(w);
                for (int x = 0; x < w; ++x) {
                    float t = threshold;
                    if (verdict[x] != 0) t *= verdict[x] == 2 ? 1.f - band : 1.f + band;
                    strong[x] = mag[x] > t ? 1.f : 0.f;
                    verdict[x] = mag[x] > t ? 2 : 1;
                }
            } else {
                for (int x = 0; x < w; ++x) strong[x] = mag[x] > threshold ? 1.f : 0.f;
            }
            tensorRow(gx, gy, mag, strong, w, a, b);
            // Each region's pixels summed one after another, row by row.
            glm::vec4* sums = sums_.data() + size_t(y / side) * size_t(regionsX);
            for (int rx = 0, x = 0; rx < regionsX; ++rx) {
                glm::vec4 sum = sums[rx];
                for (const int end = std::min(w, x + side); x < end; ++x) sum += glm::vec4(a[x], b[x], mag[x], strong[x]);
                sums[rx] = sum;
            }
        }
    }, stripesFor(bands));
    if (!readPyramid_) return;

    // region_sum.comp's layer sums of P: a task per region row of a layer, whose columns are summed
    // down its rows first, then across each region.
    cv::parallel_for_(cv::Range(0, int(regionRows_.size())), [&](const cv::Range& range) {
        std::vector<float> columns(static_cast<size_t>(w));  // per stripe
        for (int r = range.start; r < range.end; ++r) {
            const auto [k, ry] = regionRows_[size_t(r)];
            const int cell = int(cells_[k]), regions = (w + cell - 1) / cell;
            std::fill(columns.begin(), columns.end(), 0.f);
            for (int y = ry * cell; y < std::min(h, (ry + 1) * cell); ++y) addRow(magnitude_.ptr<float>(y), w, columns.data());
            float* sums = layerSums_[k].data() + size_t(ry) * size_t(regions);
            for (int rx = 0, x = 0; rx < regions; ++rx) {
                float sum = 0.f;
                for (const int end = std::min(w, x + cell); x < end; ++x) sum += columns[size_t(x)];
                sums[rx] = sum;
            }
        }
    }, stripesFor(int(regionRows_.size())));

    // pyramid_base.comp: each region's normalised tensor sum, where it has edge pixels.
    forRows(int(levels_[0].height), int(levels_[0].width), [&](int y) {
        for (size_t i = size_t(y) * levels_[0].width; i < size_t(y + 1) * levels_[0].width; ++i) {
            const glm::vec4 s = sums_[i];
            const glm::vec2 t = normalizedTensor(glm::vec2(s));
            raw_[i] = s.w > 0.f && glm::dot(t, t) > 0.f ? glm::vec4(t, 1.f, kFromEdges) : glm::vec4(0.f);
        }
    });
    // Fill and pull level by level up to 1x1, then push from the top down (pyramid_fill, _pull, _top, _push).
    const std::array<float, 9> weights = fillWeights(params_.fillSigma);
    for (size_t k = 0; k < levels_.size(); ++k) {
        const PyramidLevelLayout& l = levels_[k];
        const int lw = int(l.width), lh = int(l.height);
        const glm::vec4* raw = raw_.data() + l.offset;
        glm::vec4* filled = filled_.data() + l.offset;
        forRows(lh, lw, [&](int y) {
            for (int x = 0; x < lw; ++x) filled[y * lw + x] = fillAt(raw, lw, lh, x, y, weights);
        });
        if (k + 1 == levels_.size()) break;
        const PyramidLevelLayout& up = levels_[k + 1];
        glm::vec4* parent = raw_.data() + up.offset;
        forRows(int(up.height), int(up.width), [&](int y) {
            for (int x = 0; x < int(up.width); ++x) parent[y * int(up.width) + x] = pullAt(filled, lw, lh, x, y);
        });
    }
    for (size_t k = levels_.size() - 1; k-- > 0;) {
        const PyramidLevelLayout& l = levels_[k];
        const PyramidLevelLayout& up = levels_[k + 1];
        glm::vec4* child = filled_.data() + l.offset;
        const glm::vec4* parent = filled_.data() + up.offset;
        forRows(int(l.height), int(l.width), [&](int y) {
            for (int x = 0; x < int(l.width); ++x) pushAt(child, int(l.width), x, y, parent, int(up.width), int(up.height));
        });
    }
}

TensorPyramid HostTensorField::pyramid() const {
    if (!readPyramid_) throw Error("internal error: the tensor field was made without its pyramid");
    return pyramidFromEntries(&filled_[0].x, levels_, width_, height_, params_.regionPx);
}

std::vector<DetailMap> HostTensorField::detailMaps() const {
    if (!readPyramid_) throw Error("internal error: the tensor field was made without its pyramid");
    std::vector<DetailMap> maps;
    for (size_t k = 0; k < cells_.size(); ++k)
        maps.push_back(detailMapFromSums(layerSums_[k].data(), 1, width_, height_, cells_[k], params_));
    return maps;
}

}  // namespace impasto
