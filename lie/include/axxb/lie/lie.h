// axxb/lie/lie.h: everything in axxb::lie.
#pragma once
#include "axxb/lie/core.h"
#include "axxb/lie/dual_quaternion.h"
#include "axxb/lie/kronecker.h"
#include "axxb/lie/metrics.h"
#include "axxb/lie/quaternion.h"
#include "axxb/lie/se3.h"
#include "axxb/lie/so3.h"
