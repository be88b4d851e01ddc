#include "track/dis_flow.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

#include "base/error.hpp"

namespace impasto {
namespace {

// I1 is read through this much replicated border, so a patch displaced past the edge still reads the
// edge's values (and is clamped there beyond it).
constexpr int kBorder = 16;
// Robust penalty Psi(s^2) = sqrt(s^2 + eps^2) and the data terms' normalisation by the gradient
// magnitude (|grad|^2 + zeta^2): Kroeger 2016 §2.3 after Brox 2004 and Zimmer 2011.
constexpr float kEpsilon = 0.001f;
constexpr float kZeta = 0.1f;
constexpr float kSorOmega = 1.6f;
constexpr int kSorIterations = 5;
constexpr int kMaxPatch = 32;

struct Level {
    int w = 0, h = 0;
    cv::Mat i0, gx, gy;  // CV_32F, w x h: the image flowed from and its (Sobel, 8x) gradient
    cv::Mat i1;          // CV_32F, the image flowed to, w x h
    cv::Mat i1ext;       // CV_32F, i1 with kBorder replicated on every side
};

// One patch of I0: its position and what the inverse search needs of it, fixed for the level.
struct Patch {
    int x0 = 0, y0 = 0;
    float sumGx = 0, sumGy = 0;
    float inv11 = 0, inv12 = 0, inv22 = 0;  // the inverse of the mean-normalised Hessian
    bool solvable = false;
};

// Over a ps x ps patch: the sums of d, d^2, d gx and d gy, with d = I1 (bilinear from r0) - I0 (t).
// Per-column partial sums, so the loop carries no reduction and vectorises.
[[gnu::target_clones("avx2", "default")]] void patchSums(const float* __restrict r0, size_t step, float w00, float w01,
                                                         float w10, float w11, const float* __restrict t,
                                                         const float* __restrict gx, const float* __restrict gy,
                                                         size_t tStep, int ps, float* out) {
    float ad[kMaxPatch] = {}, ad2[kMaxPatch] = {}, agx[kMaxPatch] = {}, agy[kMaxPatch] = {};
    for (int r = 0; r < ps; ++r, r0 += step, t += tStep, gx += tStep, gy += tStep) {
        const float* __restrict r1 = r0 + step;
        for (int c = 0; c < ps; ++c) {
            const float d = w00 * r0[c] + w01 * r0[c + 1] + w10 * r1[c] + w11 * r1[c + 1] - t[c];
            ad[c] += d;
            ad2[c] += d * d;
            agx[c] += d * gx[c];
            agy[c] += d * gy[c];
        }
    }
    out[0] = out[1] = out[2] = out[3] = 0.f;
    for (int c = 0; c < ps; ++c) {
        out[0] += ad[c];
        out[1] += ad2[c];
        out[2] += agx[c];
        out[3] += agy[c];
    }
}

class PatchSearch {
public:
    PatchSearch(const Level& level, const DisParams& p) : L_(level), p_(p) {
        ps_ = p.patchSize;
        ws_ = 1 + (L_.w - ps_) / p.patchStride;
        hs_ = 1 + (L_.h - ps_) / p.patchStride;
        patches_.resize(size_t(ws_) * size_t(hs_));
        const float n = float(ps_ * ps_);
        for (int is = 0; is < hs_; ++is)
            for (int js = 0; js < ws_; ++js) {
                Patch& q = patches_[size_t(is * ws_ + js)];
                q.x0 = js * p.patchStride;
                q.y0 = is * p.patchStride;
                float xx = 0, xy = 0, yy = 0, sx = 0, sy = 0;
                for (int r = 0; r < ps_; ++r) {
                    const float* gx = L_.gx.ptr<float>(q.y0 + r) + q.x0;
                    const float* gy = L_.gy.ptr<float>(q.y0 + r) + q.x0;
                    for (int c = 0; c < ps_; ++c) {
                        xx += gx[c] * gx[c];
                        xy += gx[c] * gy[c];
                        yy += gy[c] * gy[c];
                        sx += gx[c];
                        sy += gy[c];
                    }
                }
                // Mean normalisation takes the patch means out of both the residual and the gradient.
                xx -= sx * sx / n;
                xy -= sx * sy / n;
                yy -= sy * sy / n;
                const float det = xx * yy - xy * xy;
                q.sumGx = sx;
                q.sumGy = sy;
                q.solvable = det > 1e-6f * std::max(1.f, (xx + yy) * (xx + yy));
                if (q.solvable) {
                    q.inv11 = yy / det;
                    q.inv12 = -xy / det;
                    q.inv22 = xx / det;
                }
            }
    }

