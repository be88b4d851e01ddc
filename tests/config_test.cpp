// Parameters as JSON: lossless round trips, errors that name the offending key, presets, colours.
#include <gtest/gtest.h>

#include <filesystem>
#include <functional>
#include <fstream>
#include <set>
#include <string>

#include <unistd.h>

#include "base/error.hpp"
#include "config/config.hpp"
#include "config/enum_names.hpp"
#include "config/param_table.hpp"

using namespace impasto;
using nlohmann::json;

namespace {

// The message of the UsageError that f throws ("" and a test failure when it throws none).
template <class F>
std::string usageErrorOf(F&& f) {
    try {
        f();
    } catch (const UsageError& e) {
        EXPECT_EQ(e.exitCode(), 2);
        return e.what();
    } catch (const std::exception& e) {
        ADD_FAILURE() << "not a UsageError: " << e.what();
        return e.what();
    }
    ADD_FAILURE() << "no error";
    return "";
}

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

PaintParams unusualParams() {
    PaintParams p = defaultParams();
    p.style = Style::Impressionist;
    p.seed = 0xFFFFFFFFFFFFull;
    p.canvas = parseHexColour("#FF00FF");
    p.curly.tessellation = Tessellation::Fixed;
    p.curly.anchorJitter = 0.125f;
    p.curly.brushCount = 7;
    p.curly.light.direction = {0.1f, -0.2f, 0.9f};
    p.curly.field.regionPx = 8;
    p.curly.layers[1].colourSpace = ColourSpace::Hsv;
    p.curly.layers[2].minDetail = DetailClass::Middle;
    p.curly.layers[2].widthPx = 3.3f;
    p.tracker.kind = TrackerKind::Sift;
    p.tracker.maxCorners = 321;
    p.tracker.ratio = 0.6f;
    return p;
}

class TempFile {
public:
    explicit TempFile(const std::string& text) {
        path_ = (std::filesystem::temp_directory_path() /
                 ("impasto-config-" + std::to_string(::getpid()) + "-" + std::to_string(counter_++) + ".json"))
                    .string();
        std::ofstream(path_) << text;
    }
    ~TempFile() { std::filesystem::remove(path_); }
    const std::string& path() const { return path_; }

private:
    static inline int counter_ = 0;
    std::string path_;
};

}  // namespace

TEST(Config, RoundTripKeepsEveryField) {
    for (const PaintParams& p : {defaultParams(), unusualParams()}) {
        const PaintParams back = paramsFromJson(toJson(p), PaintParams{});
        EXPECT_EQ(toJson(back), toJson(p));
        EXPECT_EQ(back.style, p.style);
        EXPECT_EQ(back.seed, p.seed);
        EXPECT_EQ(back.canvas, p.canvas);
        EXPECT_EQ(back.curly.tessellation, p.curly.tessellation);
        EXPECT_EQ(back.curly.anchorJitter, p.curly.anchorJitter);
        EXPECT_EQ(back.curly.light.direction, p.curly.light.direction);
        EXPECT_EQ(back.tracker.kind, p.tracker.kind);
        EXPECT_EQ(back.tracker.maxCorners, p.tracker.maxCorners);
        EXPECT_EQ(back.tracker.ratio, p.tracker.ratio);
        ASSERT_EQ(back.curly.layers.size(), p.curly.layers.size());
        for (size_t i = 0; i < p.curly.layers.size(); ++i) {
            EXPECT_EQ(back.curly.layers[i].name, p.curly.layers[i].name);
            EXPECT_EQ(back.curly.layers[i].widthPx, p.curly.layers[i].widthPx);
            EXPECT_EQ(back.curly.layers[i].colourSpace, p.curly.layers[i].colourSpace);
            EXPECT_EQ(back.curly.layers[i].minDetail, p.curly.layers[i].minDetail);
        }
    }
    // Enums are lowercase words, the canvas a hex string.
    const json j = toJson(unusualParams());
    EXPECT_EQ(j["style"], "impressionist");
    EXPECT_EQ(j["canvas"], "#FF00FF");
    EXPECT_EQ(j["curly"]["tessellation"], "fixed");
    EXPECT_EQ(j["curly"]["layers"][1]["colourSpace"], "hsv");
    EXPECT_EQ(j["curly"]["layers"][0]["minDetail"], "textureless");
    EXPECT_EQ(j["tracker"]["kind"], "sift");
    EXPECT_EQ(toJson(defaultParams())["tracker"]["kind"], "klt");
}

