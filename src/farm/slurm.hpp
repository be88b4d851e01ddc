// The farm on Slurm, through its commands (sbatch, scontrol, squeue) as a user runs them: the chunks as
// one job array, the join as a job that starts when every task has ended well.
#pragma once

#include <string>
#include <vector>

namespace impasto {

class FarmWork;

// What a site tunes per job: sbatch's --partition, --time, --mem and --cpus-per-task (empty or 0: the
// cluster's defaults).
struct SlurmOptions {
    std::string partition, time, mem;
    int cpusPerTask = 0;
};

// Error "sbatch is not installed or not on PATH ..." when Slurm's commands are missing.
void checkSlurmCommands();

// Submits paint.sbatch as an array of the given chunk indices; returns its job id. Error with sbatch's
// own first line when it refuses.
std::string submitPaintArray(const FarmWork& work, const std::vector<int>& chunks, const SlurmOptions& options);

// Submits join.sbatch to start once job `after` (empty: none) has ended well, and to be cancelled when it
// cannot (a task failed); returns its job id.
std::string submitJoin(const FarmWork& work, const std::string& after, const SlurmOptions& options);

struct SlurmJobState {
    bool known = false;   // false once Slurm has forgotten the job (or never had it)
    std::string state;    // PENDING, RUNNING, COMPLETED, FAILED, CANCELLED, TIMEOUT ...
    std::string reason;   // why it waits or ended, e.g. DependencyNeverSatisfied
    int exitCode = 0;     // the job's, once it has ended
    int restarts = 0;     // times it was requeued
    std::string arrayTask;  // an array task's index ("3"), or the pending ones' ("0-3"); "" otherwise

    bool ended() const;
};

// `scontrol show job` of one job (an array task as "123_4"); several lines for a whole array.
std::vector<SlurmJobState> slurmJobStates(const std::string& id);

// Ids among `ids` Slurm still has queued or running.
std::vector<std::string> activeSlurmJobs(const std::vector<std::string>& ids);

}  // namespace impasto