    int ws() const { return ws_; }
    int hs() const { return hs_; }

    // The patch flows, seeded from the dense flow (u, v) at each patch's centre.
    void run(const cv::Mat& u, const cv::Mat& v, std::vector<cv::Vec2f>& flow) const {
        flow.resize(patches_.size());
        for (size_t k = 0; k < patches_.size(); ++k) {
            const int cx = patches_[k].x0 + ps_ / 2, cy = patches_[k].y0 + ps_ / 2;
            flow[k] = cv::Vec2f(u.at<float>(cy, cx), v.at<float>(cy, cx));
        }
        if (!p_.spatialPropagation) {
            for (size_t k = 0; k < patches_.size(); ++k) descend(patches_[k], flow[k], p_.descentIterations);
            return;
        }
        // Two passes, each with half of the steps: down and right taking the flow of the patches above and
        // to the left where it fits better, then up and left from those below and to the right.
        const int steps = std::max(1, p_.descentIterations / 2);
        for (int is = 0; is < hs_; ++is)
            for (int js = 0; js < ws_; ++js) {
                const size_t k = size_t(is * ws_ + js);
                propagate(k, js > 0 ? k - 1 : k, is > 0 ? k - size_t(ws_) : k, flow);
                descend(patches_[k], flow[k], steps);
            }
        for (int is = hs_ - 1; is >= 0; --is)
            for (int js = ws_ - 1; js >= 0; --js) {
                const size_t k = size_t(is * ws_ + js);
                propagate(k, js < ws_ - 1 ? k + 1 : k, is < hs_ - 1 ? k + size_t(ws_) : k, flow);
                descend(patches_[k], flow[k], steps);
            }
    }

private:
    // Mean-normalised sum of squared differences of the patch against I1 displaced by s, and into b (when
    // given) the gradient-weighted sums the inverse search steps by.
    float residual(const Patch& q, const cv::Vec2f& s, float* b) const {
        float x = float(q.x0) + s[0], y = float(q.y0) + s[1];
        x = std::min(std::max(x, float(-kBorder)), float(L_.w + kBorder - ps_ - 1));
        y = std::min(std::max(y, float(-kBorder)), float(L_.h + kBorder - ps_ - 1));
        const int ix = int(std::floor(x)), iy = int(std::floor(y));
        const float a = x - float(ix), c = y - float(iy);
        const float w00 = (1.f - a) * (1.f - c), w01 = a * (1.f - c), w10 = (1.f - a) * c, w11 = a * c;
        float sums[4];
        patchSums(L_.i1ext.ptr<float>(iy + kBorder) + ix + kBorder, L_.i1ext.step1(), w00, w01, w10, w11,
                  L_.i0.ptr<float>(q.y0) + q.x0, L_.gx.ptr<float>(q.y0) + q.x0, L_.gy.ptr<float>(q.y0) + q.x0,
                  L_.i0.step1(), ps_, sums);
        const float sd = sums[0], sd2 = sums[1], sgx = sums[2], sgy = sums[3];
        const float mean = sd / float(ps_ * ps_);
        if (b) {
            b[0] = sgx - q.sumGx * mean;
            b[1] = sgy - q.sumGy * mean;
        }
        return sd2 - sd * mean;
    }

    void propagate(size_t k, size_t first, size_t second, std::vector<cv::Vec2f>& flow) const {
        if (first == k && second == k) return;
        const Patch& q = patches_[k];
        float best = residual(q, flow[k], nullptr);
        cv::Vec2f chosen = flow[k];
        for (size_t other : {first, second}) {
            if (other == k) continue;
            const float cost = residual(q, flow[other], nullptr);
            if (cost < best) {
                best = cost;
                chosen = flow[other];
            }
        }
        flow[k] = chosen;
    }

    void descend(const Patch& q, cv::Vec2f& s, int steps) const {
        if (!q.solvable) return;
        const cv::Vec2f start = s;
        // It stops once the patch's distance stops falling (that step still taken): near the answer the
        // steps only circle it, and more of them add noise, not accuracy.
        float last = std::numeric_limits<float>::infinity();
        for (int i = 0; i < steps; ++i) {
            float b[2];
            const float cost = residual(q, s, b);
            s[0] -= q.inv11 * b[0] + q.inv12 * b[1];
            s[1] -= q.inv12 * b[0] + q.inv22 * b[1];
            if (cost >= last) break;
            last = cost;
        }
        // A patch that ran further than its own size has found something else: it keeps where it started.
        const cv::Vec2f moved = s - start;
        if (moved.dot(moved) > float(ps_ * ps_)) s = start;
    }