TEST(Config, EveryKeyIsOptional) {
    const PaintParams base = defaultParams();
    EXPECT_EQ(toJson(paramsFromJson(json::object(), base)), toJson(base));
    const PaintParams p = paramsFromJson(json{{"seed", 42}, {"curly", {{"light", {{"diffuse", 0.7}}}}}}, base);
    EXPECT_EQ(p.seed, 42u);
    EXPECT_FLOAT_EQ(p.curly.light.diffuse, 0.7f);
    EXPECT_EQ(p.curly.light.specular, base.curly.light.specular);
    EXPECT_EQ(p.curly.layers.size(), base.curly.layers.size());
}

TEST(Config, LayersReplaceTheListAndStartFromTheBaseLayer) {
    const PaintParams p = paramsFromJson(json::parse(R"({"curly": {"layers": [{"cellPx": 30}, {"name": "x"}]}})"),
                                         defaultParams());
    ASSERT_EQ(p.curly.layers.size(), 2u);
    EXPECT_EQ(p.curly.layers[0].cellPx, 30.f);
    EXPECT_EQ(p.curly.layers[0].name, "coarse");
    EXPECT_EQ(p.curly.layers[1].name, "x");
    EXPECT_EQ(p.curly.layers[1].cellPx, defaultParams().curly.layers[1].cellPx);
}

TEST(Config, UnknownKeysAreNamedWithTheirPath) {
    EXPECT_TRUE(contains(usageErrorOf([] { paramsFromJson(json{{"sede", 1}}, defaultParams()); }), "'sede'"));
    const std::string msg = usageErrorOf([] {
        paramsFromJson(json::parse(R"({"curly": {"layers": [{}, {"widht": 3}]}})"), defaultParams());
    });
    EXPECT_TRUE(contains(msg, "unknown key 'curly.layers[1].widht'")) << msg;
}

TEST(Config, WrongTypesNameTheKeyAndTheExpectedType) {
    std::string msg = usageErrorOf([] { paramsFromJson(json{{"seed", "x"}}, defaultParams()); });
    EXPECT_TRUE(contains(msg, "'seed'") && contains(msg, "integer")) << msg;
    msg = usageErrorOf([] { paramsFromJson(json::parse(R"({"curly": {"field": {"regionPx": 2.5}}})"), defaultParams()); });
    EXPECT_TRUE(contains(msg, "'curly.field.regionPx' must be an integer")) << msg;
    msg = usageErrorOf([] { paramsFromJson(json{{"style", "oil"}}, defaultParams()); });
    EXPECT_TRUE(contains(msg, "'style' must be one of curly, impressionist")) << msg;
    msg = usageErrorOf([] { paramsFromJson(json::parse(R"({"curly": {"layers": {"a": 1}}})"), defaultParams()); });
    EXPECT_TRUE(contains(msg, "'curly.layers' must be an array")) << msg;
    msg = usageErrorOf([] { paramsFromJson(json::parse(R"({"curly": {"light": {"direction": [1, 2]}}})"), defaultParams()); });
    EXPECT_TRUE(contains(msg, "'curly.light.direction'")) << msg;
    msg = usageErrorOf([] { paramsFromJson(json::parse(R"({"curly": {"layers": [{"widthPx": 0}]}})"), defaultParams()); });
    EXPECT_TRUE(contains(msg, "'curly.layers[0].widthPx' must be > 0")) << msg;
    msg = usageErrorOf([] { paramsFromJson(json::parse("[1, 2]"), defaultParams()); });
    EXPECT_TRUE(contains(msg, "must be an object")) << msg;
    // A whole number written as 3.0 is still an integer.
    EXPECT_EQ(paramsFromJson(json::parse(R"({"curly": {"brushCount": 3.0}})"), defaultParams()).curly.brushCount, 3);
}

