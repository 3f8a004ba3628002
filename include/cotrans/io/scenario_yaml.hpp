// Scenario files: YAML text <-> ScenarioSpec -> Scenario. The format is documented field by field
// in docs/scenario-format.md. Numbers may be written as arithmetic expressions of decimal
// literals, `pi` and `sqrt(...)` (e.g. `-(1.5 + sqrt(2)/2)`, `pi/4`), so that the paper's exact
// values can be written exactly; `.inf` is accepted where a bound may be infinite.
#pragma once

#include <cstddef>
#include <string>

#include "cotrans/io/scenario.hpp"

namespace cotrans {

/// Limits of the reader (docs/scenario-format.md, "Limits"). A scenario file is a few kB; the
/// limits keep a malformed or hostile file from exhausting memory, stack or time.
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

/// Reads and builds a scenario file. Throws ScenarioError naming the file, the field path and
/// what was expected (also when the file cannot be read).
Scenario loadScenarioFile(const std::string& path);

/// Same for YAML text; `source_name` stands for the file name in error messages.
Scenario loadScenarioString(const std::string& yaml, const std::string& source_name);

/// Only the parsing step: the description, with every default filled in, not yet validated.
ScenarioSpec parseScenarioSpec(const std::string& yaml, const std::string& source_name);

/// The effective scenario as YAML: every field written, defaults filled in, the derived grasps
/// and start configurations written out, numbers in shortest round-trip form. Loading the text
/// again gives the same scenario.
std::string scenarioToYaml(const Scenario& scenario);

}  // namespace cotrans