    const Level& L_;
    const DisParams& p_;
    int ps_ = 0, ws_ = 0, hs_ = 0;
    std::vector<Patch> patches_;
};

// Kroeger 2016 §2.2: each pixel's flow is the mean of the flows of the patches over it, each weighted
// by 1 / max(1, |I1(x + u) - I0(x)|), its photometric error at the pixel. Patch by patch, since a patch
// reads I1 at one sub-pixel offset throughout; the last row and column of patches reach on to the
// frame's edge, over the pixels no patch covers.
void densify(const Level& L, const DisParams& p, int ws, int hs, const std::vector<cv::Vec2f>& flow, cv::Mat& u,
             cv::Mat& v) {
    const int ps = p.patchSize, st = p.patchStride;
    cv::Mat sums = cv::Mat::zeros(L.h, L.w, CV_32FC3);  // weighted u, weighted v, weight
    const size_t step = L.i1ext.step1();
    for (int is = 0; is < hs; ++is)
        for (int js = 0; js < ws; ++js) {
            const cv::Vec2f f = flow[size_t(is * ws + js)];
            const int x0 = js * st, y0 = is * st;
            const int x1 = js == ws - 1 ? L.w : x0 + ps, y1 = is == hs - 1 ? L.h : y0 + ps;
            float x = float(x0) + f[0], y = float(y0) + f[1];
            x = std::min(std::max(x, float(-kBorder)), float(L.w + kBorder - (x1 - x0) - 1));
            y = std::min(std::max(y, float(-kBorder)), float(L.h + kBorder - (y1 - y0) - 1));
            const int ix = int(std::floor(x)), iy = int(std::floor(y));
            const float a = x - float(ix), c = y - float(iy);
            const float w00 = (1.f - a) * (1.f - c), w01 = a * (1.f - c), w10 = (1.f - a) * c, w11 = a * c;
            const float* r0 = L.i1ext.ptr<float>(iy + kBorder) + ix + kBorder;
            for (int yy = y0; yy < y1; ++yy, r0 += step) {
                const float* r1 = r0 + step;
                const float* t = L.i0.ptr<float>(yy);
                float* out = sums.ptr<float>(yy);
                for (int k = 0; k < x1 - x0; ++k) {
                    const float d = w00 * r0[k] + w01 * r0[k + 1] + w10 * r1[k] + w11 * r1[k + 1] - t[x0 + k];
                    const float weight = 1.f / std::max(1.f, std::abs(d));
                    float* o = out + 3 * (x0 + k);
                    o[0] += weight * f[0];
                    o[1] += weight * f[1];
                    o[2] += weight;
                }
            }
        }
    for (int y = 0; y < L.h; ++y) {
        const float* in = sums.ptr<float>(y);
        float* pu = u.ptr<float>(y);
        float* pv = v.ptr<float>(y);
        for (int x = 0; x < L.w; ++x) {
            pu[x] = in[3 * x] / in[3 * x + 2];
            pv[x] = in[3 * x + 1] / in[3 * x + 2];
        }
    }
}

// The smoothness links of rows `rows` at the current increment: the robust weight of the whole flow's
// (u + du) forward differences, on the link to the right (kx) and the one below (ky); none past the edge.
[[gnu::target_clones("avx2", "default")]] void smoothness(const cv::Mat& up, const cv::Mat& vp, const cv::Mat& du,
                                                          const cv::Mat& dv, float alpha2, const cv::Range& rows,
                                                          cv::Mat& kx, cv::Mat& ky) {
    const int w = kx.cols - 2, h = kx.rows - 2;
    const float eps2 = kEpsilon * kEpsilon;
    for (int y = rows.start; y < rows.end; ++y) {
        const float *__restrict pu = up.ptr<float>(y + 1) + 1, *__restrict pv = vp.ptr<float>(y + 1) + 1;
        const float *__restrict nu = up.ptr<float>(y + 2) + 1, *__restrict nv = vp.ptr<float>(y + 2) + 1;
        const float *__restrict pdu = du.ptr<float>(y + 1) + 1, *__restrict pdv = dv.ptr<float>(y + 1) + 1;
        const float *__restrict ndu = du.ptr<float>(y + 2) + 1, *__restrict ndv = dv.ptr<float>(y + 2) + 1;
        float *__restrict pkx = kx.ptr<float>(y + 1) + 1, *__restrict pky = ky.ptr<float>(y + 1) + 1;
        const float down = y < h - 1 ? 1.f : 0.f;
#pragma GCC ivdep
        for (int x = 0; x < w; ++x) {
            const float uc = pu[x] + pdu[x], vc = pv[x] + pdv[x];
            const float ux = pu[x + 1] + pdu[x + 1] - uc, vx = pv[x + 1] + pdv[x + 1] - vc;
            const float uy = (nu[x] + ndu[x] - uc) * down, vy = (nv[x] + ndv[x] - vc) * down;
            const float k = alpha2 / std::sqrt(ux * ux + uy * uy + vx * vx + vy * vy + eps2);
            pkx[x] = k;
            pky[x] = k * down;
        }
        pkx[w - 1] = 0.f;  // the padded increment past the edge is zero, not the edge's: no link there
    }
}

struct DataTerm {
    const cv::Mat &ix, &iy, &iz, &ixx, &ixy, &iyy, &ixz, &iyz, &up, &vp, &du, &dv, &kx, &ky;
    cv::Mat &cu, &cv, &a12, &iu, &iv;
    float delta2, gamma2;
};

// Each pixel's 2x2 system at the current increment, for rows `rows`: the robust colour and gradient
// constancy terms (each normalised by its gradient), and the links' pull towards the neighbours' flow
// (their pull on the increment is what the sweeps add). Kept as the right-hand side without the
// neighbours' increments, the off-diagonal term and the reciprocal diagonals.
[[gnu::target_clones("avx2", "default")]] void dataTerm(const DataTerm& d, const cv::Range& rows) {
    const int w = d.cu.cols;
    const float zeta2 = kZeta * kZeta, eps2 = kEpsilon * kEpsilon, delta2 = d.delta2, gamma2 = d.gamma2;
    for (int y = rows.start; y < rows.end; ++y) {
        const float *__restrict pIx = d.ix.ptr<float>(y), *__restrict pIy = d.iy.ptr<float>(y);
        const float *__restrict pIz = d.iz.ptr<float>(y), *__restrict pIxx = d.ixx.ptr<float>(y);
        const float *__restrict pIxy = d.ixy.ptr<float>(y), *__restrict pIyy = d.iyy.ptr<float>(y);
        const float *__restrict pIxz = d.ixz.ptr<float>(y), *__restrict pIyz = d.iyz.ptr<float>(y);
        const float *__restrict pu = d.up.ptr<float>(y + 1) + 1, *__restrict pv = d.vp.ptr<float>(y + 1) + 1;
        const float *__restrict uu = d.up.ptr<float>(y) + 1, *__restrict uv = d.vp.ptr<float>(y) + 1;
        const float *__restrict lu = d.up.ptr<float>(y + 2) + 1, *__restrict lv = d.vp.ptr<float>(y + 2) + 1;
        const float *__restrict pdu = d.du.ptr<float>(y + 1) + 1, *__restrict pdv = d.dv.ptr<float>(y + 1) + 1;
        const float *__restrict pkx = d.kx.ptr<float>(y + 1) + 1, *__restrict pky = d.ky.ptr<float>(y + 1) + 1;
        const float *__restrict uky = d.ky.ptr<float>(y) + 1;
        float *__restrict pcu = d.cu.ptr<float>(y), *__restrict pcv = d.cv.ptr<float>(y);
        float *__restrict pa12 = d.a12.ptr<float>(y), *__restrict piu = d.iu.ptr<float>(y), *__restrict piv = d.iv.ptr<float>(y);
#pragma GCC ivdep
        for (int x = 0; x < w; ++x) {
            const float Ix = pIx[x], Iy = pIy[x], Iz = pIz[x];
            const float Ixx = pIxx[x], Ixy = pIxy[x], Iyy = pIyy[x], Ixz = pIxz[x], Iyz = pIyz[x];
            const float dU = pdu[x], dV = pdv[x];
            const float inorm = 1.f / (Ix * Ix + Iy * Iy + zeta2);
            const float ec = Iz + Ix * dU + Iy * dV;
            float weight = delta2 / std::sqrt(ec * ec * inorm + eps2) * inorm;
            float A11 = weight * Ix * Ix + zeta2, A12 = weight * Ix * Iy, A22 = weight * Iy * Iy + zeta2;
            float B1 = -weight * Iz * Ix, B2 = -weight * Iz * Iy;
            const float inx = 1.f / (Ixx * Ixx + Ixy * Ixy + zeta2), iny = 1.f / (Iyy * Iyy + Ixy * Ixy + zeta2);
            const float ex = Ixz + Ixx * dU + Ixy * dV, ey = Iyz + Ixy * dU + Iyy * dV;
            weight = gamma2 / std::sqrt(ex * ex * inx + ey * ey * iny + eps2);
            A11 += weight * (Ixx * Ixx * inx + Ixy * Ixy * iny);
            A12 += weight * (Ixx * Ixy * inx + Ixy * Iyy * iny);
            A22 += weight * (Ixy * Ixy * inx + Iyy * Iyy * iny);
            B1 -= weight * (Ixx * Ixz * inx + Ixy * Iyz * iny);
            B2 -= weight * (Ixy * Ixz * inx + Iyy * Iyz * iny);
            const float kl = pkx[x - 1], kr = pkx[x], ku = uky[x], kd = pky[x];
            B1 += kl * (pu[x - 1] - pu[x]) + kr * (pu[x + 1] - pu[x]) + ku * (uu[x] - pu[x]) + kd * (lu[x] - pu[x]);
            B2 += kl * (pv[x - 1] - pv[x]) + kr * (pv[x + 1] - pv[x]) + ku * (uv[x] - pv[x]) + kd * (lv[x] - pv[x]);
            const float sumK = kl + kr + ku + kd;
            pcu[x] = B1;
            pcv[x] = B2;
            pa12[x] = A12;
            piu[x] = 1.f / (A11 + sumK);
            piv[x] = 1.f / (A22 + sumK);
        }
    }
}

void centralDifferences(const cv::Mat& src, cv::Mat& dx, cv::Mat& dy) {
    cv::Sobel(src, dx, CV_32F, 1, 0, 1, 1.0, 0.0, cv::BORDER_REPLICATE);
    cv::Sobel(src, dy, CV_32F, 0, 1, 1, 1.0, 0.0, cv::BORDER_REPLICATE);
}

// The SOR unknowns and coefficients split by colour ((x + y) % 2): row y of colour c holds the pixels
// x = 2k + o, o = (y + c) % 2. For such a pixel the other colour's left and right neighbours are at k - 1 + o
// and k + o of the other plane's same row, the ones above and below at k of its rows y -+ 1. The
// increments have a border of zeros (a pixel past the edge moves nothing; its links weigh nothing).
class ColourPlanes {
public:
    ColourPlanes(int w, int h) : w_(w), h_(h), half_((w + 1) / 2) {
        for (int c = 0; c < 2; ++c) {
            du_[c] = cv::Mat::zeros(h + 2, half_ + 2, CV_32F);
            dv_[c] = cv::Mat::zeros(h + 2, half_ + 2, CV_32F);
            for (cv::Mat& m : coef_[c]) m = cv::Mat::zeros(h, half_, CV_32F);
        }
    }

