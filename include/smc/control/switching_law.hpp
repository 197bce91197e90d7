// The switching laws live in core (they are small math); this header makes
// them visible from the control layer under the name controllers use.
#pragma once

#include "smc/core/switching.hpp"
