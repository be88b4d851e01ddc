// The known-motion clips of src/eval/known_motion.hpp under the names the tests use (impasto::testing::...).
#pragma once

#include "eval/known_motion.hpp"

namespace impasto::testing {

using impasto::addSensorNoise;
using impasto::applyHomography;
using impasto::cameraStep;
using impasto::CameraPath;
using impasto::KnownMotionClip;
using impasto::makeKnownMotionClip;
using impasto::stillWithNoise;
using impasto::writeClip;

}  // namespace impasto::testing
