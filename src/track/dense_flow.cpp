#include "track/dense_flow.hpp"

#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include "impasto/error.hpp"

namespace impasto {

cv::Mat flowGrey(const cv::Mat& rgb8) {
    if (rgb8.empty() || rgb8.depth() != CV_8U) throw Error("flowGrey: expected an 8-bit frame");
    cv::Mat grey;
    if (rgb8.channels() == 1) return rgb8;
    cv::cvtColor(rgb8, grey, rgb8.channels() == 4 ? cv::COLOR_RGBA2GRAY : cv::COLOR_RGB2GRAY);
    return grey;
}

cv::Mat denseFlow(const cv::Mat& prevGrey, const cv::Mat& curGrey, FlowMethod method) {
    if (prevGrey.type() != CV_8U || curGrey.type() != CV_8U || prevGrey.size() != curGrey.size())
        throw Error("denseFlow: expected two CV_8U frames of one size");
    cv::Mat flow;
    if (method == FlowMethod::Farneback) {
        // OpenCV's documented defaults for video: 3 levels at scale 0.5, window 15, 3 iterations.
        cv::calcOpticalFlowFarneback(prevGrey, curGrey, flow, 0.5, 3, 15, 3, 5, 1.2, 0);
        return flow;
    }
    const int preset = method == FlowMethod::DisUltrafast ? cv::DISOpticalFlow::PRESET_ULTRAFAST
                       : method == FlowMethod::DisMedium  ? cv::DISOpticalFlow::PRESET_MEDIUM
                                                          : cv::DISOpticalFlow::PRESET_FAST;
    // Creating the DIS object is cheap next to the flow itself; a fresh one keeps this call stateless.
    cv::Ptr<cv::DISOpticalFlow> dis = cv::DISOpticalFlow::create(preset);
    dis->calc(prevGrey, curGrey, flow);
    return flow;
}

}  // namespace impasto
