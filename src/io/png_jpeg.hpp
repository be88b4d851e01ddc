// The common stills read and written without OpenImageIO: 8-bit PNG and baseline JPEG through libpng
// and libjpeg, which a process loads in milliseconds (OpenImageIO brings ~260 libraries). Each function
// takes only what it gives exactly as the OpenImageIO path does (the same libraries decode underneath)
// and declines the rest: alpha, 16 bits, a gamma other than sRGB's, CMYK, an EXIF rotation.
#pragma once

#include <optional>
#include <string>

#include <opencv2/core/mat.hpp>

namespace impasto {

// CV_8UC3 RGB when the file is a PNG or JPEG this path reads as readImageRgb8 would; nullopt when it is
// another format or needs what this path declines (the caller asks OpenImageIO). Throws Error "cannot read
// 'path': <reason>" for a PNG or JPEG that is damaged.
std::optional<cv::Mat> readPngOrJpegRgb8(const std::string& path);

// True when the file starts as a PNG or a JPEG does.
bool hasPngOrJpegSignature(const std::string& path);
// The bits per channel a PNG's header declares (1, 2, 4, 8 or 16); 8 for a JPEG; 0 for any other file.
int pngOrJpegBitDepth(const std::string& path);

// A PNG's pixels with the channels it stores (1 grey, 2 grey + alpha, 3 RGB, 4 RGBA; a palette as RGB or
// RGBA), 8 bits each (16-bit samples keep their high byte): for brush images, whose channels mean
// something. Throws Error "cannot read 'path': <reason>" (missing, not a PNG, damaged).
cv::Mat readPngChannels(const std::string& path);

// Writes CV_8UC1, CV_8UC3 (RGB) or CV_8UC4 (RGBA) as an 8-bit PNG to `path` (no atomic rename: the caller
// writes to a temporary). Throws Error "cannot write 'shownPath': <reason>".
void writePng8(const std::string& path, const cv::Mat& image, const std::string& shownPath);

}  // namespace impasto
