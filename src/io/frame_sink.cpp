#include "io/frame_sink.hpp"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <optional>
#include <system_error>
#include <vector>

#include "base/error.hpp"
#include "io/atomic_file.hpp"
#include "io/audio_mux.hpp"
#include "io/image_io.hpp"
#include "io/media_backend.hpp"

namespace impasto {
namespace fs = std::filesystem;

namespace {

std::string sizeText(const cv::Size& s) { return std::to_string(s.width) + "x" + std::to_string(s.height); }

class SequenceSink final : public FrameSink {
public:
    SequenceSink(std::string pattern, std::string audioFrom, int firstNumber)
        : pattern_(std::move(pattern)), audioFrom_(std::move(audioFrom)), firstNumber_(firstNumber) {}

    void write(const cv::Mat& rgb8) override {
        const std::string path = formatSequencePath(pattern_, firstNumber_ + framesWritten_);
        if (framesWritten_ == 0) size_ = rgb8.size();
        if (rgb8.size() != size_)
            throw Error("cannot write frame " + std::to_string(framesWritten_) + " of '" + pattern_ + "' ('" + path +
                        "'): it is " + sizeText(rgb8.size()) + ", expected " + sizeText(size_));
        if (rgb8.depth() == CV_32F)
            writeWideImageAtomic(path, rgb8);
        else
            writeImageAtomic(path, rgb8);
        ++framesWritten_;
    }

    void finish() override {
        if (framesWritten_ == 0) throw Error("cannot write '" + pattern_ + "': no frames were written");
        if (couldLendAudio(audioFrom_) && probeHasAudio(audioFrom_).value_or(false))
            warning_ = "'" + pattern_ + "' is an image sequence: the sound of '" + audioFrom_ + "' is not kept";
    }

private:
    std::string pattern_, audioFrom_;
    int firstNumber_;
    cv::Size size_;
};

}  // namespace

std::unique_ptr<FrameSink> FrameSink::create(const std::string& path, const VideoInfo& info,
                                             const std::string& audioFrom, int firstNumber) {
    checkVideoOutputPath(path);
    if (isSequencePattern(path)) return std::make_unique<SequenceSink>(path, audioFrom, firstNumber);
    return mediaBackend().createVideoSink(path, info, audioFrom);
}

}  // namespace impasto
