#include "config/config.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "base/error.hpp"
#include "config/param_table.hpp"

namespace impasto {
using nlohmann::json;

namespace {

std::string typeName(const json& v) { return v.type_name(); }

// Walks one JSON object, remembers which keys were taken, and reports the leftovers as unknown, so a typo
// in a config file is an error rather than a silently ignored setting.
class ObjectReader {
public:
    ObjectReader(const json& object, std::string path) : object_(object), path_(std::move(path)) {
        if (!object_.is_object()) throw UsageError("config: '" + where() + "' must be an object (got " +
                                                   typeName(object_) + ")");
    }

    std::string keyPath(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }

    const json* take(const std::string& key) {
        taken_.insert(key);
        const auto it = object_.find(key);
        return it == object_.end() ? nullptr : &*it;
    }

    // The member's value from the object, checked against its kind and normalised to the type set()
    // takes; none where the object does not name it.
    std::optional<json> value(const ParamDesc& d) {
        const json* v = take(d.key);
        if (!v) return std::nullopt;
        switch (d.kind) {
            case ParamKind::Number: return json(number(*v, d.key));
            case ParamKind::Integer: return json(integer(*v, d.key));
            case ParamKind::Flag:
                if (!v->is_boolean()) throw wrongType(d.key, "true or false", *v);
                return *v;
            case ParamKind::Seed:
                if (v->is_number_unsigned()) return *v;
                if (v->is_number_integer() && v->get<int64_t>() >= 0) return json(uint64_t(v->get<int64_t>()));
                throw wrongType(d.key, "a non-negative integer", *v);
            case ParamKind::Text:
                if (!v->is_string()) throw wrongType(d.key, "a string", *v);
                return *v;
            case ParamKind::Vector3: {
                if (!v->is_array() || v->size() != 3) throw wrongType(d.key, "an array of 3 numbers", *v);
                json xyz = json::array();
                for (const json& e : *v) xyz.push_back(number(e, d.key));
                return xyz;
            }
            case ParamKind::Colour:
                if (!v->is_string()) throw wrongType(d.key, "a colour string \"#RRGGBB\"", *v);
                return *v;
            case ParamKind::Choice: {
                std::string choices;
                for (const std::string& name : d.choices) {
                    if (v->is_string() && v->get<std::string>() == name) return *v;
                    choices += (choices.empty() ? "" : ", ") + name;
                }
                throw UsageError("config: '" + keyPath(d.key) + "' must be one of " + choices + " (got " + v->dump() +
                                 ")");
            }
            case ParamKind::Group:
            case ParamKind::List: break;
        }
        throw std::logic_error("config: '" + keyPath(d.key) + "' is not a value");
    }

    // Every key of the object that no read() asked for.
    void rejectUnknownKeys() const {
        for (const auto& [key, value] : object_.items())
            if (!taken_.count(key)) throw UsageError("config: unknown key '" + keyPath(key) + "'");
    }

    UsageError wrongType(const std::string& key, const std::string& expected, const json& got) const {
        return UsageError("config: '" + keyPath(key) + "' must be " + expected + " (got " + typeName(got) + ")");
    }

private:
    std::string where() const { return path_.empty() ? "(top level)" : path_; }

    double number(const json& v, const std::string& key) const {
        if (!v.is_number()) throw wrongType(key, "a number", v);
        const double d = v.get<double>();
        if (!std::isfinite(d)) throw wrongType(key, "a finite number", v);
        return d;
    }

    int integer(const json& v, const std::string& key) const {
        if (v.is_number_integer()) {
            const int64_t i = v.get<int64_t>();
            if (i >= std::numeric_limits<int>::min() && i <= std::numeric_limits<int>::max()) return int(i);
        } else if (v.is_number_float()) {
            // 3.0 is an integer to a person writing a config by hand.
            const double d = v.get<double>();
            if (d == std::floor(d) && std::abs(d) < 1e9) return int(d);
        }
        throw wrongType(key, "an integer", v);
    }

