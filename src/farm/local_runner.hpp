// The farm on this machine: the same task scripts a cluster runs, as child processes, a few at a time.
#pragma once

#include <functional>
#include <string>
#include <vector>

namespace impasto {

struct LocalTask {
    std::vector<std::string> argv;
    std::vector<std::string> env;  // "NAME=value" set for it
    std::string log;               // its stdout and stderr, appended
};

// Runs every task, at most `parallel` at once, in order; `tick` is called about twice a second while
// they run. Returns each task's exit status (128 + signal when killed). The environment a Slurm job
// would have is left out of the children, so a farm run inside a Slurm job stays local.
std::vector<int> runLocally(const std::vector<LocalTask>& tasks, int parallel, const std::function<void()>& tick);

}  // namespace impasto
