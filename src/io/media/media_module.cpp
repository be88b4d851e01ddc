#include "io/media/media_formats.hpp"
#include "io/media_backend.hpp"

extern "C" __attribute__((visibility("default"))) const impasto::MediaBackend* impasto_media_backend_v2() {
    using namespace impasto;
    static const MediaBackend backend{media::readImageRgb8,   media::readImageWide,   media::writeImageAtomic,
                                      media::writeWideImageAtomic, media::checkImageOutputFormat,
                                      media::isImagePath,     media::isImageFile,     media::openVideoFile,
                                      media::createVideoSink};
    return &backend;
}
