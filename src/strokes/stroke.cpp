#include "strokes/stroke.hpp"

namespace impasto {

const char* toString(StrokeChange c) {
    switch (c) {
        case StrokeChange::Born: return "born";
        case StrokeChange::GapFill: return "gap_fill";
        case StrokeChange::Kept: return "kept";
        case StrokeChange::Extended: return "extended";
        case StrokeChange::Shortened: return "shortened";
        case StrokeChange::Reshaped: return "reshaped";
        case StrokeChange::Retiring: return "retiring";
    }
    return "?";
}

}  // namespace impasto
