#include "cotrans/io/scenario_yaml.hpp"
#include "cotrans/io/urdf_robot.hpp"

#include <cctype>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <set>

#include <yaml-cpp/depthguard.h>
#include <yaml-cpp/yaml.h>

#include "cotrans/io/files.hpp"
#include "cotrans/io/scenario_limits.hpp"
#include "cotrans/model/constraints.hpp"
#include "paper_scenario_yaml.hpp"

namespace cotrans {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// ---- numbers: decimal literals, pi, sqrt(), + - * /, parentheses, .inf ----

class Expression {
 public:
  explicit Expression(const std::string& text) : s_(text) {}
  // empty when the text is an expression (value in out), else why not
  std::string evaluate(double& out) {
    if (s_.size() > kMaxExpressionLength)
      return "an expression of at most " + std::to_string(kMaxExpressionLength) +
             " characters expected, got " + std::to_string(s_.size());
    try {
      out = sum();
      skip();
      if (pos_ != s_.size()) return "number expected, got '" + s_ + "'";
      return {};
    } catch (const TooDeep&) {
      return "expression nested deeper than " + std::to_string(kMaxExpressionDepth) +
             " levels (parentheses, signs, sqrt)";
    } catch (const Bad&) {
      return "number expected, got '" + s_ + "'";
    }
  }

 private:
  struct Bad {};
  struct TooDeep {};
  // every recursion (a parenthesis, a sign, sqrt) goes one level deeper: bounded, so that no
  // input can exhaust the stack
  struct Level {
    explicit Level(int& d) : d_(d) {
      if (++d_ > kMaxExpressionDepth) throw TooDeep{};
    }
    ~Level() { --d_; }
    Level(const Level&) = delete;
    Level& operator=(const Level&) = delete;
    int& d_;
  };
  void skip() {
    while (pos_ < s_.size() && std::isspace(static_cast<unsigned char>(s_[pos_])) != 0) ++pos_;
  }
  bool eat(char c) {
    skip();
    if (pos_ < s_.size() && s_[pos_] == c) {
      ++pos_;
      return true;
    }
    return false;
  }
  double sum() {
    const Level lv(depth_);
    double v = product();
    for (;;) {
      if (eat('+'))
        v += product();
      else if (eat('-'))
        v -= product();
      else
        return v;
    }
  }
  double product() {
    double v = unary();
    for (;;) {
      if (eat('*'))
        v *= unary();
      else if (eat('/'))
        v /= unary();
      else
        return v;
    }
  }
  double unary() {
    // a run of signs is counted, not recursed: "------1" is fine up to the depth limit
    bool negative = false;
    int signs = 0;
    for (;;) {
      if (eat('-'))
        negative = !negative;
      else if (!eat('+'))
        break;
      if (++signs > kMaxExpressionDepth) throw TooDeep{};
    }
    const double v = primary();
    return negative ? -v : v;
  }
  double primary() {
    skip();
    if (eat('(')) {
      const double v = sum();
      if (!eat(')')) throw Bad{};
      return v;
    }
    if (pos_ >= s_.size()) throw Bad{};
    const char c = s_[pos_];
    if (std::isdigit(static_cast<unsigned char>(c)) != 0 ||
        (c == '.' && pos_ + 1 < s_.size() &&
         std::isdigit(static_cast<unsigned char>(s_[pos_ + 1])) != 0)) {
      double v = 0.0;
      const auto r = std::from_chars(s_.data() + pos_, s_.data() + s_.size(), v);
      if (r.ec != std::errc()) throw Bad{};
      pos_ = static_cast<std::size_t>(r.ptr - s_.data());
      return v;
    }
    std::size_t end = pos_;
    if (s_[end] == '.') ++end;  // YAML's .inf and .nan
    while (end < s_.size() && std::isalpha(static_cast<unsigned char>(s_[end])) != 0) ++end;
    std::string word = s_.substr(pos_, end - pos_);
    for (char& ch : word) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
    pos_ = end;
    if (word == "pi") return 3.14159265358979323846;
    if (word == "inf" || word == ".inf") return kInf;
    if (word == "nan" || word == ".nan") return std::numeric_limits<double>::quiet_NaN();
    if (word == "sqrt") {
      if (!eat('(')) throw Bad{};
      const double v = sum();
      if (!eat(')')) throw Bad{};
      return std::sqrt(v);
    }
    throw Bad{};
  }
  const std::string& s_;
  std::size_t pos_ = 0;
  int depth_ = 0;
};

// ---- a cheap scan of the text before yaml-cpp sees it: nesting depth ----

// yaml-cpp parses recursively; deep nesting is refused here with a clear message (and yaml-cpp's
// own depth guard, DeepRecursion, stays behind it). Flow collections ([ {) are counted outside
// quoted scalars and comments; block nesting is bounded by the indentation (leading spaces and
// compact "- " / "? " indicators), one column at least per level.
void checkNesting(const std::string& text, const std::string& source) {
  int flow = 0, line = 1;
  bool in_single = false, in_double = false, line_start = true;
  int indent = 0;
  char prev = '\n';
  auto fail = [&](const std::string& what) {
    throw ScenarioError(source + ":" + std::to_string(line) + ": " + what);
  };
  for (std::size_t k = 0; k < text.size(); ++k) {
    const char c = text[k];
    if (c == '\n') {
      ++line;
      line_start = true;
      indent = 0;
      prev = c;
      continue;
    }
    if (line_start && !in_single && !in_double) {
      const bool indicator = (c == '-' || c == '?' || c == ':') && k + 1 < text.size() &&
                             (text[k + 1] == ' ' || text[k + 1] == '\t');
      if (c == ' ' || c == '\t' || indicator) {
        if (++indent > kMaxYamlIndent)
          fail("YAML nesting too deep: indentation beyond " + std::to_string(kMaxYamlIndent) +
               " columns");
        prev = c;
        continue;
      }
      line_start = false;
    }
    if (in_double) {
      if (c == '\\')
        ++k;
      else if (c == '"')
        in_double = false;
    } else if (in_single) {
      if (c == '\'') in_single = false;
    } else {
      const bool token_start = prev == '\n' || prev == ' ' || prev == '\t' || prev == '[' ||
                               prev == '{' || prev == ',' || prev == ':';
      if (c == '#' && (prev == ' ' || prev == '\t' || prev == '\n')) {
        while (k + 1 < text.size() && text[k + 1] != '\n') ++k;
      } else if (c == '"' && token_start) {
        in_double = true;
      } else if (c == '\'' && token_start) {
        in_single = true;
      } else if (c == '[' || c == '{') {
        if (++flow > kMaxYamlNesting)
          fail("YAML nesting too deep: more than " + std::to_string(kMaxYamlNesting) +
               " nested [ ] or { } collections");
      } else if ((c == ']' || c == '}') && flow > 0) {
        --flow;
      }
    }
    prev = c;
  }
}

// ---- reading nodes with the file, line and field path in every error ----

std::string kindOf(const YAML::Node& n) {
  if (n.IsSequence()) return "a list";
  if (n.IsMap()) return "a map";
  if (n.IsNull()) return "nothing";
  return "'" + n.Scalar() + "'";
}

class Reader {
 public:
  explicit Reader(std::string source) : source_(std::move(source)) {
    std::error_code ec;
    if (std::filesystem::is_regular_file(source_, ec))
      dir_ = std::filesystem::path(source_).parent_path().string();
  }
  /// A file the scenario names: relative to the scenario file's folder (to the working
  /// directory for a scenario that is not a file).
  std::string resolve(const std::string& file) const {
    const std::filesystem::path p(file);
    if (p.is_absolute() || dir_.empty()) return file;
    return (std::filesystem::path(dir_) / p).string();
  }
  [[noreturn]] void fail(const YAML::Node& n, const std::string& path,
                         const std::string& what) const {
    std::string where = source_;
    const YAML::Mark mk = n.Mark();
    if (mk.line >= 0) where += ":" + std::to_string(mk.line + 1);
    // a hostile file can hold keys and scalars of any length: messages stay readable
    auto cut = [](const std::string& t, std::size_t len) {
      return t.size() <= len ? t
                             : t.substr(0, len) + "... (" + std::to_string(t.size()) + " chars)";
    };
    throw ScenarioError(where + ": " + (path.empty() ? "(top level)" : cut(path, 200)) + ": " +
                        cut(what, 400));
  }

