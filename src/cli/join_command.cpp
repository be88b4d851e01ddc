#include "cli/join_command.hpp"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <system_error>

#include <opencv2/imgproc.hpp>

#include "base/error.hpp"
#include "cli/progress.hpp"
#include "farm/chunk_join.hpp"
#include "io/frame_range.hpp"
#include "io/image_io.hpp"
#include "io/video_io.hpp"

namespace impasto::cli {

namespace fs = std::filesystem;

namespace {

cv::Mat chunkFrame(const ChunkFiles& chunk, int t) { return readImageRgb8(formatSequencePath(chunk.pattern, t)); }

// Each dissolve as long as its seam needs (balancedDissolveLength), from the input's frames around it,
// read in one pass, and the two chunks' frames there.
void balanceDissolves(std::vector<JoinFrame>& plan, const std::vector<ChunkFiles>& chunks, const std::string& inputPath,
                      cv::Size size) {
    const std::vector<DissolveSpan> spans = dissolveSpans(plan);
    if (spans.empty()) return;
    std::unique_ptr<FrameSource> input = FrameSource::open(inputPath);
    for (const DissolveSpan& span : spans) {
        SpanFrames frames;
        const int from = std::max(0, span.first - 1);
        skipTo(*input, from, "join");
        cv::Mat rgb;
        for (int t = from; t < span.end; ++t) {
            if (!input->read(rgb)) throw Error("'" + inputPath + "' ended before frame " + std::to_string(t));
            cv::Mat fitted = rgb;
            if (rgb.size() != size) cv::resize(rgb, fitted, size, 0, 0, cv::INTER_AREA);
            frames.input.push_back(fitted.clone());
            frames.earlier.push_back(chunkFrame(chunks[size_t(span.from)], t));
            if (t >= span.first) frames.later.push_back(chunkFrame(chunks[size_t(span.to)], t));
        }
        shortenDissolve(plan, span, balancedDissolveLength(frames));
    }
}

}  // namespace

void addJoinCommand(CLI::App& app, JoinOptions& o) {
    CLI::App* cmd = app.add_subcommand("join", "Join chunks painted with `paint --range` into one film, seamlessly");
    cmd->add_option("OUTPUT", o.output, "The film: a video (with the input's sound) or a pattern (f_%05d.png)")
        ->required();
    cmd->add_option("CHUNKS", o.chunks,
                    "The chunks, each a pattern whose files keep the film's frame numbers (as paint --range writes)")
        ->required();
    cmd->add_option("--input", o.input,
                    "The clip that was painted: every one of its frames must be in a chunk; its frame rate and "
                    "sound go to a video OUTPUT; each dissolve is as long as its seam needs (without it: the "
                    "whole overlap)");
    cmd->add_option("--frames", o.frames, "The film's frame count, when the input's own count is only an estimate");
    cmd->add_option("--seam", o.seam,
                    "dissolve: cross-dissolve over the frames two chunks share (the default); cut: the earlier "
                    "chunk to its end, then the later one")
        ->capture_default_str();
    cmd->add_flag("--progress", o.progress, "Show progress even when stderr is not a terminal");
    cmd->add_flag("--quiet,-q", o.quiet, "No progress and no summary on stderr");
    cmd->footer("\nExample:\n"
                "  impasto paint clip.mp4 'c0/f_%06d.png' --range 0:100\n"
                "  impasto paint clip.mp4 'c1/f_%06d.png' --range 100:200 --overlap 16\n"
                "  impasto join painted.mp4 'c0/f_%06d.png' 'c1/f_%06d.png' --input clip.mp4");
}

int runJoin(const JoinOptions& o) {
    Seam seam;
    if (o.seam == "dissolve") seam = Seam::Dissolve;
    else if (o.seam == "cut") seam = Seam::Cut;
    else throw UsageError("unknown --seam '" + o.seam + "': expected dissolve or cut");
    if (o.frames < 0) throw UsageError("invalid --frames " + std::to_string(o.frames) + ": must be 0 or more");
    if (!isVideoPath(o.output) && !isSequencePattern(o.output))
        throw UsageError("output '" + o.output + "' is not a video or an image pattern: a film is joined into one");
    checkVideoOutputPath(o.output);

    VideoInfo film;
    film.frameCount = -1;
    if (!o.input.empty()) {
        film = FrameSource::open(o.input)->info();
        std::error_code ec;
        if (fs::exists(o.output, ec) && fs::equivalent(o.input, o.output, ec))
            throw UsageError("output '" + o.output + "' is the input: choose another output name");
    }
    if (o.frames > 0) film.frameCount = o.frames;
    std::vector<ChunkFiles> chunks;
    for (const std::string& c : o.chunks) chunks.push_back(findChunkFiles(c));
    // Every frame is accounted for before the first is written.
    std::vector<JoinFrame> plan = planJoin(chunks, film.frameCount, seam);
    const cv::Mat firstFrame = readImageRgb8(formatSequencePath(chunks[size_t(plan[0].from)].pattern, 0));
    if (!o.input.empty()) balanceDissolves(plan, chunks, o.input, firstFrame.size());

    VideoInfo outInfo = film;
    outInfo.width = firstFrame.cols;
    outInfo.height = firstFrame.rows;
    const std::string audioFrom = !o.input.empty() && isVideoPath(o.input) ? o.input : "";
    std::unique_ptr<FrameSink> sink = FrameSink::create(o.output, outInfo, audioFrom);
    Progress progress(!o.quiet && (o.progress || ::isatty(STDERR_FILENO)), int(plan.size()));
    for (size_t t = 0; t < plan.size(); ++t) {
        const JoinFrame& f = plan[t];
        const cv::Mat a = chunkFrame(chunks[size_t(f.from)], int(t));
        const cv::Mat b = f.to >= 0 ? chunkFrame(chunks[size_t(f.to)], int(t)) : cv::Mat();
        sink->write(joinedFrame(f, a, b));
        progress.frame(int(t) + 1);
    }
    progress.done();
    sink->finish();
    if (!o.quiet && !sink->warning().empty()) std::fprintf(stderr, "impasto: warning: %s\n", sink->warning().c_str());
    std::string dissolves;
    for (const DissolveSpan& span : dissolveSpans(plan))
        dissolves += (dissolves.empty() ? "" : ", ") + std::to_string(span.end - span.first);
    if (!o.quiet)
        std::fprintf(stderr, "impasto: joined %zu chunks -> '%s': %zu frames at %dx%d, %.3g fps; dissolves of %s frames\n",
                     chunks.size(), o.output.c_str(), plan.size(), outInfo.width, outInfo.height, outInfo.fps,
                     dissolves.empty() ? "no" : dissolves.c_str());
    return 0;
}

}  // namespace impasto::cli