    // From full frames: du, dv and kx, ky padded by one; the rest w x h.
    void split(const cv::Mat& du, const cv::Mat& dv, const cv::Mat& kx, const cv::Mat& ky, const cv::Mat& cu,
               const cv::Mat& cv, const cv::Mat& a12, const cv::Mat& iu, const cv::Mat& iv) {
        for (int c = 0; c < 2; ++c)
            for (int y = 0; y < h_; ++y) {
                const int o = (y + c) & 1;
                float* pdu = du_[c].ptr<float>(y + 1) + 1;
                float* pdv = dv_[c].ptr<float>(y + 1) + 1;
                float* q[kCoefficients];
                for (int i = 0; i < kCoefficients; ++i) q[i] = coef_[c][i].ptr<float>(y);
                const float *fdu = du.ptr<float>(y + 1) + 1, *fdv = dv.ptr<float>(y + 1) + 1;
                const float *fkx = kx.ptr<float>(y + 1) + 1, *fky = ky.ptr<float>(y + 1) + 1, *uky = ky.ptr<float>(y) + 1;
                const float *fcu = cu.ptr<float>(y), *fcv = cv.ptr<float>(y), *fa12 = a12.ptr<float>(y);
                const float *fiu = iu.ptr<float>(y), *fiv = iv.ptr<float>(y);
                for (int k = 0; k < half_; ++k) {
                    const int x = 2 * k + o;
                    if (x >= w_) {  // the shorter rows' last slot: fixed at zero
                        pdu[k] = pdv[k] = 0.f;
                        for (int i = 0; i < kCoefficients; ++i) q[i][k] = 0.f;
                        continue;
                    }
                    pdu[k] = fdu[x];
                    pdv[k] = fdv[x];
                    q[kCu][k] = fcu[x];
                    q[kCv][k] = fcv[x];
                    q[kA12][k] = fa12[x];
                    q[kIu][k] = fiu[x];
                    q[kIv][k] = fiv[x];
                    q[kLeft][k] = fkx[x - 1];
                    q[kRight][k] = fkx[x];
                    q[kUp][k] = uky[x];
                    q[kDown][k] = fky[x];
                }
            }
    }

