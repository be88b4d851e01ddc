#include "io/stroke_svg.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "strokes/bspline.hpp"

namespace impasto {
namespace {

std::string hex(glm::vec3 c) {
    char text[8];
    const auto byte = [](float v) { return int(std::lround(std::clamp(v, 0.f, 1.f) * 255.f)); };
    std::snprintf(text, sizeof text, "#%02X%02X%02X", byte(c.r), byte(c.g), byte(c.b));
    return text;
}

// Coordinates to a hundredth of a pixel: finer than any renderer's antialiasing, and short.
void number(std::string& out, float v) {
    char text[32];
    std::snprintf(text, sizeof text, "%.2f", double(v));
    std::string s = text;
    while (!s.empty() && s.back() == '0') s.pop_back();
    if (!s.empty() && s.back() == '.') s.pop_back();
    if (s == "-0") s = "0";
    out += s;
}

void point(std::string& out, glm::vec2 p) {
    number(out, p.x);
    out += ' ';
    number(out, p.y);
}

std::string header(int width, int height, glm::vec3 canvas) {
    std::string out = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<svg xmlns=\"http://www.w3.org/2000/svg\" "
                      "xmlns:inkscape=\"http://www.inkscape.org/namespaces/inkscape\" width=\"" +
                      std::to_string(width) + "\" height=\"" + std::to_string(height) + "\" viewBox=\"0 0 " +
                      std::to_string(width) + " " + std::to_string(height) + "\">\n";
    out += "<rect id=\"canvas\" width=\"" + std::to_string(width) + "\" height=\"" + std::to_string(height) +
           "\" fill=\"" + hex(canvas) + "\"/>\n";
    return out;
}

std::string groupOpen(int layer, const std::string& name) {
    return "<g id=\"layer" + std::to_string(layer) + "\" inkscape:label=\"" + name +
           "\" inkscape:groupmode=\"layer\" fill=\"none\" stroke-linecap=\"round\" "
           "stroke-linejoin=\"round\">\n";
}

// Ends a path's d attribute with the stroke's colour, width and opacity (when it is not opaque).
void closePath(std::string& out, glm::vec3 colour, float width, float opacity) {
    out += "\" stroke=\"" + hex(colour) + "\" stroke-width=\"";
    number(out, width);
    out += '"';
    if (opacity < 1.f) {
        out += " stroke-opacity=\"";
        number(out, std::max(0.f, opacity));
        out += '"';
    }
    out += "/>\n";
}

}  // namespace

std::vector<glm::vec2> bezierSegments(const std::vector<glm::vec2>& controls) {
    const std::vector<glm::vec2> p = paddedControlPoints(controls);
    std::vector<glm::vec2> out;
    for (size_t i = 0; i + 3 < p.size(); ++i) {
        out.push_back((p[i] + 4.f * p[i + 1] + p[i + 2]) / 6.f);
        out.push_back((2.f * p[i + 1] + p[i + 2]) / 3.f);
        out.push_back((p[i + 1] + 2.f * p[i + 2]) / 3.f);
        out.push_back((p[i + 1] + 4.f * p[i + 2] + p[i + 3]) / 6.f);
    }
    return out;
}

std::string curlySvg(int width, int height, glm::vec3 canvas, const std::vector<Stroke>& strokes,
                     const std::vector<LayerParams>& layers) {
    std::string out = header(width, height, canvas);
    int layerCount = int(layers.size());
    for (const Stroke& s : strokes) layerCount = std::max(layerCount, s.layer + 1);
    // As the painting draws them: layer by layer, coarse to fine, each in the strokes' order.
    for (int layer = 0; layer < layerCount; ++layer) {
        out += groupOpen(layer, size_t(layer) < layers.size() ? layers[size_t(layer)].name : "layer");
        for (const Stroke& s : strokes) {
            if (s.layer != layer || s.controlPoints.empty()) continue;
            const std::vector<glm::vec2> b = bezierSegments(s.controlPoints);
            out += "<path id=\"s" + std::to_string(s.id) + "\" d=\"M";
            point(out, b[0]);
            for (size_t i = 0; i < b.size(); i += 4) {
                out += " C";
                point(out, b[i + 1]);
                out += ' ';
                point(out, b[i + 2]);
                out += ' ';
                point(out, b[i + 3]);
            }
            closePath(out, s.colour, s.widthPx, s.opacity);
        }
        out += "</g>\n";
    }
    return out + "</svg>\n";
}

std::string impressionistSvg(int width, int height, glm::vec3 canvas, const std::vector<ImpressionistStroke>& strokes,
                             const ImpressionistParams& params) {
    std::string out = header(width, height, canvas) + groupOpen(0, "strokes");
    for (const ImpressionistStroke& s : strokes) {
        glm::vec2 a, b;
        drawnEnds(s, params, a, b);
        out += "<path id=\"s" + std::to_string(s.id) + "\" d=\"M";
        point(out, a);
        out += " L";
        point(out, b);
        closePath(out, s.colour, 2.f * s.radius, s.opacity);
    }
    return out + "</g>\n</svg>\n";
}

std::string strokeSvgPath(const std::string& dir, int frameIndex) {
    char name[32];
    std::snprintf(name, sizeof name, "/strokes_%05d.svg", frameIndex);
    return dir + name;
}

}  // namespace impasto
