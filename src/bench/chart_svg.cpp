#include "bench/chart_svg.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <sstream>

#include "base/error.hpp"

namespace impasto {
namespace {

// Tableau 10: distinct hues that stay apart for the common forms of colour blindness better than a rainbow.
const char* const kPalette[] = {"#4e79a7", "#f28e2b", "#e15759", "#76b7b2", "#59a14f",
                                "#edc948", "#b07aa1", "#ff9da7", "#9c755f", "#bab0ac"};
constexpr int kPaletteSize = int(sizeof kPalette / sizeof kPalette[0]);

std::string colourFor(int index) {
    if (index < kPaletteSize) return kPalette[index];
    // Past the palette: the golden angle spreads further hues as far from each other as they can be.
    char buf[32];
    std::snprintf(buf, sizeof buf, "hsl(%d,55%%,50%%)", int(std::fmod(index * 137.508, 360.0)));
    return buf;
}

// There is no font metrics here; 12px sans-serif averages about 7px per character, enough for layout.
constexpr double kCharWidth = 7.0;

// Short human numbers: 6300, 57.4, 3.25, 0.042.
std::string formatValue(double v) {
    char buf[32];
    const double a = std::fabs(v);
    if (a >= 100 || a == 0) std::snprintf(buf, sizeof buf, "%.0f", v);
    else if (a >= 10) std::snprintf(buf, sizeof buf, "%.1f", v);
    else if (a >= 0.1) std::snprintf(buf, sizeof buf, "%.2f", v);
    else std::snprintf(buf, sizeof buf, "%.3g", v);
    return buf;
}

// A tick step of 1, 2 or 5 times a power of ten giving at most about `maxTicks` intervals up to `maxValue`.
double niceStep(double maxValue, int maxTicks) {
    const double raw = maxValue / maxTicks;
    const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
    for (double m : {1.0, 2.0, 5.0})
        if (m * magnitude >= raw) return m * magnitude;
    return 10.0 * magnitude;
}

// Tick labels carry as many decimals as the step needs: 0 20 40, or 0 0.2 0.4.
std::string formatTick(double v, double step) {
    const int decimals = std::max(0, int(-std::floor(std::log10(step) + 1e-9)));
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
    return buf;
}

// A label longer than maxChars is cut (at a UTF-8 character boundary) and ends in an ellipsis.
std::string fitLabel(const std::string& label, size_t maxChars) {
    if (label.size() <= maxChars) return label;
    size_t cut = maxChars - 1;
    while (cut > 0 && (static_cast<unsigned char>(label[cut]) & 0xC0) == 0x80) --cut;
    return label.substr(0, cut) + "\u2026";
}

std::string num(double v) {  // coordinates: one decimal is plenty
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.1f", v);
    return buf;
}

}  // namespace

std::string escapeXml(const std::string& text) {
    std::string out;
    out.reserve(text.size());
    for (char c : text) {
        switch (c) {
            case '&': out += "&amp;"; break;
            case '<': out += "&lt;"; break;
            case '>': out += "&gt;"; break;
            case '"': out += "&quot;"; break;
            case '\'': out += "&apos;"; break;
            default: out += c;
        }
    }
    return out;
}

std::string stackedBarSvg(const std::string& title, const std::string& unit, const std::vector<ChartBar>& bars) {
    if (bars.empty()) throw Error("chart '" + title + "': no bars to draw");

    // Stage colours by first appearance; totals; the longest label.
    std::vector<std::string> stageOrder;
    std::map<std::string, std::string> colourOf;
    std::vector<double> totals;
    constexpr size_t kMaxLabelChars = 36;
    size_t longestLabel = 0;
    for (const ChartBar& bar : bars) {
        double total = 0;
        for (const auto& [stage, value] : bar.stages) {
            if (!std::isfinite(value) || value < 0)
                throw Error("chart '" + title + "': stage '" + stage + "' of '" + bar.label +
                            "' has value " + std::to_string(value) + "; values must be finite and >= 0");
            if (!colourOf.count(stage)) {
                colourOf[stage] = colourFor(int(stageOrder.size()));
                stageOrder.push_back(stage);
            }
            total += value;
        }
        totals.push_back(total);
        longestLabel = std::max(longestLabel, std::min(kMaxLabelChars, bar.label.size()));
    }
    const double maxTotal = *std::max_element(totals.begin(), totals.end());
    const double step = maxTotal > 0 ? niceStep(maxTotal, 6) : 1.0;
    const double axisMax = maxTotal > 0 ? std::ceil(maxTotal / step - 1e-9) * step : 1.0;

    // Layout, in pixels: title, legend rows, bars, axis.
    const double width = 820, margin = 16;
    const double labelW = 12 + kCharWidth * double(longestLabel);
    const double totalW = 12 + kCharWidth * (formatValue(maxTotal).size() + 1 + unit.size());
    const double plotX = margin + labelW, plotW = std::max(200.0, width - plotX - totalW - margin);
    const double barH = 22, barGap = 10, legendRowH = 20;

    // The legend flows left to right and wraps.
    struct Key { double x, y; const std::string* stage; };
    std::vector<Key> keys;
    double kx = margin, ky = 44;
    for (const std::string& stage : stageOrder) {
        const double w = 14 + 6 + kCharWidth * double(stage.size()) + 18;
        if (kx + w > width - margin && kx > margin) { kx = margin; ky += legendRowH; }
        keys.push_back({kx, ky, &stage});
        kx += w;
    }
    const double barsTop = ky + legendRowH + 12;
    const double barsBottom = barsTop + double(bars.size()) * (barH + barGap) - barGap;
    const double height = barsBottom + 48;
    const auto xOf = [&](double v) { return plotX + plotW * v / axisMax; };

    std::ostringstream svg;
    svg << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << num(width) << "\" height=\"" << num(height)
        << "\" viewBox=\"0 0 " << num(width) << ' ' << num(height)
        << "\" font-family=\"sans-serif\" font-size=\"12\">\n";
    svg << "<rect class=\"bg\" width=\"100%\" height=\"100%\" fill=\"#ffffff\"/>\n";
    svg << "<text x=\"" << num(margin) << "\" y=\"24\" font-size=\"16\" font-weight=\"bold\">" << escapeXml(title)
        << "</text>\n";

    for (const Key& k : keys) {
        svg << "<rect class=\"key\" x=\"" << num(k.x) << "\" y=\"" << num(k.y - 10)
            << "\" width=\"14\" height=\"14\" fill=\"" << colourOf[*k.stage] << "\"/>"
            << "<text class=\"key\" x=\"" << num(k.x + 20) << "\" y=\"" << num(k.y + 1) << "\">" << escapeXml(*k.stage)
            << "</text>\n";
    }

    // Grid lines and ticks first, so the bars lie over them.
    const int tickCount = int(std::lround(axisMax / step));
    for (int i = 0; i <= tickCount; ++i) {
        const double t = i * step, x = xOf(t);
        svg << "<line x1=\"" << num(x) << "\" y1=\"" << num(barsTop - 4) << "\" x2=\"" << num(x) << "\" y2=\""
            << num(barsBottom + 4) << "\" stroke=\"#e0e0e0\"/>"
            << "<line x1=\"" << num(x) << "\" y1=\"" << num(barsBottom + 4) << "\" x2=\"" << num(x) << "\" y2=\""
            << num(barsBottom + 9) << "\" stroke=\"#333\"/>"
            << "<text class=\"tick\" x=\"" << num(x) << "\" y=\"" << num(barsBottom + 22)
            << "\" text-anchor=\"middle\">" << formatTick(t, step) << "</text>\n";
    }
    svg << "<line x1=\"" << num(plotX) << "\" y1=\"" << num(barsBottom + 4) << "\" x2=\"" << num(plotX + plotW)
        << "\" y2=\"" << num(barsBottom + 4) << "\" stroke=\"#333\"/>\n";
    svg << "<text class=\"unit\" x=\"" << num(plotX + plotW / 2) << "\" y=\"" << num(barsBottom + 40)
        << "\" text-anchor=\"middle\">" << escapeXml(unit) << "</text>\n";

    for (size_t b = 0; b < bars.size(); ++b) {
        const double y = barsTop + double(b) * (barH + barGap);
        svg << "<text class=\"label\" x=\"" << num(plotX - 8) << "\" y=\"" << num(y + barH / 2 + 4)
            << "\" text-anchor=\"end\">" << escapeXml(fitLabel(bars[b].label, kMaxLabelChars)) << "</text>\n";
        double at = 0;
        for (const auto& [stage, value] : bars[b].stages) {
            svg << "<rect class=\"seg\" x=\"" << num(xOf(at)) << "\" y=\"" << num(y) << "\" width=\""
                << num(xOf(at + value) - xOf(at)) << "\" height=\"" << num(barH) << "\" fill=\"" << colourOf[stage]
                << "\"><title>" << escapeXml(stage) << ": " << formatValue(value) << ' ' << escapeXml(unit)
                << "</title></rect>\n";
            at += value;
        }
        svg << "<text class=\"total\" x=\"" << num(xOf(at) + 6) << "\" y=\"" << num(y + barH / 2 + 4) << "\">"
            << formatValue(totals[b]) << ' ' << escapeXml(unit) << "</text>\n";
    }
    svg << "</svg>\n";
    return svg.str();
}

}  // namespace impasto
