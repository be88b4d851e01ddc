#include "frame/frame_painter.hpp"

#include "frame/curly_painter.hpp"
#include "frame/impressionist_painter.hpp"

namespace impasto {

std::unique_ptr<FramePainter> makeFramePainter(const gpu::Context& ctx, uint32_t width, uint32_t height,
                                               const PaintParams& params) {
    if (params.style == Style::Impressionist) return std::make_unique<ImpressionistPainter>(ctx, width, height, params);
    return std::make_unique<CurlyPainter>(ctx, width, height, params);
}

}  // namespace impasto