    void merge(cv::Mat& du, cv::Mat& dv) const {
        for (int c = 0; c < 2; ++c)
            for (int y = 0; y < h_; ++y) {
                const int o = (y + c) & 1;
                const float* pdu = du_[c].ptr<float>(y + 1) + 1;
                const float* pdv = dv_[c].ptr<float>(y + 1) + 1;
                float *fdu = du.ptr<float>(y + 1) + 1, *fdv = dv.ptr<float>(y + 1) + 1;
                for (int k = 0; k < half_ && 2 * k + o < w_; ++k) {
                    fdu[2 * k + o] = pdu[k];
                    fdv[2 * k + o] = pdv[k];
                }
            }
    }

    void sweep(int c, const cv::Range& rows) {
        for (int y = rows.start; y < rows.end; ++y) sweepRow(c, y);
    }

private:
    enum { kCu, kCv, kA12, kIu, kIv, kLeft, kRight, kUp, kDown, kCoefficients };

    [[gnu::target_clones("avx2", "default")]] void sweepRow(int c, int y) {
        const int o = (y + c) & 1;
        float* __restrict pdu = du_[c].ptr<float>(y + 1) + 1;
        float* __restrict pdv = dv_[c].ptr<float>(y + 1) + 1;
        const float* __restrict ou = du_[1 - c].ptr<float>(y + 1) + 1;
        const float* __restrict ov = dv_[1 - c].ptr<float>(y + 1) + 1;
        const float* __restrict uu = du_[1 - c].ptr<float>(y) + 1;
        const float* __restrict uv = dv_[1 - c].ptr<float>(y) + 1;
        const float* __restrict lu = du_[1 - c].ptr<float>(y + 2) + 1;
        const float* __restrict lv = dv_[1 - c].ptr<float>(y + 2) + 1;
        const float* __restrict cu = coef_[c][kCu].ptr<float>(y);
        const float* __restrict cv = coef_[c][kCv].ptr<float>(y);
        const float* __restrict a12 = coef_[c][kA12].ptr<float>(y);
        const float* __restrict iu = coef_[c][kIu].ptr<float>(y);
        const float* __restrict iv = coef_[c][kIv].ptr<float>(y);
        const float* __restrict kl = coef_[c][kLeft].ptr<float>(y);
        const float* __restrict kr = coef_[c][kRight].ptr<float>(y);
        const float* __restrict ku = coef_[c][kUp].ptr<float>(y);
        const float* __restrict kd = coef_[c][kDown].ptr<float>(y);
        const float* __restrict leftU = ou - 1 + o;
        const float* __restrict leftV = ov - 1 + o;
        const float* __restrict rightU = ou + o;
        const float* __restrict rightV = ov + o;
        const int n = half_;
        // No iteration reads what another writes (the neighbours are the other colour's): say so, as the
        // compiler cannot prove it for this many arrays.
#pragma GCC ivdep
        for (int k = 0; k < n; ++k) {
            const float nu =
                (cu[k] + kl[k] * leftU[k] + kr[k] * rightU[k] + ku[k] * uu[k] + kd[k] * lu[k] - a12[k] * pdv[k]) * iu[k];
            const float du = pdu[k] + kSorOmega * (nu - pdu[k]);
            pdu[k] = du;
            const float nv =
                (cv[k] + kl[k] * leftV[k] + kr[k] * rightV[k] + ku[k] * uv[k] + kd[k] * lv[k] - a12[k] * du) * iv[k];
            pdv[k] += kSorOmega * (nv - pdv[k]);
        }
    }

