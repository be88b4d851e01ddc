// The artist's brushes from a folder (--brush-dir), read into the pixel arrays the core takes
// (UserBrush): NAME_alpha.png + NAME_height.png pairs of grey images, and NAME.png RGBA textures.
#pragma once

#include <string>
#include <vector>

#include "base/params.hpp"

namespace impasto {

// Every brush in `dir`, sorted by name. Throws Error with one line naming the file for a folder that
// is missing or has no brushes, an unreadable or damaged PNG, half of a pair without the other, a pair
// of two sizes, or the wrong channels (a pair's images are grey, a texture is RGBA).
std::vector<UserBrush> readBrushDir(const std::string& dir);

}  // namespace impasto
