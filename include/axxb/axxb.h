// axxb/axxb.h: the public API of axxb (every module that is built).
#pragma once
#include "axxb/lie/lie.h"
#include "axxb/io/io.h"
#include "axxb/solvers/solvers.h"