  double number(const YAML::Node& n, const std::string& path, bool allow_inf = false) const {
    if (!n.IsScalar()) fail(n, path, "number expected, got " + kindOf(n));
    double v = 0.0;
    const std::string why = evaluateScenarioNumber(n.Scalar(), v);
    if (!why.empty()) fail(n, path, why);
    if (std::isnan(v)) fail(n, path, "finite number expected, got NaN");
    if (std::isinf(v) && !allow_inf) fail(n, path, "finite number expected, got infinity");
    return v;
  }
  double positive(const YAML::Node& n, const std::string& path, bool allow_inf = false) const {
    const double v = number(n, path, allow_inf);
    if (!(v > 0.0)) fail(n, path, "positive number expected, got '" + n.Scalar() + "'");
    return v;
  }
  int integer(const YAML::Node& n, const std::string& path) const {
    const double v = number(n, path);
    if (v != std::round(v) || std::abs(v) > 1e9)
      fail(n, path, "integer expected, got '" + n.Scalar() + "'");
    return static_cast<int>(v);
  }
  bool boolean(const YAML::Node& n, const std::string& path) const {
    bool b = false;
    if (!n.IsScalar() || !YAML::convert<bool>::decode(n, b))
      fail(n, path, "true or false expected, got " + kindOf(n));
    return b;
  }
  std::string text(const YAML::Node& n, const std::string& path) const {
    if (!n.IsScalar()) fail(n, path, "string expected, got " + kindOf(n));
    return n.Scalar();
  }
  Eigen::VectorXd list(const YAML::Node& n, const std::string& path, int size = -1,
                       bool allow_inf = false) const {
    if (!n.IsSequence()) fail(n, path, "list of numbers expected, got " + kindOf(n));
    if (size >= 0 && static_cast<int>(n.size()) != size)
      fail(n, path, std::to_string(size) + " numbers expected, got " + std::to_string(n.size()));
    Eigen::VectorXd v(static_cast<Eigen::Index>(n.size()));
    for (std::size_t k = 0; k < n.size(); ++k)
      v(static_cast<Eigen::Index>(k)) =
          number(n[k], path + "[" + std::to_string(k) + "]", allow_inf);
    return v;
  }
  Eigen::Vector3d vec3(const YAML::Node& n, const std::string& path) const {
    return list(n, path, 3);
  }
  /// One scalar (every entry) or a list of `size` numbers.
  Eigen::VectorXd scalarOrList(const YAML::Node& n, const std::string& path, int size) const {
    if (n.IsScalar()) return Eigen::VectorXd::Constant(size, number(n, path));
    if (!n.IsSequence()) fail(n, path, "number or list of numbers expected, got " + kindOf(n));
    if (static_cast<int>(n.size()) != size)
      fail(n, path,
           std::to_string(size) + " numbers (or one scalar) expected, got " +
               std::to_string(n.size()));
    return list(n, path, size);
  }
  Eigen::Matrix3d matrix3(const YAML::Node& n, const std::string& path) const {
    if (!n.IsSequence() || n.size() != 3) fail(n, path, "3 x 3 matrix (3 lists of 3) expected");
    Eigen::Matrix3d M;
    for (std::size_t r = 0; r < 3; ++r)
      M.row(static_cast<Eigen::Index>(r)) =
          list(n[r], path + "[" + std::to_string(r) + "]", 3).transpose();
    return M;
  }
  Eigen::Vector2d limits(const YAML::Node& n, const std::string& path) const {
    const Eigen::VectorXd v = list(n, path, 2, true);
    if (!(v(0) < v(1))) fail(n, path, "[lower, upper] with lower < upper expected");
    return v;
  }

 private:
  std::string source_;
  std::string dir_;  // the scenario file's folder (empty: not a file)
};

/// The fields of one map. The keys it may hold are declared up front, so a misspelt or unknown
/// key is reported as such (before any "missing field" error it would cause).
class Fields {
 public:
  Fields(const Reader& rd, const YAML::Node& n, std::string at, std::vector<std::string> keys)
      : rd_(rd), n_(n), path_(std::move(at)), known_(keys.begin(), keys.end()) {
    if (!n.IsMap()) rd.fail(n, path_, "map of fields expected, got " + kindOf(n));
    std::set<std::string> seen;
    for (auto it = n_.begin(); it != n_.end(); ++it) {
      const std::string key = it->first.IsScalar() ? it->first.Scalar() : "?";
      if (!seen.insert(key).second) rd_.fail(it->first, path(key), "duplicate field");
      if (known_.count(key) == 0) {
        std::string list;
        for (const std::string& k : keys) list += (list.empty() ? "" : ", ") + k;
        rd_.fail(it->first, path(key), "unknown field (known fields here: " + list + ")");
      }
    }
  }
  std::string path(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }
  /// The value of `key`, or an undefined node when it is absent (or null).
  YAML::Node get(const std::string& key) const {
    if (known_.count(key) == 0) throw std::logic_error("scenario reader: undeclared key " + key);
    const YAML::Node c = n_[key];
    if (!c || c.IsNull()) return YAML::Node(YAML::NodeType::Undefined);
    return c;
  }
  bool has(const std::string& key) const { return get(key).IsDefined(); }
  YAML::Node need(const std::string& key) const {
    const YAML::Node c = get(key);
    if (!c.IsDefined()) rd_.fail(n_, path(key), "missing required field");
    return c;
  }
  const YAML::Node& node() const { return n_; }

