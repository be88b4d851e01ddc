// Straight strokes that leave nothing in the painting: every pixel where one could leave paint is
// also inside the fully opaque middle of a stroke drawn after it. Paint of alpha 1 blends to its own
// colour whatever lies beneath (src x 1 + dst x 0, exactly, at 8 bits and in floats), so such a
// stroke can go undrawn and the painting keeps every bit. A CPU driver pays for every quad it sets up
// and bins and every fragment it shades, whatever it covers, and at the paper's density (a stroke
// every 2 px, each ~5 px wide) many of an impressionist painting's strokes lie buried under later
// ones. Of those that show, most show in part: each is drawn over just the part of its quad where it
// can still leave paint.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "paint/stroke_quads.hpp"

namespace impasto {

class HiddenStrokes {
public:
    HiddenStrokes(uint32_t width, uint32_t height);

    // Into `visible`, the quads of `all` (straight strokes, one layer, in drawing order) that can leave
    // paint on the canvas, in the same order, with their wide colours, each trimmed (setTrim) to the
    // ranges along and across its line that hold the pixel centres where it can: every other pixel it
    // reaches is covered by later opaque paint. An antialiased stroke of opacity 1 hides what lies
    // within its radius - 1/2 of its line (where its alpha is 1); a textured or fading stroke hides
    // nothing, but is dropped or trimmed where it is hidden. The pixel tests keep 1/32 px to spare
    // either way and the trims 1/8 px beyond the pixel centres, so a driver's rounding of positions and
    // varyings cannot turn a pixel left out visible. The varyings of a trimmed quad are those of the
    // whole one at every pixel, up to their interpolation's rounding. Runs in strips of rows on the
    // current pool's threads. Returns how many were dropped.
    size_t drop(const QuadBatch& all, QuadBatch& visible);

    // A stroke's line as the shaders draw it, from a to b, and the capsules around it of the radius
    // where it can leave paint (outer) and of the one where its paint is opaque (inner, where `opaque`),
    // as a row at dy = y - a.y meets them: the discs at the ends, and the band between them, which
    // bounds x - a.x to [alongM dy + alongLo, alongM dy + alongHi] and to acrossM dy +- half, for dy in
    // [dyLo, dyHi].
    struct Radius {
        float r2, half, dyLo, dyHi;
    };
    struct Line {
        float ax, ay, bx, by, alongM, alongLo, alongHi, acrossM;
        float ux, uy, extend;  // the line's direction, and how far a lies before the quad's first end
        Radius outer, inner;
        bool opaque;
    };
    // The canvas rows a line reaches (first > last: none).
    struct Rows {
        int32_t first, last;
    };

private:
    uint32_t width_, height_, words_;
    std::vector<Line> lines_;
    std::vector<Rows> rows_;                    // apart from the lines, for the strips' scans
    // A stroke seen in a strip of rows, with the ranges along and across its line (QuadTrim) of the
    // pixel centres where it shows there.
    struct Shown {
        uint32_t stroke;
        QuadTrim seen;
    };
    std::vector<std::vector<Shown>> shown_;  // per strip of rows, the strokes seen in it, last drawn first
    std::vector<QuadTrim> seen_;             // per stroke, over every strip
    std::vector<uint64_t> opaque_;           // per canvas row, a bit per pixel covered by opaque paint
    std::vector<uint8_t> keep_;
};

}  // namespace impasto
