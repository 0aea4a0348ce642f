// axxb/io/io.h: pose-log formats and file helpers (axxb::io; depends on axxb::lie only).
#pragma once

#include "axxb/io/file.h"
#include "axxb/io/pose_io.h"
#include "axxb/io/rigid.h"
