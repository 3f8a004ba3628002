#pragma once

#include "cotrans/io/scenario.hpp"

namespace cotrans::app {
int runScenario(const Scenario& scenario);
}
