#include "frame/frame_result.hpp"

#include <iterator>

namespace impasto {
namespace {

struct StageName {
    Stage stage;
    const char* name;
};

const StageName kStageNames[] = {
    {Stage::TensorField, "tensor_field"},
    {Stage::Tracking, "tracking"},
    {Stage::Warping, "warping"},
    {Stage::Tracing, "tracing"},
    {Stage::Flow, "flow"},
    {Stage::Triangulation, "triangulation"},
    {Stage::Orientation, "orientation"},
    {Stage::Clipping, "clipping"},
    {Stage::Colour, "colour"},
    {Stage::Quads, "quads"},
    {Stage::Painting, "painting"},
    {Stage::Readback, "readback"},
};
static_assert(std::size(kStageNames) == size_t(Stage::Readback) + 1, "a name for every stage");

}  // namespace

const char* stageName(Stage s) {
    for (const StageName& n : kStageNames)
        if (n.stage == s) return n.name;
    return "?";
}

std::map<std::string, double> stageTimesByName(const std::map<Stage, double>& stagesMs) {
    std::map<std::string, double> named;
    for (const auto& [stage, ms] : stagesMs) named[stageName(stage)] = ms;
    return named;
}

}  // namespace impasto
