// axxb/axxb.h: the public API of axxb (every module that is built).
#pragma once
#include "axxb/lie/lie.h"
#include "axxb/io/io.h"
#include "axxb/invariants/matching.h"
#include "axxb/invariants/screw_invariants.h"
#include "axxb/invariants/selection.h"
#include "axxb/invariants/stream.h"
#include "axxb/invariants/time_alignment.h"
#include "axxb/solvers/solvers.h"
#include "axxb/batch/batch.h"
#include "axxb/sim/sim.h"
