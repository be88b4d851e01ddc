#include "farm/farm_work.hpp"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <system_error>

#include <nlohmann/json.hpp>

#include "base/error.hpp"
#include "io/atomic_file.hpp"
#include "io/video_info.hpp"

namespace impasto {
namespace fs = std::filesystem;

namespace {

std::string chunkName(int k) {
    char name[32];
    std::snprintf(name, sizeof name, "chunk_%03d", k);
    return name;
}

nlohmann::json toJson(const FarmPlan& p) {
    nlohmann::json chunks = nlohmann::json::array();
    for (const Chunk& c : p.chunks) chunks.push_back({{"begin", c.begin}, {"end", c.end}, {"first", c.first}});
    return {{"input", p.input}, {"output", p.output}, {"chunks_asked", p.chunksAsked}, {"overlap", p.overlap},
            {"look", p.look},   {"frames", p.frames}, {"fps", p.fps},                 {"cuts", p.cuts},
            {"chunks", chunks}};
}

FarmPlan fromJson(const nlohmann::json& j) {
    FarmPlan p;
    p.input = j.at("input").get<std::string>();
    p.output = j.at("output").get<std::string>();
    p.chunksAsked = j.at("chunks_asked").get<int>();
    p.overlap = j.at("overlap").get<int>();
    p.look = j.at("look").get<std::vector<std::string>>();
    p.frames = j.at("frames").get<int>();
    p.fps = j.at("fps").get<double>();
    p.cuts = j.at("cuts").get<std::vector<int>>();
    for (const auto& c : j.at("chunks")) p.chunks.push_back({c.at("begin").get<int>(), c.at("end").get<int>(),
                                                             c.at("first").get<int>()});
    return p;
}

std::string arrayOf(const std::vector<std::string>& items) {
    std::string s = "(";
    for (size_t i = 0; i < items.size(); ++i) s += (i ? " " : "") + items[i];
    return s + ")";
}

std::string joined(const std::vector<std::string>& words) {
    std::string s;
    for (const std::string& w : words) {
        s += ' ';
        s += shellQuote(w);
    }
    return s;
}

// Files of `pattern` (a chunk's) present from `first` to `end` - 1, and the first one missing.
int framesPresent(const std::string& pattern, int first, int end, int& missing) {
    int present = 0;
    missing = -1;
    for (int t = first; t < end; ++t) {
        std::error_code ec;
        if (fs::is_regular_file(formatSequencePath(pattern, t), ec)) ++present;
        else if (missing < 0) missing = t;
    }
    return present;
}

}  // namespace

std::string shellQuote(const std::string& text) {
    std::string q = "'";
    for (char c : text) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return q + "'";
}

bool FarmPlan::sameRequest(const FarmPlan& o) const {
    return input == o.input && output == o.output && chunksAsked == o.chunksAsked && overlap == o.overlap &&
           look == o.look;
}

FarmWork::FarmWork(std::string folder) : folder_(fs::absolute(folder).lexically_normal().string()) {}

std::string FarmWork::planPath() const { return (fs::path(folder_) / "plan.json").string(); }
std::string FarmWork::paintScript() const { return (fs::path(folder_) / "paint.sbatch").string(); }
std::string FarmWork::joinScript() const { return (fs::path(folder_) / "join.sbatch").string(); }
std::string FarmWork::logFolder() const { return (fs::path(folder_) / "logs").string(); }
std::string FarmWork::chunkFolder(int k) const { return (fs::path(folder_) / chunkName(k)).string(); }
std::string FarmWork::chunkPattern(int k) const { return (fs::path(chunkFolder(k)) / "f_%06d.png").string(); }

bool FarmWork::readPlan(FarmPlan& plan) const {
    std::error_code ec;
    if (!fs::exists(planPath(), ec)) return false;
    std::ifstream in(planPath());
    try {
        plan = fromJson(nlohmann::json::parse(in));
    } catch (const std::exception& e) {
        throw Error("cannot read the farm's plan '" + planPath() + "': " + e.what());
    }
    return true;
}

void FarmWork::write(const FarmPlan& plan, const std::string& impasto) const {
    std::error_code ec;
    fs::create_directories(logFolder(), ec);
    if (ec) throw Error("cannot create the farm's work folder '" + folder_ + "': " + ec.message());
    writeTextAtomic(planPath(), toJson(plan).dump(2) + "\n");

    std::vector<std::string> ranges, overlaps, chunks;
    for (size_t k = 0; k < plan.chunks.size(); ++k) {
        const Chunk& c = plan.chunks[k];
        ranges.push_back(std::to_string(c.begin) + ":" + std::to_string(c.end));
        overlaps.push_back(std::to_string(c.overlap()));
        chunks.push_back(chunkPattern(int(k)));
    }
    const std::string work = shellQuote(folder_), logs = logFolder();
    std::ostringstream paint;
    paint << "#!/bin/bash\n"
             "# One chunk of the impasto farm plan in plan.json, picked by the array task's index: painted into\n"
             "# a hidden folder and renamed into place when whole. sbatch --array runs it on a cluster, and\n"
             "# `impasto farm --scheduler local` runs it the same way on this machine.\n"
             "#SBATCH --job-name=impasto-paint\n"
             "#SBATCH --output=" << logs << "/paint_%A_%a.log\n"
             "#SBATCH --open-mode=append\n"
             "#SBATCH --requeue\n"
             "set -u\n"
             "task=${SLURM_ARRAY_TASK_ID:?set by sbatch --array or impasto farm --scheduler local}\n"
             "ranges=" << arrayOf(ranges) << "\n"
             "overlaps=" << arrayOf(overlaps) << "\n"
             "work=" << work << "\n"
             "name=$(printf 'chunk_%03d' \"$task\")\n"
             "if [ -d \"$work/$name\" ]; then echo \"impasto farm: $name is painted already\"; exit 0; fi\n"
             "# Left by a run of this chunk that died: only one task paints a chunk at a time.\n"
             "rm -rf \"$work/.$name\".partial-*\n"
             "partial=\"$work/.$name.partial-${SLURM_JOB_ID:-local}-$$\"\n"
             "mkdir -p \"$partial\" || exit 1\n"
             "if [ -n \"${SLURM_CPUS_PER_TASK:-}\" ]; then export IMPASTO_CPU_THREADS=$SLURM_CPUS_PER_TASK; fi\n"
             "echo \"impasto farm: painting $name: frames ${ranges[$task]}, overlap ${overlaps[$task]}, on $(hostname)\"\n"
          << shellQuote(impasto) << " paint " << shellQuote(plan.input)
          << " \"$partial/f_%06d.png\" --range \"${ranges[$task]}\" --overlap \"${overlaps[$task]}\""
          << joined(plan.look) << "\n"
             "status=$?\n"
             "if [ \"$status\" -ne 0 ]; then\n"
             "  rm -rf \"$partial\"\n"
             "  # Killed by a signal (the OOM killer, a preemption, a node in trouble): Slurm paints it again,\n"
             "  # twice at most; a chunk that fails by itself fails the same way again, so it is not retried.\n"
             "  if [ \"$status\" -ge 128 ] && [ -n \"${SLURM_ARRAY_JOB_ID:-}\" ] && [ \"${SLURM_RESTART_COUNT:-0}\" -lt 2 ]; then\n"
             "    echo \"impasto farm: $name died (exit $status); requeued\"\n"
             "    scontrol requeue \"${SLURM_ARRAY_JOB_ID}_${task}\" && exit 0\n"
             "  fi\n"
             "  echo \"impasto farm: $name failed (exit $status)\"\n"
             "  exit \"$status\"\n"
             "fi\n"
             "mv -T \"$partial\" \"$work/$name\" || exit 1\n"
             "echo \"impasto farm: $name painted in $SECONDS s\"\n";
    std::ostringstream join;
    join << "#!/bin/bash\n"
            "# Joins the chunks of the impasto farm plan in plan.json into the film, once every chunk is painted.\n"
            "#SBATCH --job-name=impasto-join\n"
            "#SBATCH --output=" << logs << "/join_%j.log\n"
            "#SBATCH --open-mode=append\n"
            "exec " << shellQuote(impasto) << " join " << shellQuote(plan.output) << joined(chunks)
         << " --input " << shellQuote(plan.input) << " --frames " << plan.frames << "\n";
    writeTextAtomic(paintScript(), paint.str());
    writeTextAtomic(joinScript(), join.str());
    for (const std::string& script : {paintScript(), joinScript()})
        fs::permissions(script, fs::perms::owner_exec | fs::perms::group_exec | fs::perms::others_exec,
                        fs::perm_options::add, ec);
}

std::vector<bool> FarmWork::paintedChunks(const FarmPlan& plan, std::vector<std::string>& notes) const {
    std::vector<bool> painted;
    for (size_t k = 0; k < plan.chunks.size(); ++k) {
        std::error_code ec;
        const Chunk& c = plan.chunks[k];
        const bool there = fs::is_directory(chunkFolder(int(k)), ec);
        int missing = -1;
        if (there && framesPresent(chunkPattern(int(k)), c.first, c.end, missing) < c.end - c.first) {
            notes.push_back(chunkName(int(k)) + " lacks frame " + std::to_string(missing) + ": painting it again");
            fs::remove_all(chunkFolder(int(k)), ec);
            painted.push_back(false);
            continue;
        }
        painted.push_back(there);
    }
    return painted;
}

int FarmWork::framesOnDisk(const FarmPlan& plan) const {
    int frames = 0;
    std::error_code ec;
    for (size_t k = 0; k < plan.chunks.size(); ++k)
        if (fs::is_directory(chunkFolder(int(k)), ec)) frames += plan.chunks[k].end - plan.chunks[k].first;
    for (const auto& entry : fs::directory_iterator(folder_, ec)) {
        if (entry.path().filename().string().rfind(".chunk_", 0) != 0) continue;
        std::error_code e;
        for (const auto& file : fs::directory_iterator(entry.path(), e))
            frames += file.path().extension() == ".png" && file.path().filename().string()[0] != '.';
    }
    return frames;
}

}  // namespace impasto
