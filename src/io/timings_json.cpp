#include "io/timings_json.hpp"

#include <algorithm>

#include "io/atomic_file.hpp"

namespace impasto {

double median(std::vector<double> v) {
    if (v.empty()) return 0;
    std::sort(v.begin(), v.end());
    size_t n = v.size();
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

nlohmann::json toJson(const TimingReport& r) {
    nlohmann::json frames = nlohmann::json::array();
    std::map<std::string, std::vector<double>> perStage;
    std::vector<double> totals;
    for (const FrameTiming& f : r.frames) {
        size_t quads = 0;
        for (uint32_t q : f.quadsPerLayer) quads += q;
        frames.push_back({{"index", f.index},
                          {"strokes", f.strokes},
                          {"strokes_per_layer", f.strokesPerLayer},
                          {"quads", quads},
                          {"quads_per_layer", f.quadsPerLayer},
                          {"stages_ms", f.stagesMs},
                          {"gpu_passes_ms", f.passesMs},
                          {"total_ms", f.totalMs}});
        for (auto& [stage, ms] : f.stagesMs) perStage[stage].push_back(ms);
        totals.push_back(f.totalMs);
    }
    nlohmann::json medians = nlohmann::json::object();
    for (auto& [stage, values] : perStage) medians[stage] = median(values);
    medians["total"] = median(totals);
    return {{"device", r.device},
            {"driver", r.driver},
            {"width", r.width},
            {"height", r.height},
            {"style", r.style},
            {"frames", frames},
            {"summary", {{"median_ms", medians}}}};
}

void writeTimingsJson(const std::string& path, const TimingReport& report) {
    writeTextAtomic(path, toJson(report).dump(2) + "\n");
}

}  // namespace impasto
