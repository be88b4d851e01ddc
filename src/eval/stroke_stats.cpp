#include "eval/stroke_stats.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <unordered_set>

#include "base/error.hpp"
#include "io/image_sequence.hpp"

namespace impasto {
namespace {

uint64_t keyOf(const StrokeAnchor& a) { return (uint64_t(uint32_t(a.layer)) << 32) | a.id; }

std::string trimmed(const std::string& s) {
    const size_t start = s.find_first_not_of(" \t\r");
    if (start == std::string::npos) return "";
    return s.substr(start, s.find_last_not_of(" \t\r") - start + 1);
}

std::vector<std::string> splitFields(const std::string& line) {
    std::vector<std::string> fields;
    size_t start = 0;
    while (true) {
        const size_t comma = line.find(',', start);
        fields.push_back(trimmed(line.substr(start, comma == std::string::npos ? std::string::npos : comma - start)));
        if (comma == std::string::npos) return fields;
        start = comma + 1;
    }
}

// strtoll/strtod accept leading junk-free numbers only when the whole field is consumed.
bool parseInteger(const std::string& s, long long lo, long long hi, long long& out) {
    if (s.empty()) return false;
    errno = 0;
    char* end = nullptr;
    out = std::strtoll(s.c_str(), &end, 10);
    return errno == 0 && *end == '\0' && out >= lo && out <= hi;
}

bool parseReal(const std::string& s, double& out) {
    if (s.empty()) return false;
    errno = 0;
    char* end = nullptr;
    out = std::strtod(s.c_str(), &end);
    return errno == 0 && *end == '\0' && std::isfinite(out);
}

}  // namespace

std::vector<StrokeAnchor> readStrokeDump(const std::string& csvPath) {
    std::ifstream in(csvPath, std::ios::binary);
    if (!in) throw Error("cannot read '" + csvPath + "': no such file");
    auto failure = [&](int line, const std::string& why) {
        return Error("cannot read '" + csvPath + "': line " + std::to_string(line) + ": " + why);
    };
    std::string line;
    if (!std::getline(in, line)) throw failure(1, "the file is empty (expected the header id,layer,x,y)");
    if (trimmed(line) != "id,layer,x,y") throw failure(1, "expected the header id,layer,x,y, found '" + trimmed(line) + "'");

    std::vector<StrokeAnchor> anchors;
    std::unordered_set<uint64_t> seen;
    for (int number = 2; std::getline(in, line); ++number) {
        if (trimmed(line).empty()) continue;
        const auto fields = splitFields(line);
        if (fields.size() != 4)
            throw failure(number, "expected 4 fields (id,layer,x,y), found " + std::to_string(fields.size()));
        StrokeAnchor a;
        long long id = 0, layer = 0;
        if (!parseInteger(fields[0], 0, UINT32_MAX, id)) throw failure(number, "id '" + fields[0] + "' is not a stroke id");
        if (!parseInteger(fields[1], 0, 1 << 20, layer)) throw failure(number, "layer '" + fields[1] + "' is not a layer index");
        if (!parseReal(fields[2], a.x)) throw failure(number, "x '" + fields[2] + "' is not a number");
        if (!parseReal(fields[3], a.y)) throw failure(number, "y '" + fields[3] + "' is not a number");
        a.id = uint32_t(id);
        a.layer = int(layer);
        if (!seen.insert(keyOf(a)).second)
            throw failure(number, "stroke " + fields[0] + " of layer " + fields[1] + " appears twice");
        anchors.push_back(a);
    }
    return anchors;
}

namespace {

bool parseChange(const std::string& s, StrokeChange& out) {
    for (StrokeChange c : {StrokeChange::Born, StrokeChange::GapFill, StrokeChange::Kept, StrokeChange::Extended,
                           StrokeChange::Shortened, StrokeChange::Reshaped, StrokeChange::Retiring})
        if (s == toString(c)) {
            out = c;
            return true;
        }
    return false;
}

}  // namespace

std::vector<StrokeShape> readStrokeShapes(const std::string& csvPath) {
    static const char* kHeader = "id,layer,change,opacity,width,r,g,b,points";
    std::ifstream in(csvPath, std::ios::binary);
    if (!in) throw Error("cannot read '" + csvPath + "': no such file");
    auto failure = [&](int line, const std::string& why) {
        return Error("cannot read '" + csvPath + "': line " + std::to_string(line) + ": " + why);
    };
    std::string line;
    if (!std::getline(in, line) || trimmed(line) != kHeader)
        throw failure(1, std::string("expected the header ") + kHeader);
    std::vector<StrokeShape> shapes;
    for (int number = 2; std::getline(in, line); ++number) {
        if (trimmed(line).empty()) continue;
        const auto f = splitFields(line);
        if (f.size() != 9) throw failure(number, "expected 9 fields, found " + std::to_string(f.size()));
        StrokeShape s;
        long long id = 0, layer = 0;
        double v[5];
        if (!parseInteger(f[0], 0, UINT32_MAX, id)) throw failure(number, "id '" + f[0] + "' is not a stroke id");
        if (!parseInteger(f[1], 0, 1 << 20, layer)) throw failure(number, "layer '" + f[1] + "' is not a layer index");
        if (!parseChange(f[2], s.change)) throw failure(number, "'" + f[2] + "' is not a stroke change");
        for (int i = 0; i < 5; ++i)
            if (!parseReal(f[size_t(3 + i)], v[i])) throw failure(number, "'" + f[size_t(3 + i)] + "' is not a number");
        s.id = uint32_t(id);
        s.layer = int(layer);
        s.opacity = float(v[0]);
        s.widthPx = float(v[1]);
        s.colour = {float(v[2]), float(v[3]), float(v[4])};
        size_t start = 0;
        while (start < f[8].size()) {
            const size_t end = std::min(f[8].find(';', start), f[8].size());
            const std::string point = f[8].substr(start, end - start);
            const size_t space = point.find(' ');
            double x = 0, y = 0;
            if (space == std::string::npos || !parseReal(point.substr(0, space), x) || !parseReal(point.substr(space + 1), y))
                throw failure(number, "point '" + point + "' is not 'x y'");
            s.points.push_back({float(x), float(y)});
            start = end + 1;
        }
        if (s.points.empty()) throw failure(number, "the stroke has no points");
        shapes.push_back(std::move(s));
    }
    return shapes;
}

namespace {

// Frames one at a time, keeping only the previous frame's keys: a long dump never sits in memory whole.
class StrokeTally {
public:
    void add(const std::vector<StrokeAnchor>& anchors) {
        std::unordered_set<uint64_t> current;
        for (const auto& a : anchors) current.insert(keyOf(a));
        StrokeFrameStats f;
        f.strokes = int(current.size());
        for (uint64_t k : current) f.births += previous_.count(k) ? 0 : 1;
        for (uint64_t k : previous_) f.deaths += current.count(k) ? 0 : 1;
        if (!previous_.empty()) f.survival = double(previous_.size() - size_t(f.deaths)) / double(previous_.size());
        if (!stats_.frames.empty()) {
            survivalSum_ += f.survival;
            stats_.meanBirths += f.births;
            stats_.meanDeaths += f.deaths;
            stats_.minSurvival = stats_.frames.size() == 1 ? f.survival : std::min(stats_.minSurvival, f.survival);
        }
        strokeSum_ += f.strokes;
        stats_.frames.push_back(f);
        previous_ = std::move(current);
    }

