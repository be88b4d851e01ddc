#include "cli/farm_command.hpp"

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>
#include <system_error>
#include <thread>

#include "base/error.hpp"
#include "cli/progress.hpp"
#include "farm/chunk_plan.hpp"
#include "farm/farm_work.hpp"
#include "farm/local_runner.hpp"
#include "io/atomic_file.hpp"
#include "io/frame_source.hpp"
#include "io/video_info.hpp"

namespace impasto::cli {
namespace {

namespace fs = std::filesystem;

// film.mp4 -> film.mp4.farm beside it; a pattern's conversion would make the chunks' own patterns
// ambiguous, so f_%05d.png -> f__05d.png.farm.
std::string defaultWorkFolder(const std::string& output) {
    const fs::path p(output);
    std::string name = p.filename().string();
    for (char& c : name)
        if (c == '%') c = '_';
    return (p.parent_path() / (name + ".farm")).string();
}

std::string thisProgram() {
    std::error_code ec;
    const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
    if (ec) throw Error("cannot find the impasto program itself (/proc/self/exe): " + ec.message());
    return exe.string();
}

std::string chunkList(const std::vector<int>& chunks) {
    std::string s;
    for (int k : chunks) s += (s.empty() ? "" : ",") + std::to_string(k);
    return s;
}

// One line, rewritten in place: frames painted of all the chunks' frames.
class FarmProgress {
public:
    FarmProgress(bool enabled, const FarmWork& work, const FarmPlan& plan)
        : enabled_(enabled), work_(work), plan_(plan), start_(std::chrono::steady_clock::now()) {
        for (const Chunk& c : plan.chunks) total_ += c.end - c.first;
    }
    ~FarmProgress() { done(); }

