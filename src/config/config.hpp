// Parameters as JSON: the --config file format, the named --preset sets, and "#RRGGBB" colours.
//
// The JSON mirrors params.hpp one to one (same names, nested the same way; each key's kind, rule and
// meaning are in param_table.hpp), e.g.
//   {"style": "curly", "seed": 1, "canvas": "#FFFFFF",
//    "curly": {"anchorJitter": 0.3, "tessellation": "adaptive",
//              "field": {"edgeThreshold": 0.12, ...}, "light": {"direction": [-0.4, -0.5, 0.77], ...},
//              "layers": [{"name": "coarse", "cellPx": 20, "colourSpace": "rgb", "minDetail": "textureless", ...}]}}
// Every key is optional; a top-level "preset": NAME picks the base the other keys then change.
#pragma once

#include <string>
#include <vector>

#include <glm/vec3.hpp>
#include <nlohmann/json.hpp>

#include "base/params.hpp"

namespace impasto {

nlohmann::json toJson(const PaintParams& params);

// Applies the keys present in j on top of base. "layers" replaces the list: element i starts from
// base's layer i (or from LayerParams{} beyond base's count) and changes the keys it names.
// Unknown keys, wrong types and out-of-range values throw UsageError naming the key ("curly.layers[1].widthPx").
PaintParams paramsFromJson(const nlohmann::json& j, PaintParams base);

// `base` (by default defaultParams()) changed by the file's keys. A missing file or malformed JSON throws UsageError naming
// the file (and the byte offset of a parse error).
PaintParams loadConfigFile(const std::string& path, PaintParams base = defaultParams());

// Curly: "default", "fine", "bold", "paper" (Chen 2011 exactly as written: fixed tessellation, anchors on
// the grid). Impressionist (Litwinowicz 1997): "impressionist" (Table 1), "fat", "plate5", "plate6".
std::vector<std::string> presetNames();
PaintParams presetParams(const std::string& name);  // unknown name: UsageError listing the known ones

// "#RRGGBB" or "RRGGBB" (hex digits in either case) to [0,1] RGB; anything else throws UsageError.
glm::vec3 parseHexColour(const std::string& text);
std::string toHexColour(glm::vec3 rgb);  // "#RRGGBB", each channel clamped and rounded

}  // namespace impasto
