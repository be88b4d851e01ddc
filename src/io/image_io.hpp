// Still images in and out through OpenImageIO, as 8-bit RGB in memory (RGB order, not OpenCV's BGR), and
// for files of more than 8 bits also as float RGB, read and written at their depth.
#pragma once

#include <string>

#include <opencv2/core/mat.hpp>

namespace impasto {

// Reads any format OpenImageIO knows into CV_8UC3, RGB order. How the file's data becomes sRGB bytes:
// - 8/16-bit integer data is taken as already sRGB-encoded and rounded to 8 bits;
// - half/float data is linear light (unless the file declares sRGB): encoded with the sRGB curve, clamped;
// - grey is replicated into R, G, B; CMYK (when the reader leaves it raw) becomes RGB = (1-C)(1-K) ...;
// - alpha is composited over white, so transparent areas look like blank paper rather than black;
// - the EXIF orientation is applied, so photos come out the way a viewer shows them.
// Throws impasto::Error "cannot read 'path': <reason>" (missing, empty, truncated, zero-size, unknown format).
cv::Mat readImageRgb8(const std::string& path);

// Writes CV_8UC1 (grey), CV_8UC3 (RGB) or CV_8UC4 (RGBA); the format follows the extension. Goes through a
// temporary file in the same folder and a rename, so a failure leaves any existing file at path untouched.
// JPEG: quality 92, alpha dropped. Float formats (EXR, HDR) get linear light, the inverse of readImageRgb8.
void writeImageAtomic(const std::string& path, const cv::Mat& image);

// The file at its depth when it holds more than 8 bits per channel (16-bit integers, half or float), as
// CV_32FC3 RGB on 0..255: readImageRgb8's encoding before its rounding and clamping, linear light above
// white going on along the sRGB curve past 255 (1.0 in an EXR: 255; 4.0: 465). An empty Mat for a file of
// 8 bits or fewer, which readImageRgb8 reads exactly (a PNG's or JPEG's header tells, without
// OpenImageIO). Throws as readImageRgb8 does.
cv::Mat readImageWide(const std::string& path);

// The depth a painting of more than 8 bits is written at in the format of path's extension: Eight where
// the format holds no more (JPEG, BMP, ...: such an output is painted at 8 bits), Sixteen for PNG and TIFF,
// Float for EXR (half) and HDR.
enum class ImageDepth { Eight, Sixteen, Float };
ImageDepth wideOutputDepth(const std::string& path);

// Writes CV_32FC3 RGB or CV_32FC4 RGBA in 0..1 (sRGB-encoded, above 1 where brighter than white) at
// wideOutputDepth(path), atomically as writeImageAtomic: PNG and TIFF as 16-bit integers clamped to
// white, EXR (half) and HDR (float) as linear light, the inverse of readImageWide, highlights kept.
// Throws UsageError for a format that holds 8 bits.
void writeWideImageAtomic(const std::string& path, const cv::Mat& image);

// Checks, before any long work, that writeImageAtomic(path, ...) can succeed, without creating anything.
// Throws UsageError (exit 2) "unknown output format '.xyz' for 'out.xyz'" for an extension OpenImageIO
// cannot write; Error (exit 1) "cannot write 'dir/out.png': folder 'dir' does not exist" (or "is not a
// folder", "is not writable") when the folder is the problem.
void checkImageOutputPath(const std::string& path);

// True when the extension names a still-image format OpenImageIO can read (videos that its FFmpeg plugin
// could open do not count: those go to the video reader).
bool isImagePath(const std::string& path);

// True when OpenImageIO recognises the file's content as a still image, whatever its name says. For inputs
// whose extension names no format: FFmpeg would open a PNG too (as "png_pipe") and report a made-up frame
// count for it, so such a still would be refused as "several frames".
bool isImageFile(const std::string& path);

}  // namespace impasto
