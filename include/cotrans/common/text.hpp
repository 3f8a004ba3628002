// Text helpers shared by the layers: the names a scenario may carry (they become directory
// names) and a printable form of arbitrary bytes for error messages.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

namespace cotrans {

/// Longest scenario name, in bytes.
inline constexpr std::size_t kMaxNameBytes = 100;

/// Why `name` cannot be a scenario name, or an empty string when it can. A name is used as a
/// file-name component (out/<name>-<controller>), so it must be 1..kMaxNameBytes bytes of valid
/// UTF-8 without control characters (C0, DEL, C1), without '/' or '\\', must not start with '.'
/// and must not contain "..".
std::string nameProblem(std::string_view name);

/// `s` with every byte outside printable ASCII written as \xNN.
std::string printable(std::string_view s);

}  // namespace cotrans
