// Limits of scenario files and the reader's helpers (docs/scenario-format.md, "Limits and
// ranges"). A scenario file is a few kB; the limits keep a malformed or hostile file from
// exhausting memory, stack or time, and the ranges reject physically meaningless values.
// parseScenarioSpec checks the text limits and the list counts; the field ranges are in
// problem/limits.hpp.
#pragma once

#include <cstddef>
#include <string>

#include "cotrans/problem/limits.hpp"

namespace cotrans {

/// Limits of the reader.
inline constexpr std::size_t kMaxScenarioBytes = 1u << 20;  ///< file (or text) size, bytes
inline constexpr int kMaxYamlNesting = 32;                  ///< nested flow collections ([ ], { })
inline constexpr int kMaxYamlIndent = 128;                  ///< block indentation, columns
inline constexpr int kMaxExpressionDepth = 32;              ///< nesting of ( ), sqrt( ), signs
inline constexpr std::size_t kMaxExpressionLength = 256;    ///< characters of one number

/// The text of a scenario file: a regular file of at most kMaxScenarioBytes, read with a
/// bounded read. Throws ScenarioError naming the file (missing, a directory, not regular, too
/// large, unreadable).
std::string readScenarioText(const std::string& path);

/// Evaluates one number of a scenario file (a literal or an expression, docs/scenario-format.md):
/// returns an empty string and sets `value`, or returns why the text is not a number. NaN and
/// infinities are values here; the reader decides where they are allowed.
std::string evaluateScenarioNumber(const std::string& text, double& value);

}  // namespace cotrans
