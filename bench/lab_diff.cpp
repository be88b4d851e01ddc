// Mean, 99th-percentile and largest CIE76 colour difference (dE76) between two pictures of one size,
// in OpenCV's Lab from float sRGB (L in 0..100), unblurred: how far a shader change moves the look.
// Built and run by bench/relief_look.sh.
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cstdio>
#include <vector>

static cv::Mat lab(const char* path) {
    cv::Mat bgr = cv::imread(path, cv::IMREAD_COLOR);
    if (bgr.empty()) return {};
    cv::Mat f, out;
    bgr.convertTo(f, CV_32FC3, 1.0 / 255.0);
    cv::cvtColor(f, out, cv::COLOR_BGR2Lab);
    return out;
}

int main(int argc, char** argv) {
    if (argc != 3) {
        std::fprintf(stderr, "usage: lab_diff A.png B.png\n");
        return 2;
    }
    const cv::Mat a = lab(argv[1]), b = lab(argv[2]);
    if (a.empty() || b.empty() || a.size() != b.size()) {
        std::fprintf(stderr, "lab_diff: cannot read '%s' and '%s' as pictures of one size\n", argv[1], argv[2]);
        return 1;
    }
    std::vector<float> de;
    de.reserve(a.total());
    double sum = 0;
    size_t differing = 0;
    for (int y = 0; y < a.rows; ++y)
        for (int x = 0; x < a.cols; ++x) {
            const cv::Vec3f d = a.at<cv::Vec3f>(y, x) - b.at<cv::Vec3f>(y, x);
            const float e = std::sqrt(d.dot(d));
            de.push_back(e);
            sum += e;
            differing += e > 0;
        }
    std::sort(de.begin(), de.end());
    std::printf("mean dE76 %.6f  p99 %.3f  max %.2f  pixels differing %.3f%%\n", sum / double(de.size()),
                de[de.size() * 99 / 100], de.back(), 100.0 * double(differing) / double(de.size()));
    return 0;
}
