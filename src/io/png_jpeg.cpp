#include "io/png_jpeg.hpp"

#include <cerrno>
#include <cmath>
#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <memory>
#include <vector>

#include <jpeglib.h>
#include <png.h>

#include "base/error.hpp"

namespace impasto {
namespace {

const unsigned char kPng[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
const unsigned char kJpeg[3] = {0xFF, 0xD8, 0xFF};

// As readImageRgb8's bound: a larger header is OpenImageIO's to refuse, in its words.
constexpr int64_t kMaxPixels = int64_t(1) << 28;

struct FileCloser {
    void operator()(FILE* f) const { std::fclose(f); }
};
using File = std::unique_ptr<FILE, FileCloser>;

bool hasSignature(FILE* f, const unsigned char* signature, size_t n) {
    unsigned char head[8] = {};
    const size_t got = std::fread(head, 1, n, f);
    std::rewind(f);
    return got == n && std::memcmp(head, signature, n) == 0;
}

// libpng and libjpeg report errors by longjmp; the readers decline a file on any error or warning, so
// OpenImageIO reads it again and says what is wrong in its words.
void pngError(png_structp png, png_const_charp) { std::longjmp(png_jmpbuf(png), 1); }
void pngWarning(png_structp, png_const_charp) {}

std::optional<cv::Mat> readPng(FILE* f) {
    png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, nullptr, pngError, pngWarning);
    if (!png) return std::nullopt;
    png_infop info = png_create_info_struct(png);
    // What the decoding fills lives on the heap: locals changed after setjmp are undefined after the jump.
    struct Decoded {
        cv::Mat rgb;
        std::vector<png_bytep> rows;
    };
    const auto out = std::make_unique<Decoded>();
    if (!info || setjmp(png_jmpbuf(png))) {
        png_destroy_read_struct(&png, info ? &info : nullptr, nullptr);
        return std::nullopt;
    }
    png_init_io(png, f);
    png_read_info(png, info);
    const png_uint_32 width = png_get_image_width(png, info), height = png_get_image_height(png, info);
    const int depth = png_get_bit_depth(png, info), type = png_get_color_type(png, info);
    double gamma = 0.0;
    // OpenImageIO calls a file of gamma 1 linear light; other gammas and sRGB are taken as encoded.
    const bool linearGamma = png_get_gAMA(png, info, &gamma) && std::abs(gamma - 1.0) < 0.01;
    const bool plain = type == PNG_COLOR_TYPE_RGB || type == PNG_COLOR_TYPE_PALETTE ||
                       (type == PNG_COLOR_TYPE_GRAY && depth == 8);
    if (!plain || depth > 8 || linearGamma || png_get_valid(png, info, PNG_INFO_tRNS) || width == 0 || height == 0 ||
        int64_t(width) * int64_t(height) > kMaxPixels) {
        png_destroy_read_struct(&png, &info, nullptr);
        return std::nullopt;
    }
    if (type == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(png);
    if (type == PNG_COLOR_TYPE_GRAY) png_set_gray_to_rgb(png);
    png_set_interlace_handling(png);
    png_read_update_info(png, info);
    out->rgb.create(int(height), int(width), CV_8UC3);
    out->rows.resize(height);
    for (png_uint_32 y = 0; y < height; ++y) out->rows[y] = out->rgb.ptr<png_byte>(int(y));
    png_read_image(png, out->rows.data());
    png_read_end(png, nullptr);
    png_destroy_read_struct(&png, &info, nullptr);
    return out->rgb;
}

struct JpegError {
    jpeg_error_mgr mgr;
    std::jmp_buf jump;
};

void jpegError(j_common_ptr cinfo) { std::longjmp(reinterpret_cast<JpegError*>(cinfo->err)->jump, 1); }
// A warning (corrupt data, a premature end) is a damaged file: decline it.
void jpegMessage(j_common_ptr cinfo, int level) {
    if (level < 0) std::longjmp(reinterpret_cast<JpegError*>(cinfo->err)->jump, 1);
}

// The EXIF orientation in an APP1 marker, 1 when there is none.
int exifOrientation(const jpeg_saved_marker_ptr markers) {
    for (jpeg_saved_marker_ptr m = markers; m; m = m->next) {
        if (m->marker != JPEG_APP0 + 1 || m->data_length < 14 || std::memcmp(m->data, "Exif\0\0", 6) != 0) continue;
        const JOCTET* tiff = m->data + 6;
        const size_t size = m->data_length - 6;
        const bool little = tiff[0] == 'I';
        auto u16 = [&](size_t at) {
            return at + 2 > size ? 0u : little ? unsigned(tiff[at] | tiff[at + 1] << 8) : unsigned(tiff[at] << 8 | tiff[at + 1]);
        };
        auto u32 = [&](size_t at) { return little ? u16(at) | u16(at + 2) << 16 : u16(at) << 16 | u16(at + 2); };
        const size_t ifd = u32(4);
        const unsigned entries = u16(ifd);
        for (unsigned e = 0; e < entries; ++e) {
            const size_t entry = ifd + 2 + 12 * size_t(e);
            if (u16(entry) == 0x0112) return int(u16(entry + 8));
        }
        return 1;
    }
    return 1;
}

std::optional<cv::Mat> readJpeg(FILE* f) {
    jpeg_decompress_struct cinfo{};
    JpegError err{};
    cinfo.err = jpeg_std_error(&err.mgr);
    err.mgr.error_exit = jpegError;
    err.mgr.emit_message = jpegMessage;
    const auto rgb = std::make_unique<cv::Mat>();  // on the heap, as readPng's
    if (setjmp(err.jump)) {
        jpeg_destroy_decompress(&cinfo);
        return std::nullopt;
    }
    jpeg_create_decompress(&cinfo);
    jpeg_stdio_src(&cinfo, f);
    jpeg_save_markers(&cinfo, JPEG_APP0 + 1, 0xFFFF);
    jpeg_read_header(&cinfo, TRUE);
    const bool colour = cinfo.num_components == 3 && cinfo.jpeg_color_space == JCS_YCbCr;
    const bool grey = cinfo.num_components == 1;
    if ((!colour && !grey) || exifOrientation(cinfo.marker_list) != 1 ||
        int64_t(cinfo.image_width) * int64_t(cinfo.image_height) > kMaxPixels) {
        jpeg_destroy_decompress(&cinfo);
        return std::nullopt;
    }
    cinfo.out_color_space = JCS_RGB;
    jpeg_start_decompress(&cinfo);
    rgb->create(int(cinfo.output_height), int(cinfo.output_width), CV_8UC3);
    while (cinfo.output_scanline < cinfo.output_height) {
        JSAMPROW row = rgb->ptr<JSAMPLE>(int(cinfo.output_scanline));
        jpeg_read_scanlines(&cinfo, &row, 1);
    }
    jpeg_finish_decompress(&cinfo);
    jpeg_destroy_decompress(&cinfo);
    return *rgb;
}

}  // namespace

std::optional<cv::Mat> readPngOrJpegRgb8(const std::string& path) {
    File f(std::fopen(path.c_str(), "rb"));
    if (!f) return std::nullopt;
    if (hasSignature(f.get(), kPng, 8)) return readPng(f.get());
    if (hasSignature(f.get(), kJpeg, 3)) return readJpeg(f.get());
    return std::nullopt;
}

bool hasPngOrJpegSignature(const std::string& path) {
    File f(std::fopen(path.c_str(), "rb"));
    return f && (hasSignature(f.get(), kPng, 8) || hasSignature(f.get(), kJpeg, 3));
}

cv::Mat readPngChannels(const std::string& path) {
    auto failure = [&](const std::string& why) { return Error("cannot read '" + path + "': " + why); };
    File f(std::fopen(path.c_str(), "rb"));
    if (!f) throw failure(std::strerror(errno));
    if (!hasSignature(f.get(), kPng, 8)) throw failure("not a PNG file");
    png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, nullptr, pngError, pngWarning);
    png_infop info = png ? png_create_info_struct(png) : nullptr;
    // On the heap: locals changed after setjmp are undefined after the jump.
    struct Decoded {
        cv::Mat pixels;
        std::vector<png_bytep> rows;
    };
    const auto out = std::make_unique<Decoded>();
    if (!png || !info || setjmp(png_jmpbuf(png))) {
        png_destroy_read_struct(&png, info ? &info : nullptr, nullptr);
        throw failure("damaged or truncated PNG");
    }
    png_init_io(png, f.get());
    png_read_info(png, info);
    const png_uint_32 width = png_get_image_width(png, info), height = png_get_image_height(png, info);
    if (width == 0 || height == 0 || int64_t(width) * int64_t(height) > kMaxPixels) {
        png_destroy_read_struct(&png, &info, nullptr);
        throw failure("an image of " + std::to_string(width) + "x" + std::to_string(height) + " pixels");
    }
    const int type = png_get_color_type(png, info);
    if (type == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(png);
    if (png_get_valid(png, info, PNG_INFO_tRNS)) png_set_tRNS_to_alpha(png);
    if (png_get_bit_depth(png, info) < 8) png_set_expand(png);
    png_set_strip_16(png);
    png_set_interlace_handling(png);
    png_read_update_info(png, info);
    const int channels = png_get_channels(png, info);
    out->pixels.create(int(height), int(width), CV_8UC(channels));
    out->rows.resize(height);
    for (png_uint_32 y = 0; y < height; ++y) out->rows[y] = out->pixels.ptr<png_byte>(int(y));
    png_read_image(png, out->rows.data());
    png_read_end(png, nullptr);
    png_destroy_read_struct(&png, &info, nullptr);
    return out->pixels;
}

int pngOrJpegBitDepth(const std::string& path) {
    File f(std::fopen(path.c_str(), "rb"));
    if (!f) return 0;
    if (hasSignature(f.get(), kJpeg, 3)) return 8;
    // The signature, then the IHDR chunk: length, "IHDR", width, height, bit depth.
    unsigned char head[25];
    if (std::fseek(f.get(), 0, SEEK_SET) != 0 || std::fread(head, 1, sizeof head, f.get()) != sizeof head) return 0;
    if (std::memcmp(head, kPng, 8) != 0 || std::memcmp(head + 12, "IHDR", 4) != 0) return 0;
    return head[24];
}

void writePng8(const std::string& path, const cv::Mat& image, const std::string& shownPath) {
    auto failure = [&](const std::string& why) { return Error("cannot write '" + shownPath + "': " + why); };
    if (image.depth() != CV_8U || (image.channels() != 1 && image.channels() != 3 && image.channels() != 4))
        throw failure("expected an 8-bit grey, RGB or RGBA image");
    File f(std::fopen(path.c_str(), "wb"));
    if (!f) throw failure(std::strerror(errno));
    png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, pngError, pngWarning);
    png_infop info = png ? png_create_info_struct(png) : nullptr;
    std::vector<png_bytep> rows(size_t(image.rows));
    if (!png || !info || setjmp(png_jmpbuf(png))) {
        png_destroy_write_struct(&png, info ? &info : nullptr);
        throw failure("libpng could not encode the image");
    }
    png_init_io(png, f.get());
    const int type = image.channels() == 1 ? PNG_COLOR_TYPE_GRAY
                     : image.channels() == 3 ? PNG_COLOR_TYPE_RGB
                                             : PNG_COLOR_TYPE_RGB_ALPHA;
    png_set_IHDR(png, info, png_uint_32(image.cols), png_uint_32(image.rows), 8, type, PNG_INTERLACE_NONE,
                 PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    // A painting's strokes leave zlib few long repeats to find: level 2 with the Paeth filter alone
    // gives up a little size to save most of the write, which at level 6 is the largest part of what a
    // still costs outside its stages (bench/README.md, still_overhead.sh).
    png_set_compression_level(png, 2);
    png_set_filter(png, PNG_FILTER_TYPE_BASE, PNG_FILTER_PAETH);
    png_write_info(png, info);
    for (int y = 0; y < image.rows; ++y) rows[size_t(y)] = const_cast<png_bytep>(image.ptr<png_byte>(y));
    png_write_image(png, rows.data());
    png_write_end(png, nullptr);
    png_destroy_write_struct(&png, &info);
    if (std::fflush(f.get()) != 0 || std::ferror(f.get())) throw failure(std::strerror(errno));
}

}  // namespace impasto
