// axxb/sim/sim.h: everything in axxb::sim (simulated hand-eye logs).
#pragma once
#include "axxb/sim/simulate.h"
#include "axxb/sim/trajectory.h"
