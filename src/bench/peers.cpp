#include "bench/peers.hpp"

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <system_error>

#include <opencv2/imgproc.hpp>
#include <opencv2/photo.hpp>
#include <opencv2/xphoto.hpp>

#include "base/error.hpp"
#include "io/image_io.hpp"
#include "io/subprocess.hpp"

namespace impasto {
namespace {

using Clock = std::chrono::steady_clock;

double msSince(Clock::time_point start) {
    return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

void checkFrames(const std::string& peer, const std::vector<cv::Mat>& frames) {
    for (size_t i = 0; i < frames.size(); ++i)
        if (frames[i].empty() || frames[i].type() != CV_8UC3)
            throw Error(peer + ": frame " + std::to_string(i) + " is not 8-bit RGB (CV_8UC3)");
}

// OpenCV's filters expect BGR. The conversions are left out of the time: they are our frame layout's cost,
// not the filter's.
PeerResult runOpenCvFilter(const std::string& name, const std::vector<cv::Mat>& rgbFrames,
                           const std::function<void(const cv::Mat&, cv::Mat&)>& filter) {
    checkFrames(name, rgbFrames);
    PeerResult result{name, {}, {}, {}};
    for (const cv::Mat& rgb : rgbFrames) {
        cv::Mat bgr, outBgr, outRgb;
        cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
        const auto start = Clock::now();
        filter(bgr, outBgr);
        result.msPerFrame.push_back(msSince(start));
        cv::cvtColor(outBgr, outRgb, cv::COLOR_BGR2RGB);
        result.frames.push_back(outRgb);
    }
    return result;
}

// gmic colours its messages with ANSI escapes; the reason we pass on is one plain line, preferably its
// "*** Error *** ..." line.
std::string gmicFailureLine(const std::string& err) {
    std::string plain;
    for (size_t i = 0; i < err.size(); ++i) {
        if (err[i] == '\x1b') {
            while (i < err.size() && err[i] != 'm') ++i;
            continue;
        }
        plain += err[i];
    }
    std::string chosen;
    size_t start = 0;
    while (start < plain.size()) {
        size_t end = plain.find('\n', start);
        if (end == std::string::npos) end = plain.size();
        const std::string line = plain.substr(start, end - start);
        if (line.find("*** Error") != std::string::npos) return line;
        if (line.find_first_not_of(" \t\r") != std::string::npos) chosen = line;
        start = end + 1;
    }
    return chosen;
}

// G'MIC's "Brushify" as its GUI plug-in calls it (shape, ratio, sizes, orientations, density ...), with the
// parameters the issue measured. Debian 12's gmic 2.9.4 has it.
const std::vector<std::string> kBrushifyArgs = {"fx_brushify",
                                                "7,0.25,4,64,25,12,0,2,4,0.2,0.5,30,1,1,1,5,0,0.2,1"};

}  // namespace

PeerResult runOilPainting(const std::vector<cv::Mat>& rgbFrames) {
    return runOpenCvFilter("opencv xphoto::oilPainting(7,1)", rgbFrames,
                           [](const cv::Mat& src, cv::Mat& dst) { cv::xphoto::oilPainting(src, dst, 7, 1); });
}

PeerResult runStylization(const std::vector<cv::Mat>& rgbFrames) {
    return runOpenCvFilter("opencv stylization", rgbFrames,
                           [](const cv::Mat& src, cv::Mat& dst) { cv::stylization(src, dst); });
}

PeerResult runGmicBrushify(const std::vector<cv::Mat>& rgbFrames, const std::string& workDir) {
    namespace fs = std::filesystem;
    const std::string name = "gmic fx_brushify";
    checkFrames(name, rgbFrames);
    PeerResult result{name, {}, {}, {}};
    if (findProgram("gmic").empty()) {
        result.skipped = "gmic not installed (apt-get install gmic)";
        return result;
    }
    // gmic reads its arguments as its own language: '$' and '{}' are substituted, ',' and '"' split
    // arguments, so a file name holding one of them never reaches the PNG reader intact.
    if (workDir.find_first_of("$,{}\"") != std::string::npos) {
        result.skipped = "work folder '" + workDir + "' has a character gmic rewrites ($ , { } \")";
        return result;
    }
    std::error_code ec;
    fs::create_directories(workDir, ec);
    if (ec) throw Error("cannot create '" + workDir + "': " + ec.message());

    for (size_t i = 0; i < rgbFrames.size(); ++i) {
        char stem[32];
        std::snprintf(stem, sizeof stem, "gmic_%05zu", i);
        const std::string in = (fs::path(workDir) / (std::string(stem) + "_in.png")).string();
        const std::string out = (fs::path(workDir) / (std::string(stem) + "_out.png")).string();
        writeImageAtomic(in, rgbFrames[i]);
        fs::remove(out, ec);  // a stale result must not pass for this run's

        std::vector<std::string> argv = {"gmic", in};
        argv.insert(argv.end(), kBrushifyArgs.begin(), kBrushifyArgs.end());
        argv.insert(argv.end(), {"o", out});
        const auto start = Clock::now();
        const ProgramResult run = runProgram(argv);
        const double ms = msSince(start);

        fs::remove(in, ec);
        if (run.exitCode != 0 || !fs::exists(out)) {
            const std::string why = gmicFailureLine(run.err);
            result.skipped = "gmic failed on frame " + std::to_string(i) + " (exit " +
                             std::to_string(run.exitCode) + ")" + (why.empty() ? "" : ": " + why);
            result.frames.clear();
            result.msPerFrame.clear();
            fs::remove(out, ec);
            return result;
        }
        // fx_brushify adds an alpha channel (254-255 in practice); readImageRgb8 composites it over white,
        // which moves no channel by more than one level.
        cv::Mat painted = readImageRgb8(out);
        fs::remove(out, ec);
        if (painted.size() != rgbFrames[i].size()) {
            result.skipped = "gmic returned " + std::to_string(painted.cols) + "x" + std::to_string(painted.rows) +
                             " for a " + std::to_string(rgbFrames[i].cols) + "x" +
                             std::to_string(rgbFrames[i].rows) + " frame";
            result.frames.clear();
            result.msPerFrame.clear();
            return result;
        }
        result.frames.push_back(painted);
        result.msPerFrame.push_back(ms);
    }
    return result;
}

}  // namespace impasto
