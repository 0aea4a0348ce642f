// axxb/calibrate/pose_translation_check.h: moved to axxb/solvers/pose_translation_check.h (the
// solvers' verdict runs it); these names keep calibrate's callers compiling.
#pragma once

#include "axxb/solvers/pose_translation_check.h"

namespace axxb::calibrate {

using solvers::check_pose_translation_conventions;
using solvers::kTranslationBetterFactor;
using solvers::kTranslationCheckAllPairsMaxPoses;
using solvers::TranslationConventionCheck;

}  // namespace axxb::calibrate
