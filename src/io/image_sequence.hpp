// Which files make an image sequence: the numbered files of a printf pattern, or the images of a folder.
#pragma once

#include <string>
#include <vector>

namespace impasto {

// pattern(s), pattern(s+1) ... while the files exist; s = 0 or 1 when that file exists, otherwise the
// smallest number among the folder's names that match. Error when the folder is missing or nothing matches.
// firstNumber, when given, receives s.
std::vector<std::string> listSequenceFrames(const std::string& pattern, int* firstNumber = nullptr);

// The folder's image files (by extension, see isImagePath), hidden ones (leading dot: our own temporaries)
// skipped, in natural order: digit runs compare as numbers, so f2.png comes before f10.png.
// Error when the folder holds no images.
std::vector<std::string> listFolderImages(const std::string& folder);

// Natural order of two names (exposed for the tests).
bool naturalLess(const std::string& a, const std::string& b);

}  // namespace impasto
