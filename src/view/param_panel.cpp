#include "view/param_panel.hpp"

#include <cfloat>
#include <cmath>
#include <cstring>
#include <vector>

#include <imgui.h>

#include "base/error.hpp"
#include "config/config.hpp"
#include "config/param_table.hpp"

namespace impasto::view {
namespace {

using nlohmann::json;

bool gSeedButtonSeen = false;
ImVec2 gSeedButton;

void tooltip(const ParamDesc& d) {
    if (!ImGui::IsItemHovered()) return;
    ImGui::BeginTooltip();
    ImGui::PushTextWrapPos(ImGui::GetFontSize() * 30.f);
    ImGui::TextUnformatted(d.doc);
    if (d.rule) ImGui::TextDisabled("valid: %s", d.rule);
    ImGui::PopTextWrapPos();
    ImGui::EndTooltip();
}

// A slider's ends: the rule's interval, where it has both ends, else none (a drag field).
bool sliderRange(const ParamDesc& d, double& lo, double& hi) {
    if (!d.bounds.min || !d.bounds.max) return false;
    lo = *d.bounds.min;
    hi = *d.bounds.max;
    const double nudge = (hi - lo) * 1e-4;
    if (d.bounds.minOpen) lo += nudge;
    if (d.bounds.maxOpen) hi -= nudge;
    return hi > lo;
}

// One parameter's widget; true when the user changed its value (already set in owner).
bool drawValue(const ParamDesc& d, void* owner) {
    const json value = d.get(owner);
    switch (d.kind) {
        case ParamKind::Number: {
            float v = value.get<float>();
            double lo = 0, hi = 0;
            bool changed;
            if (sliderRange(d, lo, hi)) {
                changed = ImGui::SliderFloat(d.key, &v, float(lo), float(hi), "%.3g");
            } else {
                const float speed = std::max(0.01f, std::fabs(v) * 0.01f);
                changed = ImGui::DragFloat(d.key, &v, speed, d.bounds.min ? float(*d.bounds.min) : -FLT_MAX,
                                           d.bounds.max ? float(*d.bounds.max) : FLT_MAX, "%.4g");
            }
            if (changed) d.set(owner, double(v));
            return changed;
        }
        case ParamKind::Integer: {
            int v = value.get<int>();
            double lo = 0, hi = 0;
            bool changed;
            if (sliderRange(d, lo, hi) && hi - lo <= 4096)
                changed = ImGui::SliderInt(d.key, &v, int(std::ceil(lo)), int(std::floor(hi)));
            else
                changed = ImGui::DragInt(d.key, &v, 0.2f, d.bounds.min ? int(std::ceil(*d.bounds.min)) : 0,
                                         d.bounds.max ? int(std::floor(*d.bounds.max)) : 0);
            if (changed) d.set(owner, v);
            return changed;
        }
        case ParamKind::Flag: {
            bool v = value.get<bool>();
            if (!ImGui::Checkbox(d.key, &v)) return false;
            d.set(owner, v);
            return true;
        }
        case ParamKind::Seed: {
            uint64_t v = value.get<uint64_t>();
            const uint64_t step = 1;
            // The + button ends the widget's frame, a square of the frame's height.
            const float width = ImGui::CalcItemWidth(), side = ImGui::GetFrameHeight();
            const bool changed = ImGui::InputScalar(d.key, ImGuiDataType_U64, &v, &step, &step, "%llu",
                                                    ImGuiInputTextFlags_EnterReturnsTrue);
            gSeedButton = ImVec2(ImGui::GetItemRectMin().x + width - side * 0.5f, ImGui::GetItemRectMin().y + side * 0.5f);
            gSeedButtonSeen = true;
            if (!changed) return false;
            d.set(owner, v);
            return true;
        }
        case ParamKind::Text: {
            char text[128];
            std::snprintf(text, sizeof text, "%s", value.get<std::string>().c_str());
            if (!ImGui::InputText(d.key, text, sizeof text, ImGuiInputTextFlags_EnterReturnsTrue)) return false;
            d.set(owner, std::string(text));
            return true;
        }
        case ParamKind::Vector3: {
            float v[3] = {value[0].get<float>(), value[1].get<float>(), value[2].get<float>()};
            if (!ImGui::DragFloat3(d.key, v, 0.01f)) return false;
            d.set(owner, json::array({v[0], v[1], v[2]}));
            return true;
        }
        case ParamKind::Colour: {
            const glm::vec3 c = parseHexColour(value.get<std::string>());
            float v[3] = {c.r, c.g, c.b};
            if (!ImGui::ColorEdit3(d.key, v)) return false;
            d.set(owner, toHexColour(glm::vec3(v[0], v[1], v[2])));
            return true;
        }
        case ParamKind::Choice: {
            const std::string current = value.get<std::string>();
            bool changed = false;
            if (ImGui::BeginCombo(d.key, current.c_str())) {
                for (const std::string& c : d.choices)
                    if (ImGui::Selectable(c.c_str(), c == current) && c != current) {
                        d.set(owner, c);
                        changed = true;
                    }
                ImGui::EndCombo();
            }
            return changed;
        }
        case ParamKind::Group:
        case ParamKind::List: break;
    }
    return false;
}

bool drawTable(const std::vector<ParamDesc>& table, void* owner);

bool drawEntry(const ParamDesc& d, void* owner) {
    ImGui::PushID(d.key);
    bool changed = false;
    if (d.kind == ParamKind::Group) {
        const bool open = ImGui::TreeNode(d.key);
        tooltip(d);
        if (open) {
            changed = drawTable(*d.members, d.at(owner));
            ImGui::TreePop();
        }
    } else if (d.kind == ParamKind::List) {
        void* list = d.at(owner);
        const size_t n = d.size(list);
        const bool open = ImGui::TreeNode(d.key, "%s (%zu %s%s)", d.key, n, d.item, n == 1 ? "" : "s");
        tooltip(d);
        if (open) {
            for (size_t i = 0; i < n; ++i) {
                ImGui::PushID(int(i));
                if (ImGui::TreeNode("item", "%s %zu", d.item, i)) {
                    changed |= drawTable(*d.members, d.element(list, i));
                    ImGui::TreePop();
                }
                ImGui::PopID();
            }
            if (ImGui::SmallButton("+")) d.resize(list, n + 1), changed = true;
            ImGui::SameLine();
            if (n > 1 && ImGui::SmallButton("-")) d.resize(list, n - 1), changed = true;
            ImGui::TreePop();
        }
    } else {
        changed = drawValue(d, owner);
        tooltip(d);
    }
    ImGui::PopID();
    return changed;
}

bool drawTable(const std::vector<ParamDesc>& table, void* owner) {
    bool changed = false;
    for (const ParamDesc& d : table) changed |= drawEntry(d, owner);
    return changed;
}

}  // namespace

bool drawParamPanel(PaintParams& params, std::string& error) {
    const PaintParams before = params;
    bool changed = false;
    for (const ParamDesc& d : paintParamTable()) {
        // The other style's group is not this painting's.
        if (std::strcmp(d.key, "curly") == 0 && params.style != Style::Curly) continue;
        if (std::strcmp(d.key, "impressionist") == 0 && params.style != Style::Impressionist) continue;
        changed |= drawEntry(d, &params);
    }
    if (!changed) return false;
    // The checks the config reader makes, including those between members.
    try {
        params = paramsFromJson(toJson(params), defaultParams());
        error.clear();
        return true;
    } catch (const Error& e) {
        error = e.what();
        params = before;
        return false;
    }
}

}  // namespace impasto::view

namespace impasto::view {

bool seedStepButton(float& x, float& y) {
    x = gSeedButton.x;
    y = gSeedButton.y;
    return gSeedButtonSeen;
}

}  // namespace impasto::view
