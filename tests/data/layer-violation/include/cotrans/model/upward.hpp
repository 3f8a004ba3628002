// A deliberate layer violation for tests.layer_check_catches_an_upward_include: a model header
// that includes the simulation layer. Never compiled.
#pragma once

#include "cotrans/common/types.hpp"
#include "cotrans/sim/closed_loop.hpp"
