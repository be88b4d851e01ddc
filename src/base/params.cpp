#include "base/params.hpp"

#include "base/error.hpp"

namespace impasto {

std::vector<LayerParams> defaultCurlyLayers() {
    // Coarse layers take a smaller cut-off angle and a larger colour threshold (Chen 2011 §3.3).
    return {
        {.name = "coarse", .cellPx = 14.f, .widthPx = 22.f, .stepPx = 8.f, .minSteps = 2, .maxSteps = 14,
         .colourThreshold = 38.f, .cutoffDeg = 28.f, .fieldLevel = 2, .blurSigma = 5.f,
         .minDetail = DetailClass::Textureless},
        {.name = "middle", .cellPx = 12.f, .widthPx = 11.f, .stepPx = 4.f, .minSteps = 2, .maxSteps = 14,
         .colourThreshold = 26.f, .cutoffDeg = 40.f, .fieldLevel = 1, .blurSigma = 2.5f,
         .minDetail = DetailClass::Middle},
        {.name = "fine", .cellPx = 6.f, .widthPx = 6.f, .stepPx = 3.f, .minSteps = 2, .maxSteps = 12,
         .colourThreshold = 18.f, .cutoffDeg = 55.f, .fieldLevel = 0, .blurSigma = 1.2f,
         .minDetail = DetailClass::High},
    };
}

PaintParams defaultParams() { return {}; }

std::vector<uint32_t> brushChoice(const std::string& names, const CurlyParams& curly, const char* where) {
    std::vector<uint32_t> out;
    const auto procedural = [&] {
        for (int i = 0; i < curly.brushCount; ++i) out.push_back(uint32_t(i));
    };
    const auto user = [&](size_t j) { out.push_back(uint32_t(curly.brushCount) + uint32_t(j)); };
    if (names.empty()) {
        if (curly.userBrushes.empty()) procedural();
        for (size_t j = 0; j < curly.userBrushes.size(); ++j) user(j);
        return out;
    }
    size_t start = 0;
    while (start <= names.size()) {
        size_t end = names.find(',', start);
        if (end == std::string::npos) end = names.size();
        std::string name = names.substr(start, end - start);
        while (!name.empty() && name.front() == ' ') name.erase(name.begin());
        while (!name.empty() && name.back() == ' ') name.pop_back();
        bool found = false;
        if (name == "procedural") {
            procedural();
            found = true;
        }
        for (size_t j = 0; j < curly.userBrushes.size() && !found; ++j)
            if (curly.userBrushes[j].name == name) {
                user(j);
                found = true;
            }
        if (!found) {
            std::string known = "procedural";
            for (const UserBrush& b : curly.userBrushes) known += ", " + b.name;
            throw Error(std::string(where) + " names the brush '" + name + "', which is not among the brushes (" +
                        known + ")");
        }
        start = end + 1;
    }
    return out;
}

}  // namespace impasto
