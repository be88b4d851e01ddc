#include "farm/slurm.hpp"

#include <sstream>

#include "base/error.hpp"
#include "farm/farm_work.hpp"
#include "io/subprocess.hpp"

namespace impasto {
namespace {

std::string firstLine(const std::string& text) {
    std::istringstream in(text);
    std::string line;
    while (std::getline(in, line))
        if (line.find_first_not_of(" \t\r") != std::string::npos) return line;
    return "";
}

std::vector<std::string> siteOptions(const SlurmOptions& o, bool cpus) {
    std::vector<std::string> args;
    if (!o.partition.empty()) args.push_back("--partition=" + o.partition);
    if (!o.time.empty()) args.push_back("--time=" + o.time);
    if (!o.mem.empty()) args.push_back("--mem=" + o.mem);
    if (cpus && o.cpusPerTask > 0) args.push_back("--cpus-per-task=" + std::to_string(o.cpusPerTask));
    return args;
}

// sbatch --parsable prints "id" or "id;cluster".
std::string submit(std::vector<std::string> args) {
    args.insert(args.begin(), {"sbatch", "--parsable"});
    const ProgramResult r = runProgram(args);
    const std::string id = firstLine(r.out).substr(0, firstLine(r.out).find(';'));
    if (r.exitCode != 0 || id.empty() || id.find_first_not_of("0123456789") != std::string::npos) {
        const std::string why = firstLine(r.err).empty() ? firstLine(r.out) : firstLine(r.err);
        throw Error("sbatch failed (exit " + std::to_string(r.exitCode) + ")" + (why.empty() ? "" : ": " + why));
    }
    return id;
}

// The value of `key` in a `scontrol show job -o` line ("JobState=RUNNING Reason=None ...").
std::string field(const std::string& line, const std::string& key) {
    const std::string at = " " + key + "=";
    size_t start = line.find(at);
    if (start == std::string::npos && line.rfind(key + "=", 0) == 0) start = 0;
    else if (start == std::string::npos) return "";
    else ++start;
    start += key.size() + 1;
    return line.substr(start, line.find(' ', start) - start);
}

}  // namespace

void checkSlurmCommands() {
    for (const char* program : {"sbatch", "scontrol", "squeue"})
        if (findProgram(program).empty())
            throw Error(std::string(program) + " is not installed or not on PATH: --scheduler slurm needs Slurm's "
                        "commands on this machine (or use --scheduler local)");
}

std::string submitPaintArray(const FarmWork& work, const std::vector<int>& chunks, const SlurmOptions& options) {
    std::string array;
    for (int k : chunks) {
        if (!array.empty()) array += ',';
        array += std::to_string(k);
    }
    std::vector<std::string> args = siteOptions(options, true);
    args.push_back("--array=" + array);
    args.push_back(work.paintScript());
    return submit(args);
}

std::string submitJoin(const FarmWork& work, const std::string& after, const SlurmOptions& options) {
    std::vector<std::string> args = siteOptions(options, false);
    if (!after.empty()) {
        args.push_back("--dependency=afterok:" + after);
        args.push_back("--kill-on-invalid-dep=yes");
    }
    args.push_back(work.joinScript());
    return submit(args);
}

bool SlurmJobState::ended() const {
    return !known || !(state == "PENDING" || state == "RUNNING" || state == "CONFIGURING" || state == "COMPLETING" ||
                       state == "REQUEUED" || state == "REQUEUE_HOLD" || state == "REQUEUE_FED" ||
                       state == "SUSPENDED" || state == "RESIZING" || state == "STAGE_OUT" || state == "SIGNALING");
}

std::vector<SlurmJobState> slurmJobStates(const std::string& id) {
    const ProgramResult r = runProgram({"scontrol", "show", "job", "-o", id});
    std::vector<SlurmJobState> states;
    if (r.exitCode != 0) {
        // "Invalid job id specified": Slurm has forgotten it (MinJobAge after it ended), or never had it.
        states.push_back({});
        return states;
    }
    std::istringstream in(r.out);
    std::string line;
    while (std::getline(in, line)) {
        if (line.find("JobState=") == std::string::npos) continue;
        SlurmJobState s;
        s.known = true;
        s.state = field(line, "JobState");
        s.reason = field(line, "Reason");
        const std::string exit = field(line, "ExitCode");
        s.exitCode = exit.empty() ? 0 : std::atoi(exit.c_str());
        const std::string restarts = field(line, "Restarts");
        s.restarts = restarts.empty() ? 0 : std::atoi(restarts.c_str());
        s.arrayTask = field(line, "ArrayTaskId");
        states.push_back(s);
    }
    if (states.empty()) states.push_back({});
    return states;
}

std::vector<std::string> activeSlurmJobs(const std::vector<std::string>& ids) {
    std::vector<std::string> active;
    for (const std::string& id : ids)
        for (const SlurmJobState& s : slurmJobStates(id))
            if (!s.ended()) {
                active.push_back(id);
                break;
            }
    return active;
}

}  // namespace impasto