    StrokeStats result() const {
        StrokeStats s = stats_;
        if (s.frames.size() > 1) {
            const double n = double(s.frames.size() - 1);
            s.meanSurvival = survivalSum_ / n;
            s.meanBirths /= n;
            s.meanDeaths /= n;
        }
        if (!s.frames.empty()) s.meanStrokes = strokeSum_ / double(s.frames.size());
        return s;
    }

private:
    StrokeStats stats_;
    std::unordered_set<uint64_t> previous_;
    double survivalSum_ = 0, strokeSum_ = 0;
};

}  // namespace

StrokeStats strokeStats(const std::vector<std::vector<StrokeAnchor>>& frames) {
    StrokeTally tally;
    for (const auto& f : frames) tally.add(f);
    return tally.result();
}

StrokeStats readStrokeStats(const std::string& dir, int maxFrames) {
    std::error_code ec;
    if (!std::filesystem::is_directory(dir, ec))
        throw Error("cannot read the stroke dump '" + dir + "': no such folder");
    const std::string pattern = (std::filesystem::path(dir) / "strokes_%05d.csv").string();
    std::vector<std::string> files;
    try {
        files = listSequenceFrames(pattern);
    } catch (const Error&) {
        throw Error("cannot read the stroke dump '" + dir + "': it holds no strokes_00000.csv");
    }
    if (maxFrames > 0 && int(files.size()) > maxFrames) files.resize(size_t(maxFrames));
    StrokeTally tally;
    for (const auto& f : files) tally.add(readStrokeDump(f));
    return tally.result();
}

}  // namespace impasto