    int w_, h_, half_;
    cv::Mat du_[2], dv_[2];
    cv::Mat coef_[2][kCoefficients];
};

// Kroeger 2016 §2.3: the variational refinement of the dense flow, linearised about I1 warped by the
// flow. Each fixed-point iteration re-weights the robust colour constancy, gradient constancy and
// smoothness terms at the current increment, then takes SOR sweeps of the linear system for it.
void refine(const Level& L, const DisParams& p, cv::Mat& u, cv::Mat& v) {
    const int w = L.w, h = L.h;
    cv::Mat mapX(h, w, CV_32F), mapY(h, w, CV_32F);
    for (int y = 0; y < h; ++y) {
        const float* pu = u.ptr<float>(y);
        const float* pv = v.ptr<float>(y);
        float* mx = mapX.ptr<float>(y);
        float* my = mapY.ptr<float>(y);
        for (int x = 0; x < w; ++x) {
            mx[x] = float(x) + pu[x];
            my[x] = float(y) + pv[x];
        }
    }
    cv::Mat warped, average, iz, ix, iy, ixz, iyz, ixx, ixy, iyy;
    cv::remap(L.i1, warped, mapX, mapY, cv::INTER_LINEAR, cv::BORDER_REPLICATE);
    cv::addWeighted(L.i0, 0.5, warped, 0.5, 0.0, average);
    cv::subtract(warped, L.i0, iz);
    centralDifferences(average, ix, iy);
    centralDifferences(iz, ixz, iyz);
    centralDifferences(ix, ixx, ixy);
    cv::Sobel(iy, iyy, CV_32F, 0, 1, 1, 1.0, 0.0, cv::BORDER_REPLICATE);

    // The increment and the links between neighbours live in frames one pixel wider all round, held at
    // zero: a link to outside the image weighs nothing and the sweeps need no edge cases.
    const cv::Size padded(w + 2, h + 2);
    cv::Mat du = cv::Mat::zeros(padded, CV_32F), dv = cv::Mat::zeros(padded, CV_32F);
    cv::Mat kx = cv::Mat::zeros(padded, CV_32F), ky = cv::Mat::zeros(padded, CV_32F);  // links right, down
    cv::Mat cu(h, w, CV_32F), cv_(h, w, CV_32F), a12(h, w, CV_32F), iu(h, w, CV_32F), iv(h, w, CV_32F);
    const float delta2 = p.delta / 2.f, gamma2 = p.gamma / 2.f, alpha2 = p.alpha / 2.f;
    ColourPlanes planes(w, h);
    // The flow, replicated one pixel out: a difference across the edge is zero.
    cv::Mat up, vp;
    cv::copyMakeBorder(u, up, 1, 1, 1, 1, cv::BORDER_REPLICATE);
    cv::copyMakeBorder(v, vp, 1, 1, 1, 1, cv::BORDER_REPLICATE);
    for (int iteration = 0; iteration < p.refineIterations; ++iteration) {
        // The robust weights at the current increment: the smoothness links first (they read the
        // neighbours' increment), then each pixel's linear system, whose neighbour-free parts are fixed
        // for this iteration's sweeps.
        cv::parallel_for_(cv::Range(0, h), [&](const cv::Range& rows) { smoothness(up, vp, du, dv, alpha2, rows, kx, ky); });
        cv::parallel_for_(cv::Range(0, h), [&](const cv::Range& rows) {
            DataTerm d{ix, iy, iz, ixx, ixy, iyy, ixz, iyz, up, vp, du, dv, kx, ky, cu, cv_, a12, iu, iv, delta2, gamma2};
            dataTerm(d, rows);
        });
        // Red-black SOR: pixels of one colour depend only on the other's. Each colour is held apart
        // (ColourPlanes), so a half-sweep reads its neighbours at fixed offsets: its rows vectorise, and run
        // in parallel.
        planes.split(du, dv, kx, ky, cu, cv_, a12, iu, iv);
        for (int sweep = 0; sweep < 2 * kSorIterations; ++sweep) {
            const int colour = sweep % 2;
            cv::parallel_for_(cv::Range(0, h), [&](const cv::Range& rows) { planes.sweep(colour, rows); });
        }
        planes.merge(du, dv);
    }
    u += du(cv::Rect(1, 1, w, h));
    v += dv(cv::Rect(1, 1, w, h));
}

}  // namespace

DisParams disUltrafast() {
    DisParams p;
    p.descentIterations = 12;
    p.refineIterations = 0;
    p.spatialPropagation = false;
    return p;
}

DisParams disFast() { return DisParams{}; }

DisParams disMedium() {
    DisParams p;
    p.finestScale = 1;
    p.patchSize = 12;
    p.patchStride = 3;
    p.descentIterations = 25;
    return p;
}

cv::Mat disFlow(const cv::Mat& prevGrey, const cv::Mat& curGrey, const DisParams& p) {
    if (prevGrey.type() != CV_8UC1 || curGrey.type() != CV_8UC1 || prevGrey.size() != curGrey.size() ||
        prevGrey.empty())
        throw Error("disFlow: expected two non-empty CV_8U frames of one size");
    if (p.patchSize < 2 || p.patchSize > kMaxPatch || p.patchStride < 1 || p.patchStride > p.patchSize || p.finestScale < 0 ||
        p.descentIterations < 1 || p.refineIterations < 0)
        throw Error("disFlow: invalid parameters");
    const int W = prevGrey.cols, H = prevGrey.rows;
    // As OpenCV chooses it: the coarsest level searches motions up to about a quarter of the frame and
    // keeps at least one patch across the smaller side.
    int coarsest = std::min(int(std::log2(double(std::max(W, H)) / (4.0 * p.patchSize)) + 0.5),
                            int(std::log2(double(std::min(W, H)) / p.patchSize)));
    coarsest = std::max(coarsest, 0);
    const int finest = std::min(p.finestScale, coarsest);

    std::vector<Level> levels(size_t(coarsest) + 1);
    // The pyramid is reduced at 8 bits, and only the levels searched are taken to floats.
    cv::Mat grey0 = prevGrey, grey1 = curGrey;
    for (int s = 0; s <= coarsest; ++s) {
        Level& L = levels[size_t(s)];
        L.w = W >> s;
        L.h = H >> s;
        // The finest level searched straight from the frame (one rounding to 8 bits, not one per level:
        // each adds noise that differs between the frames), the coarser ones each from the one below.
        if (s == finest && s > 0) {
            cv::resize(prevGrey, grey0, cv::Size(L.w, L.h), 0, 0, cv::INTER_AREA);
            cv::resize(curGrey, grey1, cv::Size(L.w, L.h), 0, 0, cv::INTER_AREA);
        } else if (s > finest) {
            cv::Mat r0, r1;
            cv::resize(grey0, r0, cv::Size(L.w, L.h), 0, 0, cv::INTER_AREA);
            cv::resize(grey1, r1, cv::Size(L.w, L.h), 0, 0, cv::INTER_AREA);
            grey0 = r0;
            grey1 = r1;
        }
        if (s >= finest) {
            grey0.convertTo(L.i0, CV_32F);
            grey1.convertTo(L.i1, CV_32F);
        }
    }
    cv::Mat u, v;
    for (int s = coarsest; s >= finest; --s) {
        Level& L = levels[size_t(s)];
        if (L.w < p.patchSize || L.h < p.patchSize) continue;
        // Sobel's raw response, eight times the gradient: the inverse search's steps are then an eighth of
        // Gauss-Newton's, a damped descent (OpenCV's DIS takes the same), which keeps patches whose only
        // texture is noise from wandering after it; textured ones still converge within the steps.
        cv::Sobel(L.i0, L.gx, CV_32F, 1, 0, 3, 1.0, 0.0, cv::BORDER_REPLICATE);
        cv::Sobel(L.i0, L.gy, CV_32F, 0, 1, 3, 1.0, 0.0, cv::BORDER_REPLICATE);
        cv::copyMakeBorder(L.i1, L.i1ext, kBorder, kBorder, kBorder, kBorder, cv::BORDER_REPLICATE);
        if (u.empty()) {
            u = cv::Mat::zeros(L.h, L.w, CV_32F);
            v = cv::Mat::zeros(L.h, L.w, CV_32F);
        } else {
            cv::resize(u, u, cv::Size(L.w, L.h), 0, 0, cv::INTER_LINEAR);
            cv::resize(v, v, cv::Size(L.w, L.h), 0, 0, cv::INTER_LINEAR);
            u *= 2.0;
            v *= 2.0;
        }
        const PatchSearch search(L, p);
        std::vector<cv::Vec2f> patchFlow;
        search.run(u, v, patchFlow);
        densify(L, p, search.ws(), search.hs(), patchFlow, u, v);
        if (p.refineIterations > 0) refine(L, p, u, v);
    }
    if (u.empty()) return cv::Mat::zeros(H, W, CV_32FC2);
    if (u.cols != W || u.rows != H) {
        const double scale = double(1 << finest);
        cv::resize(u, u, cv::Size(W, H), 0, 0, cv::INTER_LINEAR);
        cv::resize(v, v, cv::Size(W, H), 0, 0, cv::INTER_LINEAR);
        u *= scale;
        v *= scale;
    }
    cv::Mat flow;
    cv::merge(std::vector<cv::Mat>{u, v}, flow);
    return flow;
}

}  // namespace impasto
