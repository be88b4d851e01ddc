// --timings FILE.json in the DESIGN.md schema: per frame and per stage milliseconds, plus medians.
#pragma once

#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace impasto {

struct FrameTiming {
    int index = 0;
    size_t strokes = 0;
    std::vector<int> strokesPerLayer;         // an extension of the DESIGN.md schema
    std::vector<uint32_t> quadsPerLayer;      // subcurve quads drawn, caps included
    std::map<std::string, double> stagesMs;
    std::map<std::string, double> passesMs;  // every GPU pass, by its debug-label name (an extension)
    double totalMs = 0;
};

struct TimingReport {
    std::string device, driver, style;
    int width = 0, height = 0;
    std::vector<FrameTiming> frames;
};

double median(std::vector<double> values);
nlohmann::json toJson(const TimingReport& report);
void writeTimingsJson(const std::string& path, const TimingReport& report);

}  // namespace impasto
