#include "farm/local_runner.hpp"

#include <chrono>
#include <memory>
#include <thread>

#include "io/subprocess.hpp"

namespace impasto {

std::vector<int> runLocally(const std::vector<LocalTask>& tasks, int parallel, const std::function<void()>& tick) {
    static const std::vector<std::string> kSlurmJob = {"SLURM_JOB_ID", "SLURM_ARRAY_JOB_ID", "SLURM_ARRAY_TASK_ID",
                                                       "SLURM_RESTART_COUNT", "SLURM_CPUS_PER_TASK"};
    std::vector<int> status(tasks.size(), -1);
    std::vector<std::pair<size_t, std::unique_ptr<ChildProcess>>> running;
    size_t next = 0;
    auto last = std::chrono::steady_clock::now();
    while (next < tasks.size() || !running.empty()) {
        while (next < tasks.size() && int(running.size()) < std::max(1, parallel)) {
            const LocalTask& t = tasks[next];
            running.emplace_back(next, std::make_unique<ChildProcess>(t.argv, t.log, t.env, kSlurmJob));
            ++next;
        }
        for (size_t i = 0; i < running.size();) {
            if (const std::optional<int> s = running[i].second->poll()) {
                status[running[i].first] = *s;
                running.erase(running.begin() + long(i));
            } else {
                ++i;
            }
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
        if (tick && std::chrono::steady_clock::now() - last > std::chrono::milliseconds(500)) {
            tick();
            last = std::chrono::steady_clock::now();
        }
    }
    return status;
}

}  // namespace impasto
