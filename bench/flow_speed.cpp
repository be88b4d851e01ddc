// The core's Lucas-Kanade and dense flows side by side with OpenCV's (opencv_video, which the core does
// not link): the curly tracker's forward-backward KLT of 500 corners, and each dense flow preset,
// on a photo moved by a small affine map. Runs alternate ours / OpenCV's; medians are printed.
//   impasto_flow_speed [SIZE=1024x768] [RUNS=15] [PHOTO=fruits.jpg]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <string>
#include <vector>

#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include "base/params.hpp"
#include "track/corners.hpp"
#include "track/dense_flow.hpp"
#include "track/lucas_kanade.hpp"

using namespace impasto;

namespace {

double ms(const std::function<void()>& f) {
    const auto t0 = std::chrono::steady_clock::now();
    f();
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
}

// With IMPASTO_FLOW_SPEED_ONLY=NAME:ours (or :opencv) only that side of that race runs, once, for
// callgrind's instruction count (bench/flow_speed.sh).
void race(const char* name, int runs, const std::function<void()>& ours, const std::function<void()>& theirs) {
    if (const char* only = std::getenv("IMPASTO_FLOW_SPEED_ONLY")) {
        const std::string o(only);
        if (o == std::string(name) + ":ours") ours();
        if (o == std::string(name) + ":opencv") theirs();
        return;
    }
    std::vector<double> a, b;
    ours();
    theirs();
    for (int i = 0; i < runs; ++i) {
        a.push_back(ms(ours));
        b.push_back(ms(theirs));
    }
    std::printf("%-26s ours %8.2f ms  OpenCV %8.2f ms  ratio %.2f\n", name, median(a), median(b), median(a) / median(b));
}

}  // namespace

int main(int argc, char** argv) {
    int w = 1024, h = 768;
    if (argc > 1 && std::sscanf(argv[1], "%dx%d", &w, &h) != 2) return 2;
    const int runs = argc > 2 ? std::atoi(argv[2]) : 15;
    // A name from the opencv-doc data folder, or a path.
    const std::string name = argc > 3 ? argv[3] : "fruits.jpg";
    const std::string photo = name.find('/') == std::string::npos ? "/usr/share/doc/opencv-doc/examples/data/" + name : name;
    cv::Mat bgr = cv::imread(photo, cv::IMREAD_COLOR), a, b;
    if (bgr.empty()) {
        std::fprintf(stderr, "flow_speed: cannot read the photo %s\n", photo.c_str());
        return 1;
    }
    cv::resize(bgr, bgr, cv::Size(w, h), 0, 0, cv::INTER_AREA);
    cv::cvtColor(bgr, a, cv::COLOR_BGR2GRAY);
    cv::Matx23d m = cv::getRotationMatrix2D(cv::Point2f(float(w) / 2, float(h) / 2), 1.0, 1.01);
    m(0, 2) += 4.5;
    m(1, 2) -= 2.5;
    cv::warpAffine(a, b, m, a.size(), cv::INTER_CUBIC, cv::BORDER_REFLECT);
    std::printf("%dx%d, %d runs each, %d OpenCV threads\n", w, h, runs, cv::getNumThreads());

    CornerParams cp;
    cp.maxCorners = 500;
    CornerBuffers buffers;
    const std::vector<cv::Point2f> corners = detectHarrisCorners(a, cp, buffers).points;
    std::printf("%zu corners\n", corners.size());
    const LkParams lk;  // window 21, 3 levels: the curly tracker's
    // As the tracker runs: each frame's pyramid built once, then tracked forward and back.
    // The tracker keeps its pyramids' buffers from frame to frame; so do both sides here.
    LkPyramid pa, pb;
    std::vector<cv::Mat> cva, cvb;
    race("klt", runs,
         [&] {
             buildLkPyramid(a, lk.window, lk.maxLevel, pa);
             buildLkPyramid(b, lk.window, lk.maxLevel, pb);
             std::vector<cv::Point2f> fwd, bwd;
             std::vector<uint8_t> s1, s2;
             trackLucasKanade(pa, pb, corners, fwd, s1, lk);
             trackLucasKanade(pb, pa, fwd, bwd, s2, lk);
         },
         [&] {
             const cv::Size win(lk.window, lk.window);
             cv::buildOpticalFlowPyramid(a, cva, win, lk.maxLevel, true, cv::BORDER_REFLECT_101, cv::BORDER_CONSTANT, false);
             cv::buildOpticalFlowPyramid(b, cvb, win, lk.maxLevel, true, cv::BORDER_REFLECT_101, cv::BORDER_CONSTANT, false);
             std::vector<cv::Point2f> fwd, bwd;
             std::vector<uchar> s1, s2;
             std::vector<float> e;
             const cv::TermCriteria stop(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 30, 0.01);
             cv::calcOpticalFlowPyrLK(cva, cvb, corners, fwd, s1, e, win, lk.maxLevel, stop);
             cv::calcOpticalFlowPyrLK(cvb, cva, fwd, bwd, s2, e, win, lk.maxLevel, stop);
         });
    race("klt-pyramid", runs, [&] { buildLkPyramid(a, lk.window, lk.maxLevel, pa); },
         [&] {
             cv::buildOpticalFlowPyramid(a, cva, cv::Size(lk.window, lk.window), lk.maxLevel, true,
                                         cv::BORDER_REFLECT_101, cv::BORDER_CONSTANT, false);
         });
    const struct {
        const char* name;
        FlowMethod method;
        int preset;
    } presets[] = {{"dis-ultrafast", FlowMethod::DisUltrafast, cv::DISOpticalFlow::PRESET_ULTRAFAST},
                   {"dis-fast", FlowMethod::DisFast, cv::DISOpticalFlow::PRESET_FAST},
                   {"dis-medium", FlowMethod::DisMedium, cv::DISOpticalFlow::PRESET_MEDIUM},
                   {"farneback", FlowMethod::Farneback, -1}};
    for (const auto& p : presets) {
        cv::Mat flow;
        race(p.name, p.preset < 0 ? std::max(3, runs / 5) : runs, [&] { flow = denseFlow(a, b, p.method); },
             [&] {
                 if (p.preset < 0) cv::calcOpticalFlowFarneback(a, b, flow, 0.5, 3, 15, 3, 5, 1.2, 0);
                 else cv::DISOpticalFlow::create(p.preset)->calc(a, b, flow);
             });
    }
    return 0;
}