 private:
  const Reader& rd_;
  const YAML::Node n_;
  std::string path_;
  std::set<std::string> known_;
};

Eigen::Matrix3d readRotation(const Reader& rd, const YAML::Node& n, const std::string& path) {
  Eigen::Matrix3d R;
  if (n.IsSequence()) {
    R = rd.matrix3(n, path);
    if ((R * R.transpose() - Eigen::Matrix3d::Identity()).norm() > 1e-9 || R.determinant() < 0.0)
      rd.fail(n, path, "rotation matrix expected (orthonormal, determinant +1)");
    return R;
  }
  Fields f(rd, n, path, {"axis", "angle", "euler_xyz"});
  const bool aa = f.has("axis") || f.has("angle");
  const bool eu = f.has("euler_xyz");
  if (aa == eu) rd.fail(n, path, "give either {axis, angle} or {euler_xyz}, or a 3 x 3 matrix");
  if (aa) {
    const Eigen::Vector3d axis = rd.vec3(f.need("axis"), f.path("axis"));
    if (!(axis.norm() > 1e-12)) rd.fail(f.get("axis"), f.path("axis"), "non-zero axis expected");
    R = axisAngle<double>(axis.normalized(), rd.number(f.need("angle"), f.path("angle")));
  } else {
    R = rotationFromEulerXYZ<double>(rd.vec3(f.need("euler_xyz"), f.path("euler_xyz")));
  }
  return R;
}

Ellipsoid readEllipsoid(const Reader& rd, const YAML::Node& n, const std::string& path,
                        bool allow_radius) {
  Fields f(rd, n, path,
           allow_radius ? std::vector<std::string>{"center", "semi_axes", "radius", "rotation"}
                        : std::vector<std::string>{"center", "semi_axes", "rotation"});
  Ellipsoid e;
  if (f.has("center")) e.center = rd.vec3(f.get("center"), f.path("center"));
  const bool r = allow_radius && f.has("radius");
  if (r == f.has("semi_axes"))
    rd.fail(n, path,
            allow_radius ? "give exactly one of semi_axes and radius" : "missing semi_axes");
  if (r)
    e.semi_axes.setConstant(rd.positive(f.get("radius"), f.path("radius")));
  else {
    e.semi_axes = rd.vec3(f.get("semi_axes"), f.path("semi_axes"));
    for (int k = 0; k < 3; ++k)
      if (!(e.semi_axes(k) > 0.0))
        rd.fail(f.get("semi_axes"), f.path("semi_axes") + "[" + std::to_string(k) + "]",
                "positive semi-axis expected");
  }
  if (f.has("rotation")) e.R = readRotation(rd, f.get("rotation"), f.path("rotation"));
  return e;
}

std::vector<TaskComponent> readTask(const Reader& rd, const YAML::Node& n,
                                    const std::string& path) {
  static const char* names[6] = {"vx", "vy", "vz", "wx", "wy", "wz"};
  if (!n.IsSequence() || n.size() == 0)
    rd.fail(n, path, "non-empty list of task rows (vx, vy, vz, wx, wy, wz) expected");
  std::vector<TaskComponent> t;
  for (std::size_t k = 0; k < n.size(); ++k) {
    const std::string p = path + "[" + std::to_string(k) + "]";
    const std::string s = rd.text(n[k], p);
    int idx = -1;
    for (int j = 0; j < 6; ++j)
      if (s == names[j]) idx = j;
    if (idx < 0) rd.fail(n[k], p, "one of vx, vy, vz, wx, wy, wz expected, got '" + s + "'");
    for (TaskComponent c : t)
      if (static_cast<int>(c) == idx) rd.fail(n[k], p, "task row '" + s + "' listed twice");
    t.push_back(static_cast<TaskComponent>(idx));
  }
  return t;
}

Eigen::Matrix3d readInertia(const Reader& rd, const YAML::Node& n, const std::string& path) {
  if (n.IsSequence() && n.size() == 3 && n[0].IsScalar()) {
    return rd.list(n, path, 3).asDiagonal();
  }
  return rd.matrix3(n, path);
}

void readPlanar(const Reader& rd, const Fields& f, PlanarMobileManipulatorParams& p) {
  auto num = [&](const char* key, double& v) {
    if (f.has(key)) v = rd.positive(f.get(key), f.path(key));
  };
  num("h", p.h);
  num("l1", p.l1);
  num("l2", p.l2);
  num("base_mass", p.base_mass);
  num("link_mass", p.link_mass);
  num("link_radius", p.link_radius);
  num("link_volume_radius", p.link_volume_radius);
  if (f.has("base_size")) p.base_size = rd.vec3(f.get("base_size"), f.path("base_size"));
  if (f.has("base_volume")) p.base_volume = rd.vec3(f.get("base_volume"), f.path("base_volume"));
  if (f.has("a1_limits")) {
    const Eigen::Vector2d l = rd.limits(f.get("a1_limits"), f.path("a1_limits"));
    p.a1_lower = l(0);
    p.a1_upper = l(1);
  }
  if (f.has("a2_limits")) {
    const Eigen::Vector2d l = rd.limits(f.get("a2_limits"), f.path("a2_limits"));
    p.a2_lower = l(0);
    p.a2_upper = l(1);
  }
  if (f.has("base_speed_limit"))
    p.base_speed_limit = rd.positive(f.get("base_speed_limit"), f.path("base_speed_limit"), true);
  if (f.has("arm_speed_limit"))
    p.arm_speed_limit = rd.positive(f.get("arm_speed_limit"), f.path("arm_speed_limit"), true);
}

// a displaced volume (m^3): a finite number >= 0
double buoyancyVolume(const Reader& rd, const YAML::Node& n, const std::string& path) {
  const double v = rd.number(n, path);
  if (!(v >= 0.0) || !std::isfinite(v))
    rd.fail(n, path, "finite non-negative volume (m^3) expected, got '" + n.Scalar() + "'");
  return v;
}

// buoyancy {volume, center} of a link (docs/scenario-format.md, "Fluid")
void readBuoyancy(const Reader& rd, const YAML::Node& n, const std::string& path, double& volume,
                  Eigen::Vector3d& center) {
  Fields b(rd, n, path, {"volume", "center"});
  volume = buoyancyVolume(rd, b.need("volume"), b.path("volume"));
  if (b.has("center")) center = rd.vec3(b.get("center"), b.path("center"));
}

void readFloating(const Reader& rd, const Fields& f, FloatingBaseManipulatorParams& p) {
  if (f.has("base_mass")) p.base_mass = rd.positive(f.get("base_mass"), f.path("base_mass"));
  if (f.has("base_inertia"))
    p.base_inertia = readInertia(rd, f.get("base_inertia"), f.path("base_inertia"));
  if (f.has("base_volume")) p.base_volume = rd.vec3(f.get("base_volume"), f.path("base_volume"));
  if (f.has("base_buoyancy"))
    readBuoyancy(rd, f.get("base_buoyancy"), f.path("base_buoyancy"), p.base_buoyancy_volume,
                 p.base_buoyancy_center);
  if (f.has("link_radius"))
    p.link_radius = rd.positive(f.get("link_radius"), f.path("link_radius"));
  if (f.has("theta_limit"))
    p.theta_limit = rd.positive(f.get("theta_limit"), f.path("theta_limit"));
  if (f.has("arm_speed_limit"))
    p.arm_speed_limit = rd.positive(f.get("arm_speed_limit"), f.path("arm_speed_limit"), true);
  if (f.has("nullspace_damping"))
    p.nullspace_damping = rd.number(f.get("nullspace_damping"), f.path("nullspace_damping"));
  if (f.has("nullspace_stiffness"))
    p.nullspace_stiffness = rd.number(f.get("nullspace_stiffness"), f.path("nullspace_stiffness"));
  if (!f.has("arm")) return;
  const YAML::Node arm = f.get("arm");
  const std::string ap = f.path("arm");
  if (arm.IsScalar()) {
    if (arm.Scalar() != "default_aerial")
      rd.fail(arm, ap, "list of joints or 'default_aerial' expected, got '" + arm.Scalar() + "'");
    p.arm = defaultAerialManipulatorParams().arm;
    return;
  }
  if (!arm.IsSequence()) rd.fail(arm, ap, "list of joints expected, got " + kindOf(arm));
  if (arm.size() > static_cast<std::size_t>(kMaxJoints - 6))
    rd.fail(arm, ap,
            "at most " + std::to_string(kMaxJoints - 6) + " arm joints expected, got " +
                std::to_string(arm.size()));
  p.arm.clear();
  for (std::size_t k = 0; k < arm.size(); ++k) {
    Fields j(rd, arm[k], ap + "[" + std::to_string(k) + "]",
             {"axis", "origin", "length", "mass", "limits", "buoyancy_volume"});
    ArmJointSpec s;
    if (j.has("axis")) s.axis = rd.vec3(j.get("axis"), j.path("axis"));
    if (j.has("origin")) {
      Fields o(rd, j.get("origin"), j.path("origin"), {"p", "R"});
      if (o.has("p")) s.origin.p = rd.vec3(o.get("p"), o.path("p"));
      if (o.has("R")) s.origin.R = readRotation(rd, o.get("R"), o.path("R"));
    }
    if (j.has("length")) s.length = rd.positive(j.get("length"), j.path("length"));
    if (j.has("mass")) s.mass = rd.positive(j.get("mass"), j.path("mass"));
    if (j.has("buoyancy_volume"))
      s.buoyancy_volume = buoyancyVolume(rd, j.get("buoyancy_volume"), j.path("buoyancy_volume"));
    if (j.has("limits")) {
      const Eigen::Vector2d l = rd.limits(j.get("limits"), j.path("limits"));
      s.lower = l(0);
      s.upper = l(1);
    }
    p.arm.push_back(s);
  }
}

// a frame {p, R} (both optional: the identity)
Pose readPose(const Reader& rd, const YAML::Node& n, const std::string& path) {
  Fields o(rd, n, path, {"p", "R"});
  Pose pose;
  if (o.has("p")) pose.p = rd.vec3(o.get("p"), o.path("p"));
  if (o.has("R")) pose.R = readRotation(rd, o.get("R"), o.path("R"));
  return pose;
}

// the link a chain joint moves: name, mass (0: massless), com, inertia, volumes
Link readChainLink(const Reader& rd, const YAML::Node& n, const std::string& path,
                   const std::string& default_name) {
  Fields f(rd, n, path, {"name", "mass", "com", "inertia", "volumes", "buoyancy"});
  Link l;
  l.name = f.has("name") ? rd.text(f.get("name"), f.path("name")) : default_name;
  if (f.has("mass")) {
    l.mass = rd.number(f.get("mass"), f.path("mass"));
    if (!(l.mass >= 0.0))
      rd.fail(f.get("mass"), f.path("mass"),
              "non-negative number expected (0: a massless link), got '" + f.get("mass").Scalar() +
                  "'");
  }
  if (f.has("com")) l.com = rd.vec3(f.get("com"), f.path("com"));
  if (f.has("inertia")) l.inertia = readInertia(rd, f.get("inertia"), f.path("inertia"));
  if (f.has("buoyancy"))
    readBuoyancy(rd, f.get("buoyancy"), f.path("buoyancy"), l.buoyancy_volume, l.buoyancy_center);
  if (!f.has("volumes")) return l;
  const YAML::Node vn = f.get("volumes");
  const std::string vp = f.path("volumes");
  if (!vn.IsSequence()) rd.fail(vn, vp, "list of ellipsoids expected, got " + kindOf(vn));
  if (vn.size() > static_cast<std::size_t>(kMaxVolumes))
    rd.fail(vn, vp,
            "at most " + std::to_string(kMaxVolumes) + " volumes expected, got " +
                std::to_string(vn.size()));
  for (std::size_t k = 0; k < vn.size(); ++k)
    l.volumes.push_back(readEllipsoid(rd, vn[k], vp + "[" + std::to_string(k) + "]", true));
  return l;
}

// joint k of a chain and the link it moves
void readChainJoint(const Reader& rd, const YAML::Node& n, const std::string& path, int k,
                    RobotModel& r) {
  Fields f(rd, n, path,
           {"name", "type", "axis", "origin", "limits", "velocity_limit", "effort_limit",
            "effort_rate_limit", "link"});
  Joint j;
  j.name = f.has("name") ? rd.text(f.get("name"), f.path("name")) : "q" + std::to_string(k + 1);
  for (std::size_t o = 0; o < r.joints.size(); ++o)
    if (r.joints[o].name == j.name)
      rd.fail(f.get("name"), f.path("name"),
              "'" + j.name + "' is also the name of joints[" + std::to_string(o) + "]");
  const std::string type = rd.text(f.need("type"), f.path("type"));
  if (type != "revolute" && type != "prismatic")
    rd.fail(f.get("type"), f.path("type"), "revolute or prismatic expected, got '" + type + "'");
  j.type = type == "revolute" ? JointType::kRevolute : JointType::kPrismatic;
  j.axis = rd.vec3(f.need("axis"), f.path("axis"));
  if (!(std::abs(j.axis.norm() - 1.0) <= 1e-9))
    rd.fail(f.get("axis"), f.path("axis"),
            "unit vector expected (its norm is " + SpecChecker::str(j.axis.norm()) + ")");
  if (f.has("origin")) j.origin = readPose(rd, f.get("origin"), f.path("origin"));
  if (f.has("limits")) {
    const Eigen::Vector2d l = rd.limits(f.get("limits"), f.path("limits"));
    j.lower = l(0);
    j.upper = l(1);
  }
  if (f.has("velocity_limit"))
    j.velocity_limit = rd.positive(f.get("velocity_limit"), f.path("velocity_limit"), true);
  if (f.has("effort_limit"))
    j.effort_limit = rd.positive(f.get("effort_limit"), f.path("effort_limit"), true);
  if (f.has("effort_rate_limit"))
    j.effort_rate_limit =
        rd.positive(f.get("effort_rate_limit"), f.path("effort_rate_limit"), true);
  r.joints.push_back(j);
  const std::string link_name = "link" + std::to_string(k + 1);
  if (f.has("link")) {
    r.links.push_back(readChainLink(rd, f.get("link"), f.path("link"), link_name));
  } else {
    Link massless;
    massless.name = link_name;
    r.links.push_back(massless);
  }
}

// the arm joints of a chain: joint names (or indices)
std::vector<int> readArmJoints(const Reader& rd, const YAML::Node& n, const std::string& path,
                               const RobotModel& r) {
  if (!n.IsSequence()) rd.fail(n, path, "list of joint names expected, got " + kindOf(n));
  std::vector<int> arm;
  for (std::size_t k = 0; k < n.size(); ++k) {
    const std::string p = path + "[" + std::to_string(k) + "]";
    const std::string name = rd.text(n[k], p);
    int idx = -1;
    for (std::size_t o = 0; o < r.joints.size(); ++o)
      if (r.joints[o].name == name) idx = static_cast<int>(o);
    if (idx < 0) rd.fail(n[k], p, "the name of a joint of this chain expected, got '" + name + "'");
    for (int a : arm)
      if (a == idx) rd.fail(n[k], p, "joint '" + name + "' listed twice");
    arm.push_back(idx);
  }
  return arm;
}

// what a chain and a URDF robot both give beside their joints: task, arm joints, gains
void readChainExtras(const Reader& rd, const Fields& f, RobotModel& r) {
  if (f.has("task")) r.task = readTask(rd, f.get("task"), f.path("task"));
  if (f.has("arm_joints"))
    r.arm_joints = readArmJoints(rd, f.get("arm_joints"), f.path("arm_joints"), r);
  if (f.has("arm_speed_limit"))
    r.arm_speed_limit = rd.positive(f.get("arm_speed_limit"), f.path("arm_speed_limit"), true);
  auto gain = [&](const char* key, double& v) {
    if (f.has(key)) v = rd.number(f.get(key), f.path(key));
  };
  gain("nullspace_damping", r.nullspace_damping);
  gain("nullspace_stiffness", r.nullspace_stiffness);
  gain("passive_damping", r.passive_damping);
}

// a robot from a URDF file (type urdf): the chain from root_link to ee_link (io/urdf_robot.hpp)
void readUrdf(const Reader& rd, const Fields& f, RobotModel& r) {
  UrdfRobotOptions o;
  const std::string file = rd.text(f.need("file"), f.path("file"));
  if (f.has("root_link")) o.root_link = rd.text(f.get("root_link"), f.path("root_link"));
  o.ee_link = rd.text(f.need("ee_link"), f.path("ee_link"));
  if (f.has("ee")) o.ee = readPose(rd, f.get("ee"), f.path("ee"));
  if (f.has("base")) o.base = readPose(rd, f.get("base"), f.path("base"));
  if (f.has("volumes")) {
    const YAML::Node vn = f.get("volumes");
    const std::string vp = f.path("volumes");
    if (!vn.IsMap())
      rd.fail(vn, vp, "map of link names to lists of ellipsoids expected, got " + kindOf(vn));
    for (const auto& kv : vn) {
      const std::string link = rd.text(kv.first, vp);
      const std::string lp = vp + "." + link;
      if (!kv.second.IsSequence())
        rd.fail(kv.second, lp, "list of ellipsoids expected, got " + kindOf(kv.second));
      if (kv.second.size() > static_cast<std::size_t>(kMaxVolumes))
        rd.fail(kv.second, lp,
                "at most " + std::to_string(kMaxVolumes) + " volumes expected, got " +
                    std::to_string(kv.second.size()));
      std::vector<Ellipsoid>& vs = o.volumes[link];
      for (std::size_t k = 0; k < kv.second.size(); ++k)
        vs.push_back(readEllipsoid(rd, kv.second[k], lp + "[" + std::to_string(k) + "]", true));
    }
  }
  if (f.has("unbounded")) {
    const YAML::Node un = f.get("unbounded");
    if (!un.IsSequence())
      rd.fail(un, f.path("unbounded"), "list of joint names expected, got " + kindOf(un));
    for (std::size_t k = 0; k < un.size(); ++k)
      o.unbounded.push_back(rd.text(un[k], f.path("unbounded") + "[" + std::to_string(k) + "]"));
  }
  try {
    r = robotFromUrdfFile(rd.resolve(file), o);
  } catch (const ScenarioError& e) {
    rd.fail(f.get("file"), f.path("file"), e.what());
  }
  readChainExtras(rd, f, r);
}

// a robot given as a serial chain (type chain); docs/scenario-format.md, "Robots"
void readChain(const Reader& rd, const Fields& f, RobotModel& r) {
  const YAML::Node jn = f.need("joints");
  const std::string jp = f.path("joints");
  if (!jn.IsSequence() || jn.size() == 0)
    rd.fail(jn, jp, "non-empty list of joints expected, got " + kindOf(jn));
  if (jn.size() > static_cast<std::size_t>(kMaxJoints))
    rd.fail(jn, jp,
            "at most " + std::to_string(kMaxJoints) + " joints expected (kMaxJoints), got " +
                std::to_string(jn.size()));
  for (std::size_t k = 0; k < jn.size(); ++k)
    readChainJoint(rd, jn[k], jp + "[" + std::to_string(k) + "]", static_cast<int>(k), r);
  r.ee = readPose(rd, f.need("ee"), f.path("ee"));
  readChainExtras(rd, f, r);
}

// the robot of one agent: its type, then the fields that type has
void readRobot(const Reader& rd, const YAML::Node& rn, const std::string& rp, AgentSpec& a) {
  if (!rn.IsMap()) rd.fail(rn, rp, "map of fields expected, got " + kindOf(rn));
  const YAML::Node tn = rn["type"];
  if (!tn || tn.IsNull()) rd.fail(rn, rp + ".type", "missing required field");
  const std::string type = rd.text(tn, rp + ".type");
  if (type == "planar_mobile_manipulator") {
    a.type = RobotType::kPlanarMobileManipulator;
    const Fields r(rd, rn, rp,
                   {"type", "h", "l1", "l2", "base_mass", "link_mass", "link_radius",
                    "link_volume_radius", "base_size", "base_volume", "a1_limits", "a2_limits",
                    "base_speed_limit", "arm_speed_limit"});
    readPlanar(rd, r, a.planar);
  } else if (type == "floating_base_manipulator") {
    a.type = RobotType::kFloatingBaseManipulator;
    const Fields r(
        rd, rn, rp,
        {"type", "base_mass", "base_inertia", "base_volume", "base_buoyancy", "link_radius",
         "theta_limit", "arm_speed_limit", "nullspace_damping", "nullspace_stiffness", "arm"});
    readFloating(rd, r, a.floating);
  } else if (type == "chain") {
    a.type = RobotType::kChain;
    const Fields r(rd, rn, rp,
                   {"type", "joints", "ee", "task", "arm_joints", "arm_speed_limit",
                    "nullspace_damping", "nullspace_stiffness", "passive_damping"});
    readChain(rd, r, a.chain);
  } else if (type == "urdf") {
    a.type = RobotType::kChain;  // the URDF's chain: written out as one (the effective scenario)
    const Fields r(rd, rn, rp,
                   {"type", "file", "root_link", "ee_link", "ee", "base", "volumes", "unbounded",
                    "task", "arm_joints", "arm_speed_limit", "nullspace_damping",
                    "nullspace_stiffness", "passive_damping"});
    readUrdf(rd, r, a.chain);
  } else {
    rd.fail(tn, rp + ".type",
            "planar_mobile_manipulator, floating_base_manipulator, chain or urdf expected, got '" +
                type + "'");
  }
}

AgentSpec readAgent(const Reader& rd, const YAML::Node& n, const std::string& path, int index,
                    int m) {
  Fields f(rd, n, path, {"name", "robot", "grasp", "load_share", "limits", "q"});
  AgentSpec a;
  a.name =
      f.has("name") ? rd.text(f.get("name"), f.path("name")) : "agent" + std::to_string(index + 1);
  readRobot(rd, f.need("robot"), f.path("robot"), a);
  if (f.has("grasp")) {
    Fields g(rd, f.get("grasp"), f.path("grasp"), {"p_EO", "R_EO"});
    Grasp gr;
    gr.p_EO = rd.vec3(g.need("p_EO"), g.path("p_EO"));
    if (g.has("R_EO")) gr.R_EO = readRotation(rd, g.get("R_EO"), g.path("R_EO"));
    a.grasp = gr;
  }
  a.load_share = rd.number(f.need("load_share"), f.path("load_share"));
  {
    Fields l(rd, f.need("limits"), f.path("limits"), {"u_max", "du_max", "tau_max", "dtau_max"});
    a.u_max = rd.scalarOrList(l.need("u_max"), l.path("u_max"), m);
    if (l.has("du_max")) a.du_max = rd.number(l.get("du_max"), l.path("du_max"), true);
    // one per joint or one for every joint (the joint count is checked with the robot)
    auto joints = [&](const char* key, Eigen::VectorXd& v) {
      if (!l.has(key)) return;
      const YAML::Node jn = l.get(key);
      if (jn.IsScalar()) {
        v = Eigen::VectorXd::Constant(1, rd.positive(jn, l.path(key), true));
        return;
      }
      if (!jn.IsSequence() || jn.size() == 0 || jn.size() > static_cast<std::size_t>(kMaxJoints))
        rd.fail(jn, l.path(key),
                "number or list of 1 to " + std::to_string(kMaxJoints) + " numbers expected");
      v = rd.list(jn, l.path(key), static_cast<int>(jn.size()), true);
      for (Eigen::Index k = 0; k < v.size(); ++k)
        if (!(v(k) > 0.0))
          rd.fail(jn[static_cast<std::size_t>(k)], l.path(key) + "[" + std::to_string(k) + "]",
                  "positive number (or .inf) expected");
    };
    joints("tau_max", a.tau_max);
    joints("dtau_max", a.dtau_max);
  }
  if (f.has("q")) {
    const Eigen::VectorXd q = rd.list(f.get("q"), f.path("q"));
    if (q.size() > kMaxJoints)
      rd.fail(f.get("q"), f.path("q"),
              "at most " + std::to_string(kMaxJoints) + " joints expected");
    a.q = VecJ<double>(q);
  }
  return a;
}

// the top-level fields of the run: name, dt, horizon, duration, plant_dt, gravity
void readRun(const Reader& rd, const Fields& f, ScenarioSpec& s) {
  s.name = rd.text(f.need("name"), "name");
  if (const std::string p = nameProblem(s.name); !p.empty()) rd.fail(f.need("name"), "name", p);
  s.dt = rd.positive(f.need("dt"), "dt");
  s.horizon = rd.integer(f.need("horizon"), "horizon");
  s.duration = rd.positive(f.need("duration"), "duration");
  if (f.has("plant_dt")) s.plant_dt = rd.positive(f.get("plant_dt"), "plant_dt");
  if (f.has("gravity")) s.gravity = rd.vec3(f.get("gravity"), "gravity");
  if (f.has("fluid")) {
    // the fluid the robots move in (docs/scenario-format.md, "Fluid"): its density rho
    Fields fl(rd, f.get("fluid"), "fluid", {"density"});
    s.fluid_density = rd.positive(fl.need("density"), fl.path("density"));
  }
}

void readObject(const Reader& rd, const YAML::Node& n, ObjectSpec& ob) {
  Fields o(rd, n, "object", {"name", "mass", "size", "inertia", "volume", "task", "start", "goal"});
  if (o.has("name")) ob.name = rd.text(o.get("name"), o.path("name"));
  ob.mass = rd.positive(o.need("mass"), o.path("mass"));
  if (o.has("size")) {
    ob.size = rd.vec3(o.get("size"), o.path("size"));
    for (int k = 0; k < 3; ++k)
      if (!((*ob.size)(k) > 0.0))
        rd.fail(o.get("size"), o.path("size"), "positive dimensions expected");
  }
  if (o.has("inertia")) {
    ob.inertia = readInertia(rd, o.get("inertia"), o.path("inertia"));
  } else if (ob.size) {
    // solid box about its centre
    const Eigen::Vector3d sq = ob.size->cwiseProduct(*ob.size);
    ob.inertia =
        (ob.mass / 12.0 * Eigen::Vector3d(sq.y() + sq.z(), sq.x() + sq.z(), sq.x() + sq.y()))
            .asDiagonal();
  } else {
    rd.fail(o.node(), o.path("inertia"), "missing required field (give inertia or size)");
  }
  ob.volume = readEllipsoid(rd, o.need("volume"), o.path("volume"), false);
  ob.task = readTask(rd, o.need("task"), o.path("task"));
  const int m = static_cast<int>(ob.task.size());
  ob.start = rd.list(o.need("start"), o.path("start"), m);
  ob.goal = rd.list(o.need("goal"), o.path("goal"), m);
}

// `m`: the object's task dimension (the size of every agent's u_max)
void readAgents(const Reader& rd, const YAML::Node& ag, int m, std::vector<AgentSpec>& agents) {
  if (!ag.IsSequence()) rd.fail(ag, "agents", "list of agents expected, got " + kindOf(ag));
  if (ag.size() > static_cast<std::size_t>(kMaxAgents))
    rd.fail(ag, "agents",
            "between " + std::to_string(kMinAgents) + " and " + std::to_string(kMaxAgents) +
                " agents expected, got " + std::to_string(ag.size()));
  for (std::size_t i = 0; i < ag.size(); ++i)
    agents.push_back(
        readAgent(rd, ag[i], "agents[" + std::to_string(i) + "]", static_cast<int>(i), m));
}

void readObstacles(const Reader& rd, const YAML::Node& ob, std::vector<Ellipsoid>& obstacles) {
  if (!ob.IsSequence()) rd.fail(ob, "obstacles", "list of obstacles expected, got " + kindOf(ob));
  if (ob.size() > static_cast<std::size_t>(kMaxObstacles))
    rd.fail(ob, "obstacles",
            "at most " + std::to_string(kMaxObstacles) + " obstacles expected, got " +
                std::to_string(ob.size()));
  for (std::size_t j = 0; j < ob.size(); ++j)
    obstacles.push_back(readEllipsoid(rd, ob[j], "obstacles[" + std::to_string(j) + "]", true));
}

void readWeights(const Reader& rd, const YAML::Node& n, int m, ScenarioSpec& s) {
  Fields w(rd, n, "weights", {"Q", "R", "P", "track"});
  s.Q = rd.scalarOrList(w.need("Q"), w.path("Q"), 2 * m);
  s.R = rd.scalarOrList(w.need("R"), w.path("R"), m);
  s.P = rd.scalarOrList(w.need("P"), w.path("P"), 2 * m);
  s.track_weight = rd.scalarOrList(w.need("track"), w.path("track"), 2 * m);
}

void readEpsilons(const Reader& rd, const YAML::Node& n, ScenarioSpec& s) {
  Fields e(rd, n, "epsilons", {"terminal", "det", "joint", "clearance"});
  if (e.has("terminal")) s.epsilon_terminal = rd.number(e.get("terminal"), e.path("terminal"));
  if (e.has("det")) s.det_eps = rd.number(e.get("det"), e.path("det"));
  if (e.has("joint")) s.joint_eps = rd.number(e.get("joint"), e.path("joint"));
  if (e.has("clearance")) s.clearance = rd.number(e.get("clearance"), e.path("clearance"));
}

TerminalMode readTerminalMode(const Reader& rd, const YAML::Node& n, const std::string& path) {
  const std::string t = rd.text(n, path);
  if (t == "hard") return TerminalMode::kHard;
  if (t == "soft") return TerminalMode::kSoft;
  if (t == "off") return TerminalMode::kOff;
  rd.fail(n, path, "hard, soft or off expected, got '" + t + "'");
}

// the controller's numbers, then its switches (the order their errors are reported in)
void readController(const Reader& rd, const YAML::Node& n, ControllerSpec& cs) {
  Fields c(rd, n, "controller",
           {"terminal",
            "terminal_penalty",
            "substeps",
            "speed_margin",
            "position_margin",
            "det_margin",
            "brake_gain",
            "recovery",
            "recovery_penalty",
            "disturbance_gain",
            "track_tolerance",
            "gravity_compensated_cost",
            "lqr_terminal_weight",
            "carry_follower_volumes",
            "carry_lower_priority_volumes",
            "bound_follower_arm_speeds",
            "bound_follower_joints",
            "bound_follower_singularity",
            "exact_follower_kinematics",
            "bound_follower_inputs",
            "follower_input_margin",
            "bound_follower_input_rates",
            "soft_follower_inputs",
            "follower_input_penalty"});
  if (c.has("terminal")) cs.terminal = readTerminalMode(rd, c.get("terminal"), c.path("terminal"));
  auto number = [&](const char* key, double& v) {
    if (c.has(key)) v = rd.number(c.get(key), c.path(key));
  };
  number("terminal_penalty", cs.terminal_penalty);
  if (c.has("substeps")) cs.substeps = rd.integer(c.get("substeps"), c.path("substeps"));
  number("speed_margin", cs.speed_margin);
  number("position_margin", cs.position_margin);
  number("det_margin", cs.det_margin);
  number("brake_gain", cs.brake_gain);
  number("recovery_penalty", cs.recovery_penalty);
  number("disturbance_gain", cs.disturbance_gain);
  number("track_tolerance", cs.track_tolerance);
  auto flag = [&](const char* key, bool& v) {
    if (c.has(key)) v = rd.boolean(c.get(key), c.path(key));
  };
  flag("recovery", cs.recovery);
  flag("gravity_compensated_cost", cs.gravity_compensated_cost);
  flag("lqr_terminal_weight", cs.lqr_terminal_weight);
  flag("carry_follower_volumes", cs.carry_follower_volumes);
  flag("carry_lower_priority_volumes", cs.carry_lower_priority_volumes);
  flag("bound_follower_arm_speeds", cs.bound_follower_arm_speeds);
  flag("bound_follower_joints", cs.bound_follower_joints);
  flag("bound_follower_singularity", cs.bound_follower_singularity);
  flag("exact_follower_kinematics", cs.exact_follower_kinematics);
  flag("bound_follower_inputs", cs.bound_follower_inputs);
  number("follower_input_margin", cs.follower_input_margin);
  flag("bound_follower_input_rates", cs.bound_follower_input_rates);
  flag("soft_follower_inputs", cs.soft_follower_inputs);
  number("follower_input_penalty", cs.follower_input_penalty);
}

void readSolver(const Reader& rd, const YAML::Node& n, NlpSolverSettings& ss) {
  Fields c(rd, n, "solver",
           {"max_iterations", "tolerance", "constraint_tolerance", "max_cpu_time_s", "warm_start",
            "print_level"});
  if (c.has("max_iterations"))
    ss.max_iterations = rd.integer(c.get("max_iterations"), c.path("max_iterations"));
  if (c.has("tolerance")) ss.tolerance = rd.number(c.get("tolerance"), c.path("tolerance"));
  if (c.has("constraint_tolerance"))
    ss.constraint_tolerance =
        rd.number(c.get("constraint_tolerance"), c.path("constraint_tolerance"));
  if (c.has("max_cpu_time_s"))
    ss.max_cpu_time_s = rd.number(c.get("max_cpu_time_s"), c.path("max_cpu_time_s"));
  if (c.has("warm_start")) ss.warm_start = rd.boolean(c.get("warm_start"), c.path("warm_start"));
  if (c.has("print_level"))
    ss.print_level = rd.integer(c.get("print_level"), c.path("print_level"));
}

void readConvergence(const Reader& rd, const YAML::Node& n, ScenarioSpec& s) {
  Fields c(rd, n, "convergence", {"position", "orientation"});
  if (c.has("position")) s.converged_position = rd.number(c.get("position"), c.path("position"));
  if (c.has("orientation"))
    s.converged_orientation = rd.number(c.get("orientation"), c.path("orientation"));
}

double readNonNegative(const Reader& rd, const YAML::Node& n, const std::string& path) {
  const double v = rd.number(n, path);
  if (v < 0.0) rd.fail(n, path, "non-negative number expected, got '" + n.Scalar() + "'");
  return v;
}

// plant.weld: the MuJoCo welds' solref and solimp
void readWeld(const Reader& rd, const YAML::Node& n, const std::string& path, PlantSpec& ps) {
  Fields w(rd, n, path, {"solref", "solimp"});
  if (w.has("solref")) {
    ps.weld_solref = rd.list(w.get("solref"), w.path("solref"), 2);
    if (!(ps.weld_solref(0) > 0.0 && ps.weld_solref(1) > 0.0))
      rd.fail(w.get("solref"), w.path("solref"),
              "[time constant, damping ratio], both positive, expected");
  }
  if (w.has("solimp")) {
    ps.weld_solimp = rd.list(w.get("solimp"), w.path("solimp"), 3);
    const Eigen::Vector3d& v = ps.weld_solimp;
    if (!(v(0) > 0.0 && v(0) < 1.0 && v(1) > 0.0 && v(1) < 1.0 && v(2) > 0.0))
      rd.fail(w.get("solimp"), w.path("solimp"),
              "[d0, dwidth, width] with d0, dwidth in (0, 1) and width > 0 expected");
  }
}

void readMismatch(const Reader& rd, const YAML::Node& n, const std::string& path,
                  ModelMismatch& mismatch) {
  Fields mm(rd, n, path, {"mass_scale", "inertia_scale", "range"});
  if (mm.has("mass_scale"))
    mismatch.mass_scale = rd.positive(mm.get("mass_scale"), mm.path("mass_scale"));
  if (mm.has("inertia_scale"))
    mismatch.inertia_scale = rd.positive(mm.get("inertia_scale"), mm.path("inertia_scale"));
  if (mm.has("range")) {
    mismatch.range = readNonNegative(rd, mm.get("range"), mm.path("range"));
    if (!(mismatch.range < 1.0))
      rd.fail(mm.get("range"), mm.path("range"),
              "value in [0, 1) expected, got '" + mm.get("range").Scalar() + "'");
  }
}

void readPlant(const Reader& rd, const YAML::Node& n, PlantSpec& ps) {
  Fields c(rd, n, "plant",
           {"type", "mujoco_timestep", "weld", "joint_damping", "joint_friction", "mismatch",
            "noise", "seed"});
  if (c.has("type")) {
    ps.type = rd.text(c.get("type"), c.path("type"));
    if (ps.type != "rk4" && ps.type != "mujoco")
      rd.fail(c.get("type"), c.path("type"), "rk4 or mujoco expected, got '" + ps.type + "'");
  }
  if (c.has("weld")) readWeld(rd, c.get("weld"), c.path("weld"), ps);
  if (c.has("mujoco_timestep"))
    ps.mujoco_timestep = rd.positive(c.get("mujoco_timestep"), c.path("mujoco_timestep"));
  if (c.has("joint_damping"))
    ps.joint_damping = readNonNegative(rd, c.get("joint_damping"), c.path("joint_damping"));
  if (c.has("joint_friction")) {
    ps.joint_friction = readNonNegative(rd, c.get("joint_friction"), c.path("joint_friction"));
    if (ps.joint_friction > 0.0 && ps.type != "mujoco")
      rd.fail(c.get("joint_friction"), c.path("joint_friction"),
              "joint friction needs type mujoco (the rk4 plant has none)");
  }
  if (c.has("mismatch")) readMismatch(rd, c.get("mismatch"), c.path("mismatch"), ps.mismatch);
  if (c.has("noise")) {
    Fields nz(rd, c.get("noise"), c.path("noise"), {"q", "qd"});
    if (nz.has("q")) ps.noise_q = readNonNegative(rd, nz.get("q"), nz.path("q"));
    if (nz.has("qd")) ps.noise_qd = readNonNegative(rd, nz.get("qd"), nz.path("qd"));
  }
  if (c.has("seed")) {
    const int seed = rd.integer(c.get("seed"), c.path("seed"));
    if (seed < 0) rd.fail(c.get("seed"), c.path("seed"), "non-negative integer expected");
    ps.seed = static_cast<std::uint32_t>(seed);
  }
  ps.mismatch.seed = ps.seed;
}

// the whole file, section by section in the order of docs/scenario-format.md: the first error
// in this order is the one reported
ScenarioSpec readSpec(const Reader& rd, const YAML::Node& root) {
  Fields f(rd, root, "",
           {"name", "dt", "horizon", "duration", "plant_dt", "gravity", "fluid", "object", "agents",
            "obstacles", "weights", "epsilons", "controller", "solver", "convergence", "plant"});
  ScenarioSpec s;
  readRun(rd, f, s);
  readObject(rd, f.need("object"), s.object);
  const int m = static_cast<int>(s.object.task.size());
  readAgents(rd, f.need("agents"), m, s.agents);
  if (f.has("obstacles")) readObstacles(rd, f.get("obstacles"), s.obstacles);
  readWeights(rd, f.need("weights"), m, s);
  if (f.has("epsilons")) readEpsilons(rd, f.get("epsilons"), s);
  if (f.has("controller")) readController(rd, f.get("controller"), s.controller);
  if (f.has("solver")) readSolver(rd, f.get("solver"), s.solver);
  if (f.has("convergence")) readConvergence(rd, f.get("convergence"), s);
  if (f.has("plant")) readPlant(rd, f.get("plant"), s.plant);
  return s;
}

// ---- writing, through yaml-cpp's emitter ----

// a number in the shortest text that reads back to the same double (std::to_chars), infinities
// as the reader's .inf and -.inf
std::string num(double v) {
  if (std::isinf(v)) return v > 0 ? ".inf" : "-.inf";
  if (std::isnan(v)) return ".nan";
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

YAML::Emitter& key(YAML::Emitter& e, const char* k) {
  return e << YAML::Key << k << YAML::Value;
}
void number(YAML::Emitter& e, const char* k, double v) {
  key(e, k) << num(v);
}
void text(YAML::Emitter& e, const char* k, const std::string& t) {
  key(e, k) << YAML::DoubleQuoted << t;
}
void list(YAML::Emitter& e, const Eigen::VectorXd& v) {
  e << YAML::Flow << YAML::BeginSeq;
  for (Eigen::Index k = 0; k < v.size(); ++k) e << num(v(k));
  e << YAML::EndSeq;
}
void list(YAML::Emitter& e, const char* k, const Eigen::VectorXd& v) {
  key(e, k);
  list(e, v);
}
void matrix(YAML::Emitter& e, const char* k, const Eigen::Matrix3d& M) {
  key(e, k) << YAML::Flow << YAML::BeginSeq;
  for (int r = 0; r < 3; ++r) list(e, M.row(r).transpose());
  e << YAML::EndSeq;
}
void limits(YAML::Emitter& e, const char* k, double lo, double hi) {
  key(e, k) << YAML::Flow << YAML::BeginSeq << num(lo) << num(hi) << YAML::EndSeq;
}
// a block list's start: `[]` when it stays empty
void beginList(YAML::Emitter& e, const char* k, bool empty) {
  key(e, k) << (empty ? YAML::Flow : YAML::Block) << YAML::BeginSeq;
}

void writeEllipsoid(YAML::Emitter& e, const Ellipsoid& el) {
  e << YAML::BeginMap;
  list(e, "center", el.center);
  list(e, "semi_axes", el.semi_axes);
  matrix(e, "rotation", el.R);
  e << YAML::EndMap;
}

const char* const kTaskNames[6] = {"vx", "vy", "vz", "wx", "wy", "wz"};

void taskList(YAML::Emitter& e, const char* k, const std::vector<TaskComponent>& task) {
  key(e, k) << YAML::Flow << YAML::BeginSeq;
  for (const TaskComponent c : task) e << kTaskNames[static_cast<int>(c)];
  e << YAML::EndSeq;
}

void pose(YAML::Emitter& e, const char* k, const Pose& p) {
  key(e, k) << YAML::Flow << YAML::BeginMap;
  list(e, "p", p.p);
  matrix(e, "R", p.R);
  e << YAML::EndMap;
}

// buoyancy {volume, center} of a link
void writeBuoyancy(YAML::Emitter& e, const char* k, double volume, const Eigen::Vector3d& center) {
  key(e, k) << YAML::BeginMap;
  number(e, "volume", volume);
  list(e, "center", center);
  e << YAML::EndMap;
}

// joint k of a chain and the link it moves
void writeChainJoint(YAML::Emitter& e, const RobotModel& r, std::size_t k) {
  const Joint& j = r.joints[k];
  e << YAML::BeginMap;
  text(e, "name", j.name);
  key(e, "type") << (j.type == JointType::kRevolute ? "revolute" : "prismatic");
  list(e, "axis", j.axis);
  pose(e, "origin", j.origin);
  limits(e, "limits", j.lower, j.upper);
  number(e, "velocity_limit", j.velocity_limit);
  number(e, "effort_limit", j.effort_limit);
  number(e, "effort_rate_limit", j.effort_rate_limit);
  if (k < r.links.size()) {
    const Link& l = r.links[k];
    key(e, "link") << YAML::BeginMap;
    text(e, "name", l.name);
    number(e, "mass", l.mass);
    list(e, "com", l.com);
    matrix(e, "inertia", l.inertia);
    beginList(e, "volumes", l.volumes.empty());
    for (const Ellipsoid& v : l.volumes) writeEllipsoid(e, v);
    e << YAML::EndSeq;
    if (l.buoyancy_volume != 0.0 || !l.buoyancy_center.isZero(0.0))
      writeBuoyancy(e, "buoyancy", l.buoyancy_volume, l.buoyancy_center);
    e << YAML::EndMap;
  }
  e << YAML::EndMap;
}

// a chain robot in full (its task: the object's when it gives none)
void writeChain(YAML::Emitter& e, const RobotModel& r,
                const std::vector<TaskComponent>& object_task) {
  key(e, "type") << "chain";
  key(e, "joints") << YAML::BeginSeq;
  for (std::size_t k = 0; k < r.joints.size(); ++k) writeChainJoint(e, r, k);
  e << YAML::EndSeq;
  pose(e, "ee", r.ee);
  taskList(e, "task", r.task.empty() ? object_task : r.task);
  key(e, "arm_joints") << YAML::Flow << YAML::BeginSeq;
  for (const int a : r.arm_joints) {
    if (a >= 0 && a < r.nq())
      e << YAML::DoubleQuoted << r.joints[static_cast<std::size_t>(a)].name;
    else
      e << a;
  }
  e << YAML::EndSeq;
  number(e, "arm_speed_limit", r.arm_speed_limit);
  number(e, "nullspace_damping", r.nullspace_damping);
  number(e, "nullspace_stiffness", r.nullspace_stiffness);
  number(e, "passive_damping", r.passive_damping);
}

void writePlanar(YAML::Emitter& e, const PlanarMobileManipulatorParams& p) {
  key(e, "type") << "planar_mobile_manipulator";
  number(e, "h", p.h);
  number(e, "l1", p.l1);
  number(e, "l2", p.l2);
  number(e, "base_mass", p.base_mass);
  number(e, "link_mass", p.link_mass);
  number(e, "link_radius", p.link_radius);
  list(e, "base_size", p.base_size);
  list(e, "base_volume", p.base_volume);
  number(e, "link_volume_radius", p.link_volume_radius);
  limits(e, "a1_limits", p.a1_lower, p.a1_upper);
  limits(e, "a2_limits", p.a2_lower, p.a2_upper);
  number(e, "base_speed_limit", p.base_speed_limit);
  number(e, "arm_speed_limit", p.arm_speed_limit);
}

void writeFloating(YAML::Emitter& e, const FloatingBaseManipulatorParams& p) {
  key(e, "type") << "floating_base_manipulator";
  number(e, "base_mass", p.base_mass);
  matrix(e, "base_inertia", p.base_inertia);
  list(e, "base_volume", p.base_volume);
  if (p.base_buoyancy_volume != 0.0 || !p.base_buoyancy_center.isZero(0.0))
    writeBuoyancy(e, "base_buoyancy", p.base_buoyancy_volume, p.base_buoyancy_center);
  number(e, "link_radius", p.link_radius);
  number(e, "theta_limit", p.theta_limit);
  number(e, "arm_speed_limit", p.arm_speed_limit);
  number(e, "nullspace_damping", p.nullspace_damping);
  number(e, "nullspace_stiffness", p.nullspace_stiffness);
  beginList(e, "arm", p.arm.empty());
  for (const ArmJointSpec& j : p.arm) {
    e << YAML::BeginMap;
    list(e, "axis", j.axis);
    pose(e, "origin", j.origin);
    number(e, "length", j.length);
    number(e, "mass", j.mass);
    limits(e, "limits", j.lower, j.upper);
    if (j.buoyancy_volume != 0.0) number(e, "buoyancy_volume", j.buoyancy_volume);
    e << YAML::EndMap;
  }
  e << YAML::EndSeq;
}

// the robot of one agent: a preset by its parameters, a chain in full
void writeRobot(YAML::Emitter& e, const AgentSpec& a, const std::vector<TaskComponent>& task) {
  key(e, "robot") << YAML::BeginMap;
  if (a.type == RobotType::kPlanarMobileManipulator)
    writePlanar(e, a.planar);
  else if (a.type == RobotType::kFloatingBaseManipulator)
    writeFloating(e, a.floating);
  else
    writeChain(e, a.chain, task);
  e << YAML::EndMap;
}

// `a` with its robot written as a chain
AgentSpec expanded(const AgentSpec& a) {
  ProblemSpec one;
  one.agents = {a};
  expandRobotPresets(one);
  return one.agents.front();
}

void writeRun(YAML::Emitter& e, const ScenarioSpec& s) {
  text(e, "name", s.name);
  number(e, "dt", s.dt);
  key(e, "horizon") << s.horizon;
  number(e, "duration", s.duration);
  number(e, "plant_dt", s.plant_dt);
  list(e, "gravity", s.gravity);
  if (s.fluid_density > 0.0) {
    key(e, "fluid") << YAML::BeginMap;
    number(e, "density", s.fluid_density);
    e << YAML::EndMap;
  }
}

void writeObject(YAML::Emitter& e, const ObjectSpec& o) {
  key(e, "object") << YAML::BeginMap;
  text(e, "name", o.name);
  number(e, "mass", o.mass);
  if (o.size) list(e, "size", *o.size);
  matrix(e, "inertia", o.inertia);
  key(e, "volume");
  writeEllipsoid(e, o.volume);
  taskList(e, "task", o.task);
  list(e, "start", o.start);
  list(e, "goal", o.goal);
  e << YAML::EndMap;
}

// every agent with its effective (possibly derived) grasp and start configuration
void writeAgents(YAML::Emitter& e, const Scenario& sc, const YamlOptions& opts) {
  const ScenarioSpec& s = sc.spec();
  key(e, "agents") << YAML::BeginSeq;
  for (std::size_t i = 0; i < s.agents.size(); ++i) {
    const AgentSpec& a = s.agents[i];
    e << YAML::BeginMap;
    text(e, "name", a.name);
    writeRobot(e, opts.expand_robots ? expanded(a) : a, s.object.task);
    const Grasp& g = sc.team().grasps[i];
    key(e, "grasp") << YAML::BeginMap;
    list(e, "p_EO", g.p_EO);
    matrix(e, "R_EO", g.R_EO);
    e << YAML::EndMap;
    number(e, "load_share", a.load_share);
    key(e, "limits") << YAML::BeginMap;
    list(e, "u_max", a.u_max);
    number(e, "du_max", a.du_max);
    if (a.tau_max.size() > 0) list(e, "tau_max", a.tau_max);
    if (a.dtau_max.size() > 0) list(e, "dtau_max", a.dtau_max);
    e << YAML::EndMap;
    list(e, "q", sc.q0()[i]);
    e << YAML::EndMap;
  }
  e << YAML::EndSeq;
}

void writeObstacles(YAML::Emitter& e, const std::vector<Ellipsoid>& obstacles) {
  beginList(e, "obstacles", obstacles.empty());
  for (const Ellipsoid& el : obstacles) writeEllipsoid(e, el);
  e << YAML::EndSeq;
}

void writeWeightsAndEpsilons(YAML::Emitter& e, const ScenarioSpec& s) {
  key(e, "weights") << YAML::BeginMap;
  list(e, "Q", s.Q);
  list(e, "R", s.R);
  list(e, "P", s.P);
  list(e, "track", s.track_weight);
  e << YAML::EndMap;
  key(e, "epsilons") << YAML::BeginMap;
  number(e, "terminal", s.epsilon_terminal);
  number(e, "det", s.det_eps);
  number(e, "joint", s.joint_eps);
  number(e, "clearance", s.clearance);
  e << YAML::EndMap;
}

const char* terminalName(TerminalMode t) {
  return t == TerminalMode::kHard ? "hard" : (t == TerminalMode::kSoft ? "soft" : "off");
}

void writeController(YAML::Emitter& e, const ControllerSpec& c) {
  key(e, "controller") << YAML::BeginMap;
  key(e, "terminal") << terminalName(c.terminal);
  number(e, "terminal_penalty", c.terminal_penalty);
  key(e, "substeps") << c.substeps;
  number(e, "speed_margin", c.speed_margin);
  number(e, "position_margin", c.position_margin);
  number(e, "det_margin", c.det_margin);
  number(e, "brake_gain", c.brake_gain);
  key(e, "recovery") << c.recovery;
  number(e, "recovery_penalty", c.recovery_penalty);
  number(e, "disturbance_gain", c.disturbance_gain);
  number(e, "track_tolerance", c.track_tolerance);
  key(e, "gravity_compensated_cost") << c.gravity_compensated_cost;
  key(e, "lqr_terminal_weight") << c.lqr_terminal_weight;
  key(e, "carry_follower_volumes") << c.carry_follower_volumes;
  key(e, "carry_lower_priority_volumes") << c.carry_lower_priority_volumes;
  key(e, "bound_follower_arm_speeds") << c.bound_follower_arm_speeds;
  key(e, "bound_follower_joints") << c.bound_follower_joints;
  key(e, "bound_follower_singularity") << c.bound_follower_singularity;
  key(e, "exact_follower_kinematics") << c.exact_follower_kinematics;
  key(e, "bound_follower_inputs") << c.bound_follower_inputs;
  number(e, "follower_input_margin", c.follower_input_margin);
  key(e, "bound_follower_input_rates") << c.bound_follower_input_rates;
  key(e, "soft_follower_inputs") << c.soft_follower_inputs;
  number(e, "follower_input_penalty", c.follower_input_penalty);
  e << YAML::EndMap;
}

void writeSolverAndConvergence(YAML::Emitter& e, const ScenarioSpec& s) {
  const NlpSolverSettings& v = s.solver;
  key(e, "solver") << YAML::BeginMap;
  key(e, "max_iterations") << v.max_iterations;
  number(e, "tolerance", v.tolerance);
  number(e, "constraint_tolerance", v.constraint_tolerance);
  number(e, "max_cpu_time_s", v.max_cpu_time_s);
  key(e, "warm_start") << v.warm_start;
  key(e, "print_level") << v.print_level;
  e << YAML::EndMap;
  key(e, "convergence") << YAML::BeginMap;
  number(e, "position", s.converged_position);
  number(e, "orientation", s.converged_orientation);
  e << YAML::EndMap;
}

void writePlant(YAML::Emitter& e, const PlantSpec& p) {
  key(e, "plant") << YAML::BeginMap;
  key(e, "type") << p.type;
  number(e, "mujoco_timestep", p.mujoco_timestep);
  key(e, "weld") << YAML::BeginMap;
  list(e, "solref", p.weld_solref);
  list(e, "solimp", p.weld_solimp);
  e << YAML::EndMap;
  number(e, "joint_damping", p.joint_damping);
  number(e, "joint_friction", p.joint_friction);
  key(e, "mismatch") << YAML::BeginMap;
  number(e, "mass_scale", p.mismatch.mass_scale);
  number(e, "inertia_scale", p.mismatch.inertia_scale);
  number(e, "range", p.mismatch.range);
  e << YAML::EndMap;
  key(e, "noise") << YAML::BeginMap;
  number(e, "q", p.noise_q);
  number(e, "qd", p.noise_qd);
  e << YAML::EndMap;
  key(e, "seed") << p.seed;
  e << YAML::EndMap;
}

}  // namespace

std::string evaluateScenarioNumber(const std::string& text, double& value) {
  return Expression(text).evaluate(value);
}

ScenarioSpec parseScenarioSpec(const std::string& yaml, const std::string& source_name) {
  if (yaml.size() > kMaxScenarioBytes)
    throw ScenarioError(source_name + ": the scenario is " + std::to_string(yaml.size()) +
                        " bytes, at most " + std::to_string(kMaxScenarioBytes) +
                        " are accepted (a scenario file is a few kB)");
  checkNesting(yaml, source_name);
  YAML::Node root;
  try {
    root = YAML::Load(yaml);
  } catch (const YAML::DeepRecursion& e) {
    throw ScenarioError(source_name + ":" + std::to_string(e.mark.line + 1) +
                        ": YAML nesting too deep (" + std::to_string(e.depth()) + " levels)");
  } catch (const YAML::Exception& e) {
    throw ScenarioError(source_name + ":" + std::to_string(e.mark.line + 1) +
                        ": YAML syntax error: " + e.msg);
  }
  const Reader rd(source_name);
  try {
    return readSpec(rd, root);
  } catch (const YAML::Exception& e) {
    throw ScenarioError(source_name + ":" + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
}

Scenario loadScenarioString(const std::string& yaml, const std::string& source_name) {
  return buildScenario(parseScenarioSpec(yaml, source_name), source_name);
}

std::string readScenarioText(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (ec || !fs::exists(st))
    throw ScenarioError(path + ": cannot open the scenario file (" +
                        (ec ? ec.message() : std::string("no such file")) + ")");
  if (fs::is_directory(st)) throw ScenarioError(path + ": is a directory, not a scenario file");
  if (!fs::is_regular_file(st))
    throw ScenarioError(path + ": not a regular file (a scenario must be a regular YAML file)");
  const std::uintmax_t size = fs::file_size(path, ec);
  if (!ec && size > kMaxScenarioBytes)
    throw ScenarioError(path + ": the file is " + std::to_string(size) + " bytes, at most " +
                        std::to_string(kMaxScenarioBytes) +
                        " are accepted (a scenario file is a few kB)");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ScenarioError(path + ": cannot open the scenario file");
  // bounded read: the file may have grown since it was measured
  std::string text(kMaxScenarioBytes + 1, '\0');
  in.read(text.data(), static_cast<std::streamsize>(text.size()));
  if (in.bad()) throw ScenarioError(path + ": cannot read the scenario file");
  text.resize(static_cast<std::size_t>(in.gcount()));
  if (text.size() > kMaxScenarioBytes)
    throw ScenarioError(path + ": the file is larger than " + std::to_string(kMaxScenarioBytes) +
                        " bytes, the most accepted");
  return text;
}

Scenario loadScenarioFile(const std::string& path) {
  return loadScenarioString(readScenarioText(path), path);
}

std::string scenarioToYaml(const Scenario& sc, const YamlOptions& opts) {
  const ScenarioSpec& s = sc.spec();
  YAML::Emitter e;
  e << YAML::Comment("effective scenario: every field written, defaults filled in");
  e << YAML::BeginMap;
  writeRun(e, s);
  writeObject(e, s.object);
  writeAgents(e, sc, opts);
  writeObstacles(e, s.obstacles);
  writeWeightsAndEpsilons(e, s);
  writeController(e, s.controller);
  writeSolverAndConvergence(e, s);
  writePlant(e, s.plant);
  e << YAML::EndMap;
  if (!e.good()) throw std::logic_error("scenarioToYaml: YAML emitter: " + e.GetLastError());
  return std::string(e.c_str()) + "\n";
}

const char* paperScenarioYaml() {
  return kPaperScenarioYaml;
}

Scenario paperScenario() {
  return loadScenarioString(kPaperScenarioYaml, "scenarios/paper.yaml (built in)");
}

std::uint64_t scenarioDigest(const Scenario& sc) {
  std::uint64_t h = 0xcbf29ce484222325ull;  // FNV-1a 64
  for (const unsigned char c : scenarioToYaml(sc)) {
    h ^= c;
    h *= 0x100000001b3ull;
  }
  return h;
}

}  // namespace cotrans
