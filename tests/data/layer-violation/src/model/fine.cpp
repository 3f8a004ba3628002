// Allowed includes only (tests.layer_check_catches_an_upward_include). Never compiled.
#include "cotrans/common/types.hpp"
#include "cotrans/model/upward.hpp"