    const json& object_;
    std::string path_;
    std::set<std::string> taken_;
};

// Reads the members the table describes from the reader's object into owner: nested structs as they
// come, then, once the object holds no unknown key, each member's rule in the table's order.
void readStruct(ObjectReader& r, const std::vector<ParamDesc>& table, void* owner) {
    for (const ParamDesc& d : table) {
        if (d.kind == ParamKind::Group) {
            if (const json* v = r.take(d.key)) {
                ObjectReader nested(*v, r.keyPath(d.key));
                readStruct(nested, *d.members, d.at(owner));
            }
        } else if (d.kind == ParamKind::List) {
            const json* v = r.take(d.key);
            if (!v) continue;
            if (!v->is_array()) throw r.wrongType(d.key, std::string("an array of ") + d.item + " objects", *v);
            if (v->empty())
                throw UsageError("config: '" + r.keyPath(d.key) + "' must hold at least one " + d.item);
            // Element i starts from the base's element i, or from a default one beyond the base's count.
            void* list = d.at(owner);
            d.resize(list, v->size());
            for (size_t i = 0; i < v->size(); ++i) {
                ObjectReader element((*v)[i], r.keyPath(d.key) + "[" + std::to_string(i) + "]");
                readStruct(element, *d.members, d.element(list, i));
            }
        } else if (const std::optional<json> v = r.value(d)) {
            d.set(owner, *v);
        }
    }
    r.rejectUnknownKeys();
    for (const ParamDesc& d : table) {
        if (!d.rule) continue;
        const bool ok = d.holds ? d.holds(owner) : d.bounds.contains(d.get(owner).get<double>());
        if (!ok) throw UsageError("config: '" + r.keyPath(d.key) + "' must be " + d.rule);
    }
}

json writeStruct(const std::vector<ParamDesc>& table, const void* owner) {
    json j = json::object();
    for (const ParamDesc& d : table) {
        // at() only finds a member's address; nothing here writes through it.
        void* nested = d.at ? d.at(const_cast<void*>(owner)) : nullptr;
        if (d.kind == ParamKind::Group) {
            j[d.key] = writeStruct(*d.members, nested);
        } else if (d.kind == ParamKind::List) {
            json elements = json::array();
            for (size_t i = 0; i < d.size(nested); ++i)
                elements.push_back(writeStruct(*d.members, d.element(nested, i)));
            j[d.key] = elements;
        } else {
            j[d.key] = d.get(owner);
        }
    }
    return j;
}

int hexDigit(char c) {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
}

}  // namespace

nlohmann::json toJson(const PaintParams& p) { return writeStruct(paintParamTable(), &p); }

PaintParams paramsFromJson(const nlohmann::json& j, PaintParams base) {
    ObjectReader r(j, "");
    // Not a parameter: the base the other keys change.
    std::string preset;
    if (const json* v = r.take("preset")) {
        if (!v->is_string()) throw r.wrongType("preset", "a string", *v);
        preset = v->get<std::string>();
    }
    PaintParams p = preset.empty() ? std::move(base) : presetParams(preset);
    readStruct(r, paintParamTable(), &p);
    return p;
}

PaintParams loadConfigFile(const std::string& path, PaintParams base) {
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) throw UsageError("cannot read config '" + path + "': no such file");
    // A folder opens as an empty stream and would be reported as "malformed JSON at byte 1".
    if (std::filesystem::is_directory(path, ec)) throw UsageError("--config '" + path + "' is a folder, not a JSON file");
    std::ifstream in(path, std::ios::binary);
    if (!in) throw UsageError("cannot read config '" + path + "': cannot open the file");
    std::stringstream text;
    text << in.rdbuf();

    json j;
    try {
        j = json::parse(text.str());
    } catch (const json::parse_error& e) {
        // what() starts with "[json.exception.parse_error.101] "; the rest is the readable part.
        std::string reason = e.what();
        if (const size_t cut = reason.find("] "); cut != std::string::npos) reason = reason.substr(cut + 2);
        throw UsageError("config '" + path + "': malformed JSON at byte " + std::to_string(e.byte) + ": " + reason);
    }
    try {
        return paramsFromJson(j, std::move(base));
    } catch (const UsageError& e) {
        // "config: unknown key 'x'" becomes "config 'file.json': unknown key 'x'".
        std::string reason = e.what();
        if (reason.rfind("config: ", 0) == 0) reason = reason.substr(8);
        throw UsageError("config '" + path + "': " + reason);
    }
}

glm::vec3 parseHexColour(const std::string& text) {
    const std::string digits = !text.empty() && text[0] == '#' ? text.substr(1) : text;
    const auto invalid = [&] { return UsageError("invalid colour '" + text + "': expected #RRGGBB"); };
    if (digits.size() != 6) throw invalid();
    glm::vec3 rgb;
    for (int ch = 0; ch < 3; ++ch) {
        const int hi = hexDigit(digits[size_t(2 * ch)]), lo = hexDigit(digits[size_t(2 * ch + 1)]);
        if (hi < 0 || lo < 0) throw invalid();
        rgb[ch] = float(hi * 16 + lo) / 255.f;
    }
    return rgb;
}

std::string toHexColour(glm::vec3 rgb) {
    char buf[8];
    const auto byte = [](float v) { return int(std::lround(std::clamp(v, 0.f, 1.f) * 255.f)); };
    std::snprintf(buf, sizeof buf, "#%02X%02X%02X", byte(rgb.r), byte(rgb.g), byte(rgb.b));
    return buf;
}

}  // namespace impasto
