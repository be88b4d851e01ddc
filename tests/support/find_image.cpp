// Finds a picture inside a screenshot: the normalised correlation (TM_CCOEFF_NORMED) of NEEDLE at its
// best place in HAYSTACK, and that place. Prints "SCORE X Y".
// Usage: impasto_find_image HAYSTACK.png NEEDLE.png
#include <cstdio>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

int main(int argc, char** argv) {
    if (argc != 3) {
        std::fprintf(stderr, "usage: impasto_find_image HAYSTACK.png NEEDLE.png\n");
        return 2;
    }
    const cv::Mat haystack = cv::imread(argv[1], cv::IMREAD_COLOR), needle = cv::imread(argv[2], cv::IMREAD_COLOR);
    if (haystack.empty() || needle.empty() || needle.cols > haystack.cols || needle.rows > haystack.rows) {
        std::fprintf(stderr, "impasto_find_image: cannot read both pictures, or the needle is the larger\n");
        return 1;
    }
    cv::Mat score;
    cv::matchTemplate(haystack, needle, score, cv::TM_CCOEFF_NORMED);
    double best = 0;
    cv::Point at;
    cv::minMaxLoc(score, nullptr, &best, nullptr, &at);
    std::printf("%.4f %d %d\n", best, at.x, at.y);
    return 0;
}
