#include "io/media/media_formats.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <memory>
#include <set>
#include <system_error>
#include <vector>

#include <OpenImageIO/imageio.h>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <unistd.h>

#include "base/error.hpp"
#include "io/atomic_file.hpp"
#include "io/muted_stderr.hpp"

namespace impasto::media {
namespace fs = std::filesystem;

namespace {

// Formats OpenImageIO lists that are not still images for us: videos belong to the OpenCV/FFmpeg path,
// the others are volumes or pseudo-devices.
bool isExcludedFormat(const std::string& formatName) {
    return formatName == "ffmpeg" || formatName == "null" || formatName == "openvdb" || formatName == "term";
}

std::string lowercase(std::string s) {
    std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    return s;
}

// OpenImageIO reasons can span lines; our contract is one line per failure.
std::string oneLine(const std::string& reason) {
    std::string joined;
    size_t start = 0;
    while (start <= reason.size()) {
        size_t end = reason.find('\n', start);
        if (end == std::string::npos) end = reason.size();
        const std::string line = reason.substr(start, end - start);
        if (!line.empty()) joined += (joined.empty() ? "" : "; ") + line;
        start = end + 1;
    }
    return joined.empty() ? std::string("unknown OpenImageIO error") : joined;
}

float srgbToLinear(float c) {
    return c <= 0.04045f ? c / 12.92f : std::pow((c + 0.055f) / 1.055f, 2.4f);
}

float linearToSrgb(float c) {
    c = std::clamp(c, 0.f, 1.f);
    return c <= 0.0031308f ? c * 12.92f : 1.055f * std::pow(c, 1.f / 2.4f) - 0.055f;
}

// linearToSrgb without the clamp at white: the curve goes on above 1, and srgbToLinear (unbounded above)
// undoes it, so a float image's highlights keep their order and their values through a painting.
float linearToSrgbWide(float c) {
    c = std::max(c, 0.f);
    return c <= 0.0031308f ? c * 12.92f : 1.055f * std::pow(c, 1.f / 2.4f) - 0.055f;
}

uint8_t toByte(float encoded) { return uint8_t(std::lround(std::clamp(encoded, 0.f, 1.f) * 255.f)); }

// Whether the numbers in the file are linear light. A declared colour space wins; otherwise float and
// half data is linear (the EXR convention) and integer data is sRGB-encoded (the PNG/JPEG convention).
bool holdsLinearLight(const OIIO::ImageSpec& spec) {
    const std::string declared = lowercase(spec.get_string_attribute("oiio:ColorSpace"));
    // OpenImageIO and OCIO spell linear spaces "Linear", "scene_linear", "lin_rec709", "ACEScg" ...
    if (declared.find("linear") != std::string::npos || declared.starts_with("lin_") || declared == "acescg")
        return true;
    if (!declared.empty()) return false;
    const auto base = OIIO::TypeDesc::BASETYPE(spec.format.basetype);
    return base == OIIO::TypeDesc::FLOAT || base == OIIO::TypeDesc::HALF || base == OIIO::TypeDesc::DOUBLE;
}

// Which file channels make R, G, B. Grey files repeat their one channel; raw CMYK is flagged for conversion.
struct ChannelMap {
    std::array<int, 3> rgb{0, 0, 0};
    int black = -1;  // K channel index when the data is CMYK
    bool cmyk = false;
    int alpha = -1;
};

int findChannel(const std::vector<std::string>& names, const char* wanted) {
    const std::string w = lowercase(wanted);
    for (size_t i = 0; i < names.size(); ++i) {
        const std::string n = lowercase(names[i]);
        // Layered EXRs name channels "layer.R"; the first layer that has one wins.
        if (n == w || (n.size() > w.size() && n.ends_with("." + w))) return int(i);
    }
    return -1;
}

ChannelMap mapChannels(const OIIO::ImageSpec& spec, const std::string& path) {
    ChannelMap map;
    map.alpha = spec.alpha_channel;
    const auto& names = spec.channelnames;
    const int c = findChannel(names, "C"), m = findChannel(names, "M"), y = findChannel(names, "Y"),
              k = findChannel(names, "K");
    if (c >= 0 && m >= 0 && y >= 0 && k >= 0) {
        map.cmyk = true;
        map.rgb = {c, m, y};
        map.black = k;
        return map;
    }
    const int r = findChannel(names, "R"), g = findChannel(names, "G"), b = findChannel(names, "B");
    if (r >= 0 && g >= 0 && b >= 0) {
        map.rgb = {r, g, b};
        return map;
    }
    std::vector<int> colour;
    for (int i = 0; i < spec.nchannels; ++i)
        if (i != map.alpha) colour.push_back(i);
    if (colour.empty()) throw Error("cannot read '" + path + "': the image has no colour channels");
    if (colour.size() >= 3)
        map.rgb = {colour[0], colour[1], colour[2]};
    else
        map.rgb = {colour[0], colour[0], colour[0]};
    return map;
}

// EXIF orientation 1-8: how to turn the stored pixels into what the camera saw.
cv::Mat applyOrientation(cv::Mat img, int orientation) {
    cv::Mat out;
    switch (orientation) {
        case 2: cv::flip(img, out, 1); return out;
        case 3: cv::rotate(img, out, cv::ROTATE_180); return out;
        case 4: cv::flip(img, out, 0); return out;
        case 5: cv::transpose(img, out); return out;
        case 6: cv::rotate(img, out, cv::ROTATE_90_CLOCKWISE); return out;
        case 7: cv::transpose(img, out); cv::rotate(out, out, cv::ROTATE_180); return out;
        case 8: cv::rotate(img, out, cv::ROTATE_90_COUNTERCLOCKWISE); return out;
        default: return img;
    }
}

// Larger than any real photograph; stops a corrupt header from asking for tens of gigabytes.
constexpr int64_t kMaxPixels = int64_t(1) << 28;

}  // namespace

namespace {

// More than 8 bits per channel: 16- or 32-bit integers, half, float or double.
bool holdsWideData(const OIIO::ImageSpec& spec) { return spec.format.size() > 1; }

// The file's pixels as RGB, in readImageRgb8's encoding (see image_io.hpp): CV_8UC3, or with kWide
// CV_32FC3 on 0..255 where linear light above white goes on along the sRGB curve past 255.
// onlyWide: an empty Mat, read no further, when the file holds 8 bits per channel or fewer.
template <bool kWide>
cv::Mat readRgb(const std::string& path, bool onlyWide) {
    auto failure = [&](const std::string& why) { return Error("cannot read '" + path + "': " + why); };

    // Ask for straight alpha where the format stores it, so compositing can happen in linear light.
    OIIO::ImageSpec config;
    config.attribute("oiio:UnassociatedAlpha", 1);
    auto in = OIIO::ImageInput::open(path, &config);
    if (!in) throw failure(oneLine(OIIO::geterror()));

    const OIIO::ImageSpec spec = in->spec();
    if (onlyWide && !holdsWideData(spec)) return {};
    if (spec.width <= 0 || spec.height <= 0 || spec.nchannels <= 0) throw failure("the image has zero size");
    if (int64_t(spec.width) * spec.height > kMaxPixels)
        throw failure("the image is too large (" + std::to_string(spec.width) + "x" +
                      std::to_string(spec.height) + ")");
    if (spec.deep) throw failure("deep images are not supported");

    const int nc = spec.nchannels;
    std::vector<float> data(size_t(spec.width) * spec.height * nc);
    // A truncated JPEG still "succeeds" (libjpeg pads it with grey) but leaves an error behind.
    bool ok;
    {
        MutedStderr quiet;  // libpng prints its own "libpng error: ..." lines; our error says it in one
        ok = in->read_image(0, 0, 0, nc, OIIO::TypeDesc::FLOAT, data.data()) && !in->has_error();
    }
    if (!ok) throw failure(oneLine(in->geterror()));
    in->close();

    const ChannelMap map = mapChannels(spec, path);
    const bool linear = holdsLinearLight(spec);
    const bool straightAlpha = spec.get_int_attribute("oiio:UnassociatedAlpha", 0) != 0;

    cv::Mat rgb(spec.height, spec.width, kWide ? CV_32FC3 : CV_8UC3);
    const size_t count = size_t(spec.width) * spec.height;
    const auto encode = [](float c) { return kWide ? linearToSrgbWide(c) : linearToSrgb(c); };
    for (size_t i = 0; i < count; ++i) {
        const float* px = &data[i * nc];
        std::array<float, 3> c{px[map.rgb[0]], px[map.rgb[1]], px[map.rgb[2]]};
        if (map.cmyk) {
            const float keep = 1.f - std::clamp(px[map.black], 0.f, 1.f);
            for (float& v : c) v = (1.f - std::clamp(v, 0.f, 1.f)) * keep;
        }
        const float a = map.alpha >= 0 ? std::clamp(px[map.alpha], 0.f, 1.f) : 1.f;
        for (int ch = 0; ch < 3; ++ch) {
            float v = c[size_t(ch)];
            if (map.alpha < 0) {
                v = linear ? encode(v) : v;
            } else if (linear) {
                // Over white in linear light; premultiplied data already carries the factor a.
                v = encode((straightAlpha ? v * a : v) + (1.f - a));
            } else if (straightAlpha) {
                v = encode(srgbToLinear(std::clamp(v, 0.f, 1.f)) * a + (1.f - a));
            } else {
                // Premultiplied sRGB-encoded integers: blending in their own encoding is what the file implies.
                v = v + (1.f - a);
            }
            if constexpr (kWide)
                rgb.ptr<cv::Vec3f>()[i][ch] = std::max(v, 0.f) * 255.f;
            else
                rgb.ptr<cv::Vec3b>()[i][ch] = toByte(v);
        }
    }
    return applyOrientation(rgb, spec.get_int_attribute("Orientation", 1));
}

}  // namespace

cv::Mat readImageRgb8(const std::string& path) { return readRgb<false>(path, false); }

cv::Mat readImageWide(const std::string& path) { return readRgb<true>(path, true); }

void checkImageOutputFormat(const std::string& path) {
    auto out = OIIO::ImageOutput::create(path);
    if (!out || isExcludedFormat(out->format_name())) {
        OIIO::geterror();  // clear the thread's pending message so it does not leak into a later report
        throw UsageError("unknown output format '" + fs::path(path).extension().string() + "' for '" + path + "'");
    }
}

namespace {

// Where an image goes: the format's writer, the pixels as it takes them (alpha dropped where it has
// none) and its spec, float formats in half or float, the others in `integers`.
struct ImageTarget {
    std::unique_ptr<OIIO::ImageOutput> out;
    cv::Mat pixels;
    bool floatFormat = false, hasAlpha = false;
    OIIO::ImageSpec spec;
};

ImageTarget imageTarget(const std::string& path, const cv::Mat& image, OIIO::TypeDesc integers) {
    ImageTarget t;
    t.out = OIIO::ImageOutput::create(path);
    t.pixels = image.isContinuous() ? image : image.clone();
    if (t.pixels.channels() == 4 && !t.out->supports("alpha")) cv::cvtColor(t.pixels, t.pixels, cv::COLOR_RGBA2RGB);
    t.hasAlpha = t.pixels.channels() == 4;
    const std::string format = t.out->format_name();
    t.floatFormat = format == "openexr" || format == "hdr";
    t.spec = OIIO::ImageSpec(t.pixels.cols, t.pixels.rows, t.pixels.channels(),
                             t.floatFormat ? (format == "hdr" ? OIIO::TypeDesc::FLOAT : OIIO::TypeDesc::HALF) : integers);
    if (t.hasAlpha) {
        t.spec.alpha_channel = 3;
        // Our values carry straight alpha; without this the PNG/TIFF writers would divide them by alpha.
        if (!t.floatFormat) t.spec.attribute("oiio:UnassociatedAlpha", 1);
    }
    return t;
}

// Writes `data` (of `type`) to a temporary beside `path`, renamed when complete.
void writeTarget(ImageTarget& t, const std::string& path, OIIO::TypeDesc type, const void* data) {
    AtomicFile file(path);
    auto fail = [&](const std::string& why) {
        t.out.reset();  // close the handle before the temporary is removed
        file.discard();
        return Error("cannot write '" + path + "': " + oneLine(why));
    };
    if (!t.out->open(file.tempPath(), t.spec)) throw fail(t.out->geterror());
    if (!t.out->write_image(type, data)) throw fail(t.out->geterror());
    if (!t.out->close()) throw fail(t.out->geterror());
    t.out.reset();
    file.commit();
}

}  // namespace

void writeImageAtomic(const std::string& path, const cv::Mat& image) {
    ImageTarget t = imageTarget(path, image, OIIO::TypeDesc::UINT8);
    const int nc = t.pixels.channels();
    if (t.out->format_name() == std::string("jpeg")) {
        t.spec.attribute("Compression", "jpeg:92");
        t.spec.attribute("CompressionQuality", 92);
    }
    if (!t.floatFormat) return writeTarget(t, path, OIIO::TypeDesc::UINT8, t.pixels.ptr<uint8_t>());
    // Float formats mean linear light to every reader (ours included), so the bytes are decoded first.
    std::array<float, 256> decode{};
    for (int i = 0; i < 256; ++i) decode[size_t(i)] = srgbToLinear(float(i) / 255.f);
    const size_t count = size_t(t.pixels.total());
    const uint8_t* src = t.pixels.ptr<uint8_t>();
    std::vector<float> linear(count * nc);
    for (size_t i = 0; i < count; ++i) {
        const float a = t.hasAlpha ? float(src[i * nc + 3]) / 255.f : 1.f;
        for (int ch = 0; ch < nc; ++ch) {
            const uint8_t v = src[i * nc + ch];
            // EXR stores premultiplied colour.
            linear[i * nc + ch] = (t.hasAlpha && ch == 3) ? a : decode[v] * a;
        }
    }
    writeTarget(t, path, OIIO::TypeDesc::FLOAT, linear.data());
}

void writeWideImageAtomic(const std::string& path, const cv::Mat& image) {
    // Float formats get linear light, the inverse of readImageWide (highlights above white included);
    // the others 16-bit integers of the encoded colour, clamped to white.
    ImageTarget t = imageTarget(path, image, OIIO::TypeDesc::UINT16);
    const int nc = t.pixels.channels();
    const size_t count = size_t(t.pixels.total());
    const float* src = t.pixels.ptr<float>();
    if (t.floatFormat) {
        std::vector<float> linear(count * nc);
        for (size_t i = 0; i < count; ++i) {
            const float a = t.hasAlpha ? std::clamp(src[i * nc + 3], 0.f, 1.f) : 1.f;
            for (int ch = 0; ch < nc; ++ch)
                linear[i * nc + ch] =
                    (t.hasAlpha && ch == 3) ? a : srgbToLinear(std::max(src[i * nc + ch], 0.f)) * a;  // premultiplied
        }
        return writeTarget(t, path, OIIO::TypeDesc::FLOAT, linear.data());
    }
    std::vector<uint16_t> words(count * nc);
    for (size_t i = 0; i < count * nc; ++i) words[i] = uint16_t(std::lround(std::clamp(src[i], 0.f, 1.f) * 65535.f));
    writeTarget(t, path, OIIO::TypeDesc::UINT16, words.data());
}

bool isImageFile(const std::string& path) {
    std::unique_ptr<OIIO::ImageInput> in;
    {
        MutedStderr quiet;  // format probes of a file that is none of theirs may print
        in = OIIO::ImageInput::open(path);
    }
    if (!in) {
        OIIO::geterror();  // clear the thread's pending message so it does not leak into a later report
        return false;
    }
    return !isExcludedFormat(in->format_name());
}

bool isImagePath(const std::string& path) {
    // "png:png;tiff:tif,tiff;..." parsed once: the extensions of every still-image reader.
    static const std::set<std::string> extensions = [] {
        std::set<std::string> result;
        const std::string list = OIIO::get_string_attribute("extension_list");
        size_t start = 0;
        while (start < list.size()) {
            size_t end = list.find(';', start);
            if (end == std::string::npos) end = list.size();
            const std::string entry = list.substr(start, end - start);
            const size_t colon = entry.find(':');
            if (colon != std::string::npos && !isExcludedFormat(entry.substr(0, colon))) {
                size_t e = colon + 1;
                while (e <= entry.size()) {
                    size_t comma = entry.find(',', e);
                    if (comma == std::string::npos) comma = entry.size();
                    if (comma > e) result.insert(lowercase(entry.substr(e, comma - e)));
                    e = comma + 1;
                }
            }
            start = end + 1;
        }
        return result;
    }();
    std::string ext = fs::path(path).extension().string();
    if (ext.size() < 2) return false;
    return extensions.count(lowercase(ext.substr(1))) > 0;
}

}  // namespace impasto::media
