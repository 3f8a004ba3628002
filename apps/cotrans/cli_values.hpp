// Command-line numbers checked as strictly as the values of a scenario file: decimal only (no
// hexadecimal, inf or nan), nothing after the number, within a range. CLI11's own conversion
// accepts `0x10` and `nan` (and a range check lets nan through), so every numeric option of the
// tool goes through these.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

namespace cotrans::app {

/// Adds `--name VALUE`: a decimal number in [lo, hi] stored into `target`; anything else is a
/// usage error naming the option (exit 2).
CLI::Option* addNumber(CLI::App* app, const std::string& name, double& target, double lo, double hi,
                       const std::string& description);
/// The same, handing the value to `set`.
CLI::Option* addNumber(CLI::App* app, const std::string& name, std::function<void(double)> set,
                       double lo, double hi, const std::string& description);
/// The same for integers.
CLI::Option* addInteger(CLI::App* app, const std::string& name, int& target, int lo, int hi,
                        const std::string& description);
CLI::Option* addInteger(CLI::App* app, const std::string& name, std::uint32_t& target,
                        std::uint32_t lo, std::uint32_t hi, const std::string& description);
/// The same, handing the value to `set`.
CLI::Option* addInteger(CLI::App* app, const std::string& name, std::function<void(int)> set,
                        int lo, int hi, const std::string& description);

/// Throws CLI::ValidationError naming each of `options` that was given on `app`'s command line:
/// `why` says in which mode they apply ("needs --transport dds").
void refuseOptions(const CLI::App* app, const std::vector<std::string>& options,
                   const std::string& why);

/// Throws std::invalid_argument naming `option` unless `duration` [s] is at least one sampling
/// period `dt` and at most kMaxDuration s and kMaxSamples of them (io/scenario_limits.hpp).
void checkDuration(const std::string& option, double duration, double dt);

/// The check of a --solver value: one of availableSolvers(); in a build without Ipopt
/// (COTRANS_WITH_IPOPT=OFF) `ipopt` is refused with that reason.
CLI::Validator solverName();
/// Throws std::invalid_argument naming `option` when `solver`, its value or its default, is not
/// a solver of this build: the default `ipopt` of a build without Ipopt is refused, not replaced
/// (docs/solvers.md).
void requireSolver(const std::string& option, const std::string& solver);

/// The options of `cotrans run` that apply to --transport dds only.
std::vector<std::string> ddsOnlyRunOptions();

}  // namespace cotrans::app