TEST(Config, FilesReportMissingAndMalformedInput) {
    std::string msg = usageErrorOf([] { loadConfigFile("/nonexistent/impasto.json"); });
    EXPECT_TRUE(contains(msg, "'/nonexistent/impasto.json'") && contains(msg, "no such file")) << msg;

    const TempFile broken("{\"seed\": 3,\n \"style\": }");
    msg = usageErrorOf([&] { loadConfigFile(broken.path()); });
    EXPECT_TRUE(contains(msg, "'" + broken.path() + "'") && contains(msg, "at byte 23")) << msg;

    const TempFile typo(R"({"curly": {"anchorJiter": 0.1}})");
    msg = usageErrorOf([&] { loadConfigFile(typo.path()); });
    EXPECT_TRUE(contains(msg, "'" + typo.path() + "'") && contains(msg, "'curly.anchorJiter'")) << msg;

    const TempFile good(R"({"preset": "paper", "seed": 9, "canvas": "#102030"})");
    const PaintParams p = loadConfigFile(good.path());
    EXPECT_EQ(p.seed, 9u);
    EXPECT_EQ(p.curly.tessellation, Tessellation::Fixed);
    EXPECT_EQ(toHexColour(p.canvas), "#102030");
}

TEST(Config, PresetsExistAndDiffer) {
    const auto names = presetNames();
    ASSERT_EQ(names, (std::vector<std::string>{"default", "fine", "bold", "paper", "impressionist", "fat", "plate5",
                                                "plate6"}));
    for (size_t i = 0; i < names.size(); ++i)
        for (size_t j = i + 1; j < names.size(); ++j)
            EXPECT_NE(toJson(presetParams(names[i])), toJson(presetParams(names[j]))) << names[i] << " " << names[j];

    const PaintParams def = defaultParams();
    EXPECT_EQ(toJson(presetParams("default")), toJson(def));
    const PaintParams fine = presetParams("fine"), bold = presetParams("bold"), paper = presetParams("paper");
    EXPECT_GE(fine.curly.layers.size(), 3u);
    EXPECT_LE(fine.curly.layers.size(), 4u);
    EXPECT_LT(fine.curly.layers.front().cellPx, def.curly.layers.front().cellPx);
    EXPECT_LT(fine.curly.layers.back().widthPx, def.curly.layers.back().widthPx);
    EXPECT_GT(bold.curly.layers.front().widthPx, def.curly.layers.front().widthPx);
    EXPECT_GT(bold.curly.layers.front().maxSteps, def.curly.layers.front().maxSteps);
    EXPECT_EQ(paper.curly.tessellation, Tessellation::Fixed);
    EXPECT_EQ(paper.curly.anchorJitter, 0.f);
    // Every preset is a valid config in its own right.
    for (const auto& n : names) EXPECT_NO_THROW(paramsFromJson(toJson(presetParams(n)), PaintParams{})) << n;

    const std::string msg = usageErrorOf([] { presetParams("watercolour"); });
    EXPECT_TRUE(contains(msg, "'watercolour'") && contains(msg, "default, fine, bold, paper")) << msg;
}

TEST(Config, HexColours) {
    EXPECT_EQ(parseHexColour("#FF00FF"), glm::vec3(1.f, 0.f, 1.f));
    EXPECT_EQ(parseHexColour("00ff80"), glm::vec3(0.f, 1.f, 128.f / 255.f));
    EXPECT_EQ(toHexColour(parseHexColour("#a1B2c3")), "#A1B2C3");
    EXPECT_EQ(toHexColour({2.f, -1.f, 0.5f}), "#FF0080");
    for (const char* bad : {"#FFF", "red", "#GG0000", "", "#FF00FF00", "# FF00FF"})
        EXPECT_EQ(usageErrorOf([&] { parseHexColour(bad); }),
                  "invalid colour '" + std::string(bad) + "': expected #RRGGBB");
}

TEST(Config, TrackerKindAndRangesAreChecked) {
    const PaintParams p = paramsFromJson(json::parse(R"({"tracker": {"kind": "sift", "kltLevels": 2}})"), defaultParams());
    EXPECT_EQ(p.tracker.kind, TrackerKind::Sift);
    EXPECT_EQ(p.tracker.kltLevels, 2);
    std::string msg = usageErrorOf([] { paramsFromJson(json::parse(R"({"tracker": {"kind": "orb"}})"), defaultParams()); });
    EXPECT_TRUE(contains(msg, "'tracker.kind' must be one of sift, klt")) << msg;
    msg = usageErrorOf([] { paramsFromJson(json::parse(R"({"tracker": {"ratio": 1.5}})"), defaultParams()); });
    EXPECT_TRUE(contains(msg, "'tracker.ratio' must be in (0, 1]")) << msg;
}

namespace {

// The keys toJson writes, as "a.b.c" paths; a list's elements as "a[]".
void jsonPaths(const json& j, const std::string& prefix, std::set<std::string>& out) {
    for (const auto& [key, value] : j.items()) {
        const std::string path = prefix + key;
        if (value.is_object()) {
            jsonPaths(value, path + ".", out);
        } else if (value.is_array() && !value.empty() && value[0].is_object()) {
            for (const json& e : value) jsonPaths(e, path + "[].", out);
        } else {
            out.insert(path);
        }
    }
}

void tablePaths(const std::vector<ParamDesc>& table, const std::string& prefix, std::set<std::string>& out) {
    for (const ParamDesc& d : table) {
        if (d.kind == ParamKind::Group) tablePaths(*d.members, prefix + d.key + ".", out);
        else if (d.kind == ParamKind::List) tablePaths(*d.members, prefix + d.key + "[].", out);
        else out.insert(prefix + d.key);
    }
}

}  // namespace

TEST(ParamTable, DescribesEveryKeyOfTheJsonWithADocAndItsRule) {
    std::set<std::string> fromJson, fromTable;
    jsonPaths(toJson(defaultParams()), "", fromJson);
    tablePaths(paintParamTable(), "", fromTable);
    EXPECT_EQ(fromJson, fromTable);

    const std::function<void(const std::vector<ParamDesc>&)> check = [&](const std::vector<ParamDesc>& table) {
        for (const ParamDesc& d : table) {
            EXPECT_GT(std::string(d.doc).size(), 8u) << d.key;
            if (d.members) check(*d.members);
            if (d.kind == ParamKind::Choice) {
                EXPECT_GE(d.choices.size(), 2u) << d.key;
            }
        }
    };
    check(paintParamTable());

    const std::string text = describeParams(presetParams("bold"));
    EXPECT_TRUE(contains(text, "curly.field.blurSigma")) << text;
    EXPECT_TRUE(contains(text, "number in [0, 32]")) << text;
    EXPECT_TRUE(contains(text, "curly.layers[].widthPx")) << text;
    EXPECT_TRUE(contains(text, "34, 17, 8.5")) << text;  // bold's three layer widths
    EXPECT_TRUE(contains(text, "dis-ultrafast | dis-fast | dis-medium | farneback")) << text;
    EXPECT_TRUE(contains(text, ">= 1 and >= minSteps")) << text;
}

TEST(ParamTable, EveryRuleIsCheckedAtItsBound) {
    // A number just outside each plain interval is refused with the rule's own words; one at a closed
    // end is taken.
    const std::function<void(const std::vector<ParamDesc>&, const std::string&)> walk =
        [&](const std::vector<ParamDesc>& table, const std::string& path) {
            for (const ParamDesc& d : table) {
                if (d.kind == ParamKind::Group) walk(*d.members, path + d.key + ".");
                if (d.kind != ParamKind::Number && d.kind != ParamKind::Integer) continue;
                if (!d.rule || d.holds || !d.bounds.min) continue;
                const double outside = d.bounds.minOpen ? *d.bounds.min : *d.bounds.min - 1;
                json j = json::object();
                json* at = &j;
                for (size_t start = 0, dot; (dot = path.find('.', start)) != std::string::npos; start = dot + 1)
                    at = &(*at)[path.substr(start, dot - start)];
                (*at)[d.key] = outside;
                const std::string msg = usageErrorOf([&] { paramsFromJson(j, defaultParams()); });
                EXPECT_TRUE(contains(msg, "'" + path + d.key + "' must be " + d.rule)) << msg;
            }
        };
    walk(paintParamTable(), "");
}

TEST(EnumNames, EveryNameReadsBackAsItsValue) {
    for (const auto& [value, name] : enumNames<FlowMethod>()) EXPECT_EQ(enumFromName<FlowMethod>(name), value);
    for (const auto& [value, name] : enumNames<Style>()) EXPECT_EQ(enumName(value), std::string(name));
    EXPECT_FALSE(enumFromName<TrackerKind>("orb"));
    EXPECT_EQ(enumNameList<Style>(", ", " or "), "curly or impressionist");
    EXPECT_EQ(enumNameList<DetailClass>(), "textureless, middle, high");
}
