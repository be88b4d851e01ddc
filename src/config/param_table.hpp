// The parameters as data: one description per member of each parameter struct (its JSON key, kind,
// accepted values and a line of documentation). The config reader and writer, the range checks and
// `impasto config --describe` all walk these tables, and a parameter panel can be built from them.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "base/params.hpp"

namespace impasto {

enum class ParamKind {
    Number,   // float
    Integer,  // int
    Flag,     // bool
    Seed,     // uint64_t
    Text,     // std::string
    Vector3,  // glm::vec3, as [x, y, z]
    Colour,   // glm::vec3 in [0, 1], as "#RRGGBB"
    Choice,   // an enum, as one of `choices`
    Group,    // a nested struct, described by `members`
    List,     // a std::vector of nested structs, each described by `members`
};

// The interval a number must lie in; an absent end is unbounded.
struct ParamBounds {
    std::optional<double> min, max;
    bool minOpen = false, maxOpen = false;

    bool contains(double v) const {
        return (!min || (minOpen ? v > *min : v >= *min)) && (!max || (maxOpen ? v < *max : v <= *max));
    }
};

struct ParamDesc {
    const char* key = "";  // the JSON key, spelled as the member
    ParamKind kind = ParamKind::Number;
    const char* doc = "";  // one line: what it does, in which unit
    // What a valid value is, as an error message states it: "> 0", "in [0, 1)", ">= detailMiddle";
    // nullptr = any value of the kind.
    const char* rule = nullptr;
    // Number, Integer: the interval the rule allows (the range of a slider). Where the rule is more than
    // an interval (it names another member, or has a hole), the part of it that is one.
    ParamBounds bounds;
    // Set where the rule is more than `bounds`: tests it on the struct that holds the member.
    bool (*holds)(const void* owner) = nullptr;
    std::vector<std::string> choices;                  // Choice: the names, in the enum's order
    const std::vector<ParamDesc>* members = nullptr;   // Group, List: the nested struct's parameters
    const char* item = nullptr;                        // List: what an element is called ("layer")

    // Access, given the address of the struct that holds the member:
    nlohmann::json (*get)(const void* owner) = nullptr;  // the value as the JSON spells it
    // Sets it from a JSON value of the kind's type (a number, an integer, a name among `choices`, ...).
    void (*set)(void* owner, const nlohmann::json& value) = nullptr;
    void* (*at)(void* owner) = nullptr;  // Group, List: the nested struct, or the std::vector
    // List, given at()'s vector:
    size_t (*size)(const void* list) = nullptr;
    void (*resize)(void* list, size_t n) = nullptr;  // keeps the first n, appends default elements
    void* (*element)(void* list, size_t i) = nullptr;
};

// The parameters of PaintParams, nested as the JSON is: style, seed, canvas, curly {field, layers[],
// ..., light}, tracker, coherence, impressionist.
const std::vector<ParamDesc>& paintParamTable();

// Every parameter, a few lines each: its path ("curly.field.edgeThreshold"), kind and rule, its
// value in `values` (each layer's for the layers), and its doc; grouped and ordered as the table.
std::string describeParams(const PaintParams& values);

}  // namespace impasto
