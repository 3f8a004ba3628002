// libFuzzer target: the number evaluator of scenario files (evaluateScenarioNumber): literals,
// pi, sqrt, + - * /, parentheses. It must answer every text (a value or a reason) without a crash,
// a sanitizer report or unbounded recursion. Build and run: fuzz/run.sh.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "cotrans/io/scenario_limits.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  double v = 0.0;
  const std::string why = cotrans::evaluateScenarioNumber(text, v);
  // a text is either a number or has a reason; over-long texts are always refused
  if (!why.empty() && why.find(' ') == std::string::npos) std::abort();
  if (why.empty() && text.size() > cotrans::kMaxExpressionLength) std::abort();
  return 0;
}
