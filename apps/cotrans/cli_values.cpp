#include "cli_values.hpp"

#include <stdexcept>
#include <utility>

#include <fmt/core.h>

#include "cotrans/io/files.hpp"
#include "cotrans/io/scenario_limits.hpp"
#include "cotrans/sim/scenario.hpp"
#include "cotrans/solver/solver_factory.hpp"

namespace cotrans::app {

namespace {

std::string range(double lo, double hi) {
  return fmt::format("{:g}..{:g}", lo, hi);
}

template <class Int, class Set>
CLI::Option* addIntWith(CLI::App* app, const std::string& name, Set set, Int lo, Int hi,
                        const std::string& description) {
  CLI::Option* o = app->add_option_function<std::string>(
      name,
      [set = std::move(set), name, lo, hi](const std::string& s) {
        long long v = 0;
        if (!parseInteger(s, static_cast<long long>(lo), static_cast<long long>(hi), v))
          throw CLI::ValidationError(
              name, fmt::format("an integer in {}..{} expected, got '{}'", lo, hi, s));
        set(static_cast<Int>(v));
      },
      description);
  o->type_name("INT");
  return o;
}

template <class Int>
CLI::Option* addInt(CLI::App* app, const std::string& name, Int& target, Int lo, Int hi,
                    const std::string& description) {
  return addIntWith(
      app, name, [&target](Int v) { target = v; }, lo, hi, description);
}

}  // namespace

CLI::Option* addNumber(CLI::App* app, const std::string& name, double& target, double lo, double hi,
                       const std::string& description) {
  return addNumber(
      app, name, [&target](double v) { target = v; }, lo, hi, description);
}

CLI::Option* addNumber(CLI::App* app, const std::string& name, std::function<void(double)> set,
                       double lo, double hi, const std::string& description) {
  CLI::Option* o = app->add_option_function<std::string>(
      name,
      [set = std::move(set), name, lo, hi](const std::string& s) {
        double v = 0.0;
        if (!parseDecimal(s, v))
          throw CLI::ValidationError(
              name, "a decimal number expected (no hexadecimal, inf or nan), got '" + s + "'");
        if (!(v >= lo && v <= hi))
          throw CLI::ValidationError(name, "a value in " + range(lo, hi) + " expected, got " + s);
        set(v);
      },
      description);
  o->type_name("FLOAT");
  return o;
}

CLI::Option* addInteger(CLI::App* app, const std::string& name, int& target, int lo, int hi,
                        const std::string& description) {
  return addInt(app, name, target, lo, hi, description);
}

CLI::Option* addInteger(CLI::App* app, const std::string& name, std::uint32_t& target,
                        std::uint32_t lo, std::uint32_t hi, const std::string& description) {
  return addInt(app, name, target, lo, hi, description);
}

CLI::Option* addInteger(CLI::App* app, const std::string& name, std::function<void(int)> set,
                        int lo, int hi, const std::string& description) {
  return addIntWith(app, name, std::move(set), lo, hi, description);
}

void refuseOptions(const CLI::App* app, const std::vector<std::string>& options,
                   const std::string& why) {
  for (const std::string& name : options)
    if (app->count(name) > 0) throw CLI::ValidationError(name, why);
}

void checkDuration(const std::string& option, double duration, double dt) {
  if (duration < dt * (1.0 - 1e-9))
    throw std::invalid_argument(
        fmt::format("{} {:g}: at least one sampling period of the scenario (dt = {:g} s) expected",
                    option, duration, dt));
  if (duration > kMaxDuration || duration / dt > kMaxSamples)
    throw std::invalid_argument(fmt::format(
        "{} {:g}: at most {:g} s and {:g} sampling instants (dt = {:g} s) expected, got {:g}",
        option, duration, kMaxDuration, kMaxSamples, dt, duration / dt));
}

namespace {

const char* const kWithoutIpopt =
    "cotrans was built without Ipopt (COTRANS_WITH_IPOPT=OFF); use --solver sqp or --solver "
    "sqp-rti";

}  // namespace

CLI::Validator solverName() {
  CLI::Validator member = CLI::IsMember(availableSolvers());
  if (solverAvailable("ipopt")) return member;
  const std::string description = member.get_description();
  return CLI::Validator(
      [member = std::move(member)](std::string& s) -> std::string {
        if (s == "ipopt") return kWithoutIpopt;
        return member(s);
      },
      description);
}

void requireSolver(const std::string& option, const std::string& solver) {
  if (solverAvailable(solver)) return;
  if (solver == "ipopt")
    throw std::invalid_argument(
        fmt::format("{}: ipopt is not available: {}", option, kWithoutIpopt));
  throw std::invalid_argument(fmt::format("{}: unknown solver '{}'", option, solver));
}

std::vector<std::string> ddsOnlyRunOptions() {
  return {"--domain",     "--interface",      "--peer",
          "--lockstep",   "--agent-deadline", "--max-prediction-age",
          "--timeout",    "--input-timeout",  "--lease",
          "--deadline",   "--seed",           "--drop",
          "--delay-ms",   "--duplicate",      "--reorder",
          "--kill-after", "--restart-after",  "--run-timeout",
          "--pace",       "--stall-factor",   "--failover",
          "--ros2"};
}

}  // namespace cotrans::app
