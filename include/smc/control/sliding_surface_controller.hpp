// SlidingSurfaceController is GrfSmc without uncertainty bounds: see grf_smc.hpp.
#pragma once

#include "smc/control/grf_smc.hpp"
