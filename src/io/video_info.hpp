// What a clip is and how a path says which kind of clip it names: a video file, a printf pattern of
// numbered images, a folder of images, or one still image.
#pragma once

#include <string>

namespace impasto {

struct VideoInfo {
    int width = 0, height = 0;
    double fps = 25;       // image sequences and stills have none of their own: 25 is assumed
    int frameCount = -1;   // -1 = unknown (some containers do not say; the count of a video is an estimate)
    bool hasAudio = false; // probed with ffprobe; false when ffprobe is not installed
    std::string path;
};

// The file name's extension in lower case, without its dot ("" when there is none).
std::string lowerExtension(const std::string& path);

// By extension only: mp4 m4v mov avi mkv webm mpg mpeg ts mts m2ts wmv flv 3gp ogv (case-insensitive).
bool isVideoPath(const std::string& path);

// True when the path holds one printf integer conversion, %d or %0Nd (e.g. frames/f_%05d.png).
bool isSequencePattern(const std::string& path);

// The pattern with its one %d / %0Nd replaced by index; other characters (including "%%") kept as written.
std::string formatSequencePath(const std::string& pattern, int index);

// Checks, before any long work, that a FrameSink for path can be created, without creating anything.
// A pattern: its frames must be a writable image format (checkImageOutputPath on the first name).
// A video: UsageError (exit 2) "unknown video format '.xyz' for 'out.xyz'" unless the extension is one
// FrameSink writes (mp4 m4v mov avi mkv webm); Error (exit 1) when the folder is missing, not a folder or
// not writable, or the target is an existing folder.
void checkVideoOutputPath(const std::string& path);

}  // namespace impasto
