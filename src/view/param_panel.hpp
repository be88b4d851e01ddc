// The parameter panel: a widget for every parameter of the current style, built by walking the
// parameter table (config/param_table.hpp), grouped and ordered as `impasto config --describe` prints
// them, each with its rule and one-line doc as its tooltip.
#pragma once

#include <string>

#include "base/params.hpp"

namespace impasto::view {

// Draws the widgets for `params` into the current ImGui window and applies what the user changes.
// Returns true when a change was made that the parameter checks accept; a change they refuse is
// undone, and its reason is kept in `error` until the next accepted change.
bool drawParamPanel(PaintParams& params, std::string& error);

// Where the seed's + button was last drawn (the centre, in window pixels), for a script that drives
// the window with the mouse; false before it was drawn.
bool seedStepButton(float& x, float& y);

}  // namespace impasto::view
