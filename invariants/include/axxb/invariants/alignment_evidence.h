// axxb/invariants/alignment_evidence.h: is a time alignment's ZNCC peak stronger than chance?
// The verdict check of `axxb align` and one of `axxb calibrate`'s (docs/trust.md, docs/math.md 12).
#pragma once

#include "axxb/invariants/stream.h"
#include "axxb/invariants/time_alignment.h"
#include "axxb/lie/verdict.h"

namespace axxb::invariants {

/// The correlation time T (s) of the invariant signal from the curvature of the alignment's ZNCC
/// peak: for an autocorrelation exp(-tau^2 / 2 T^2) the ZNCC near its peak p is
/// p (1 - tau^2 / 2 T^2), so T = sqrt(p / curvature). The alignment window when the curvature is
/// not positive.
double correlation_time(const TimeAlignment& a, const TimeAlignmentOptions& o);

/// Check "time_offset_significance": Fisher's z of the peak, z = atanh(peak) sqrt(N_eff - 3) with
/// N_eff = overlap / (T sqrt(pi)) independent samples (the ZNCC of two unrelated signals of
/// correlation time T over a duration D has variance T sqrt(pi) / D), against
/// sqrt(2 ln M) + margin, M = span / (T sqrt(pi)) the independent offsets searched (span: twice
/// max_offset, or the two logs' durations together) and sqrt(2 ln M) about the largest of M
/// standard normals. Fails for a weak peak over a short overlap, or logs of different motions.
Check time_offset_significance(const TimeAlignment& a, const PoseStream& hand,
                               const PoseStream& eye, const TimeAlignmentOptions& o, double margin);

/// The verdict of a time alignment (`axxb align`): time_offset_significance with the default
/// margin of 3 sigmas (the calibrate verdict's VerdictOptions::min_peak_significance_margin).
/// A failed verdict means the offset is not determined by the logs: Verdict::refusal.
Verdict alignment_verdict(const TimeAlignment& a, const PoseStream& hand, const PoseStream& eye,
                          const TimeAlignmentOptions& o);

}  // namespace axxb::invariants