    void tick(const std::string& what) {
        if (!enabled_) return;
        const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
        std::fprintf(stderr, "\rimpasto farm: %s, %d/%d frames painted, %.0f s   ", what.c_str(), work_.framesOnDisk(plan_),
                     total_, s);
        std::fflush(stderr);
        printed_ = true;
    }
    void done() {
        if (printed_) std::fprintf(stderr, "\n");
        printed_ = false;
    }
    // A line of its own, between progress lines.
    void say(const std::string& line) {
        done();
        std::fprintf(stderr, "impasto farm: %s\n", line.c_str());
    }

private:
    bool enabled_, printed_ = false;
    const FarmWork& work_;
    const FarmPlan& plan_;
    int total_ = 0;
    std::chrono::steady_clock::time_point start_;
};

// The plan of an earlier run of the same command, or a new one: the film read once for its cuts and
// its frame count.
FarmPlan planFor(const FarmOptions& o, const FarmWork& work, const FarmPlan& request, bool quiet, bool showProgress) {
    FarmPlan earlier;
    if (work.readPlan(earlier)) {
        if (earlier.sameRequest(request)) return earlier;
        throw UsageError("the work folder '" + work.folder() + "' holds the plan of another farm run (other input, " +
                         "output, --chunks, --overlap or look): remove it, or choose another with --work");
    }
    FarmPlan plan = request;
    std::unique_ptr<FrameSource> source = FrameSource::open(o.look.input);
    plan.fps = source->info().fps;
    const int stated = source->info().frameCount;
    const PaintParams params = resolveParams(o.look);
    Progress progress(showProgress, stated);
    if (!quiet) std::fprintf(stderr, "impasto farm: reading '%s' for its scene cuts\n", o.look.input.c_str());
    plan.cuts = findSceneCuts(*source, params.coherence.cutThreshold, plan.frames,
                              [&](int frames) { progress.frame(frames); });
    progress.done();
    if (source->endedEarly() || !source->damage().empty())
        throw Error("'" + o.look.input + "' is damaged (truncated or corrupt" +
                    (source->damage().empty() ? "" : "; FFmpeg: " + source->damage()) + "): repair it before farming it");
    // Without coherence every frame is painted from scratch: a chunk needs no frames to settle.
    const int overlap = params.coherence.enabled ? o.overlap : 0;
    plan.chunks = planChunks(plan.frames, o.chunks, overlap, plan.cuts);
    return plan;
}

std::string planSummary(const FarmPlan& plan) {
    std::ostringstream s;
    s << plan.frames << " frames in " << plan.chunks.size() << (plan.chunks.size() == 1 ? " chunk" : " chunks") << ":";
    for (size_t k = 0; k < plan.chunks.size(); ++k) {
        const Chunk& c = plan.chunks[k];
        s << (k ? ", " : " ") << c.begin << "-" << c.end - 1;
        if (c.overlap() > 0) s << " (from " << c.first << ")";
    }
    if (!plan.cuts.empty()) {
        s << "; scene cuts at";
        for (size_t i = 0; i < plan.cuts.size() && i < 8; ++i) s << " " << plan.cuts[i];
        if (plan.cuts.size() > 8) s << " ...";
    }
    return s.str();
}

// The failed or missing chunks, each with the log that says why: one line.
std::string failedChunks(const FarmWork& work, const FarmPlan& plan, const std::string& logPattern) {
    std::vector<std::string> notes;
    const std::vector<bool> painted = work.paintedChunks(plan, notes);
    std::string s;
    for (size_t k = 0; k < painted.size(); ++k) {
        if (painted[k]) continue;
        std::string log = logPattern;
        const size_t at = log.find("{k}");
        if (at != std::string::npos) log.replace(at, 3, std::to_string(k));
        s += (s.empty() ? "" : "; ") + std::string("chunk ") + std::to_string(k) + " (see " + log + ")";
    }
    return s;
}

const char* kRerun = "run the same farm command again to paint only the chunks that are missing";

int runLocal(const FarmOptions& o, const FarmWork& work, const FarmPlan& plan, const std::vector<int>& toPaint,
             FarmProgress& progress) {
    std::vector<LocalTask> tasks;
    const std::string logs = work.logFolder();
    for (int k : toPaint)
        tasks.push_back({{"bash", work.paintScript()}, {"SLURM_ARRAY_TASK_ID=" + std::to_string(k)},
                         logs + "/paint_local_" + std::to_string(k) + ".log"});
    const int parallel = o.jobs > 0 ? o.jobs : int(tasks.size());
    const std::vector<int> status = runLocally(tasks, parallel, [&] { progress.tick("painting"); });
    progress.done();
    bool failed = false;
    for (int s : status) failed = failed || s != 0;
    if (failed)
        throw Error("chunks failed: " + failedChunks(work, plan, logs + "/paint_local_{k}.log") + "; " + kRerun);
    const std::string joinLog = logs + "/join_local.log";
    const std::vector<int> joined = runLocally({{{"bash", work.joinScript()}, {}, joinLog}}, 1,
                                               [&] { progress.tick("joining"); });
    progress.done();
    if (joined[0] != 0)
        throw Error("the join failed (exit " + std::to_string(joined[0]) + "): see " + joinLog, joined[0]);
    return 0;
}

int runSlurm(const FarmOptions& o, const FarmWork& work, const FarmPlan& plan, const std::vector<int>& toPaint,
             FarmProgress& progress) {
    const std::string jobsFile = work.folder() + "/slurm_jobs.txt";
    std::vector<std::string> earlier;
    {
        std::ifstream in(jobsFile);
        for (std::string id; in >> id;) earlier.push_back(id);
    }
    if (const std::vector<std::string> active = activeSlurmJobs(earlier); !active.empty())
        throw Error("this farm's Slurm job " + active.front() + (active.size() > 1 ? " (and more)" : "") +
                    " is still queued or running: wait for it (or scancel it) before running the farm again");
    const std::string paintJob = toPaint.empty() ? "" : submitPaintArray(work, toPaint, o.slurm);
    const std::string joinJob = submitJoin(work, paintJob, o.slurm);
    writeTextAtomic(jobsFile, (paintJob.empty() ? "" : paintJob + "\n") + joinJob + "\n");
    if (!paintJob.empty()) std::printf("paint job: %s (array of chunks %s)\n", paintJob.c_str(), chunkList(toPaint).c_str());
    std::printf("join job: %s\n", joinJob.c_str());
    std::fflush(stdout);
    if (!o.wait) return 0;

    std::map<std::string, int> restarts;  // per array task, to say when one is painted again
    SlurmJobState join;
    for (;;) {
        join = slurmJobStates(joinJob).front();
        if (join.ended()) break;
        if (!paintJob.empty()) {
            for (const SlurmJobState& task : slurmJobStates(paintJob)) {
                if (task.restarts > restarts[task.arrayTask])
                    progress.say("chunk " + task.arrayTask + " (job " + paintJob + "_" + task.arrayTask +
                                 ") died and was requeued (restart " + std::to_string(task.restarts) + ")");
                restarts[task.arrayTask] = task.restarts;
            }
        }
        progress.tick(join.state == "RUNNING" ? "joining" : "painting");
        std::this_thread::sleep_for(std::chrono::seconds(2));
    }
    progress.done();
    if (join.known && join.state == "COMPLETED" && join.exitCode == 0) return 0;
    const std::string failed = failedChunks(work, plan, work.logFolder() + "/paint_" + paintJob + "_{k}.log");
    if (!failed.empty()) throw Error("chunks failed: " + failed + "; " + kRerun);
    if (!join.known) throw Error("Slurm no longer knows the join job " + joinJob + ": see " + work.logFolder());
    throw Error("the join (job " + joinJob + ") ended " + join.state + " (exit " + std::to_string(join.exitCode) +
                    "): see " + work.logFolder() + "/join_" + joinJob + ".log",
                join.exitCode > 0 ? join.exitCode : 1);
}

}  // namespace

void addFarmCommand(CLI::App& app, FarmOptions& o) {
    CLI::App* cmd = app.add_subcommand(
        "farm", "Paint a film in chunks in parallel, on a Slurm cluster or this machine, and join them seamlessly");
    cmd->add_option("INPUT", o.look.input, "The film: a video, a pattern or a folder of images")->required();
    cmd->add_option("OUTPUT", o.look.output, "The painted film: a video (with the input's sound) or a pattern")
        ->required();
    cmd->add_option("--chunks", o.chunks, "How many chunks to paint in parallel")->required();
    cmd->add_option("--overlap", o.overlap,
                    "Frames a chunk that does not start at a scene cut paints before its range, dissolved into "
                    "at the join")
        ->capture_default_str();
    cmd->add_option("--scheduler", o.scheduler, "slurm (sbatch) or local (processes on this machine)")->required();
    cmd->add_option("--partition", o.slurm.partition, "Slurm: the partition of every job");
    cmd->add_option("--time", o.slurm.time, "Slurm: each job's time limit (sbatch --time, e.g. 2:00:00)");
    cmd->add_option("--mem", o.slurm.mem, "Slurm: each job's memory (sbatch --mem, e.g. 8G)");
    cmd->add_option("--cpus-per-task", o.slurm.cpusPerTask, "Slurm: cores of each chunk (its CPU threads too)");
    cmd->add_flag("--wait", o.wait, "Slurm: wait for the join and exit with its status (local always waits)");
    cmd->add_option("--jobs", o.jobs, "local: chunks painted at once (default: all)");
    cmd->add_option("--work", o.work, "The work folder, on storage every node sees (default: OUTPUT.farm beside it)");
    addLookOptions(*cmd, o.look);
    cmd->add_flag("--progress", o.look.progress, "Show progress even when stderr is not a terminal");
    cmd->add_flag("--quiet,-q", o.look.quiet, "No progress and no summary on stderr");
    cmd->footer("\nExamples:\n"
                "  impasto farm film.mp4 painted.mp4 --chunks 64 --scheduler slurm --partition render --wait\n"
                "  impasto farm clip.mp4 painted.mp4 --chunks 2 --scheduler local\n"
                "The same command again paints only the chunks that are missing or failed.");
}

int runFarm(const FarmOptions& o) {
    // Everything that can be checked is checked before the film is read or a job is submitted.
    if (o.scheduler != "slurm" && o.scheduler != "local")
        throw UsageError("unknown --scheduler '" + o.scheduler + "': expected slurm or local");
    if (o.chunks < 1) throw UsageError("invalid --chunks " + std::to_string(o.chunks) + ": must be at least 1");
    if (o.overlap < 0) throw UsageError("invalid --overlap " + std::to_string(o.overlap) + ": must be 0 or more");
    if (o.jobs < 0) throw UsageError("invalid --jobs " + std::to_string(o.jobs) + ": must be 0 or more");
    if (o.slurm.cpusPerTask < 0) throw UsageError("invalid --cpus-per-task: must be 1 or more");
    resolveParams(o.look);
    if (!isVideoPath(o.look.output) && !isSequencePattern(o.look.output))
        throw UsageError("output '" + o.look.output + "' is not a video or an image pattern: the farm paints films");
    checkVideoOutputPath(o.look.output);
    std::error_code ec;
    if (!fs::exists(o.look.input, ec) && !isSequencePattern(o.look.input))
        throw Error("cannot read '" + o.look.input + "': no such file");
    if (fs::exists(o.look.output, ec) && fs::equivalent(o.look.input, o.look.output, ec))
        throw UsageError("output '" + o.look.output + "' is the input: choose another output name");
    if (o.scheduler == "slurm") checkSlurmCommands();

    const bool quiet = o.look.quiet, showProgress = !quiet && (o.look.progress || ::isatty(STDERR_FILENO));
    const FarmWork work(o.work.empty() ? defaultWorkFolder(o.look.output) : o.work);
    FarmPlan request;
    request.input = fs::absolute(o.look.input).lexically_normal().string();
    request.output = fs::absolute(o.look.output).lexically_normal().string();
    request.chunksAsked = o.chunks;
    request.overlap = o.overlap;
    request.look = lookArguments(o.look);
    const FarmPlan plan = planFor(o, work, request, quiet, showProgress);
    work.write(plan, thisProgram());

    std::vector<std::string> notes;
    const std::vector<bool> painted = work.paintedChunks(plan, notes);
    std::vector<int> toPaint;
    for (size_t k = 0; k < painted.size(); ++k)
        if (!painted[k]) toPaint.push_back(int(k));
    FarmProgress progress(showProgress, work, plan);
    if (!quiet) {
        progress.say(planSummary(plan));
        for (const std::string& n : notes) progress.say(n);
        if (toPaint.size() < plan.chunks.size())
            progress.say(std::to_string(plan.chunks.size() - toPaint.size()) + " of the chunks are painted already");
    }
    const int status = o.scheduler == "local" ? runLocal(o, work, plan, toPaint, progress)
                                              : runSlurm(o, work, plan, toPaint, progress);
    if (!quiet && (o.scheduler == "local" || o.wait))
        progress.say("painted '" + o.look.input + "' -> '" + o.look.output + "': " + std::to_string(plan.frames) +
                     " frames in " + std::to_string(plan.chunks.size()) + " chunks; work folder " + work.folder());
    return status;
}

}  // namespace impasto::cli
