#include "view_command.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <vector>

#include <fmt/core.h>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "cotrans/io/files.hpp"
#include "cotrans/io/scenario_yaml.hpp"
#include "cotrans/model/robot_algorithms.hpp"
#include "cotrans/sim/scenario.hpp"
#include "trajectory_csv.hpp"
#include "viewer_assets.hpp"

namespace cotrans::app {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// the most frames the page carries (the trajectory is subsampled to at most this many)
constexpr int kMaxFrames = 1500;
// the most planning instants it carries
constexpr int kMaxPlanInstants = 1500;
// a summary.json larger than this is refused
constexpr std::uintmax_t kMaxSummaryBytes = std::uintmax_t{16} << 20;

// x rounded to 1e-4 (positions in m, quaternion entries): the page's numbers stay short
double r4(double x) {
  return std::round(x * 1e4) / 1e4;
}

json vec(const Eigen::Vector3d& v) {
  return json::array({r4(v.x()), r4(v.y()), r4(v.z())});
}

// a rotation as three.js's quaternion order [x, y, z, w]
json quat(const Eigen::Matrix3d& R) {
  const Eigen::Quaterniond q(R);
  return json::array({r4(q.x()), r4(q.y()), r4(q.z()), r4(q.w())});
}

void putPose(json& out, const Eigen::Vector3d& p, const Eigen::Matrix3d& R) {
  for (int k = 0; k < 3; ++k) out.push_back(r4(p(k)));
  const Eigen::Quaterniond q(R);
  for (const double c : {q.x(), q.y(), q.z(), q.w()}) out.push_back(r4(c));
}

json ellipsoidJson(const Ellipsoid& e) {
  return {{"c", vec(e.center)}, {"q", quat(e.R)}, {"a", vec(e.semi_axes)}};
}

// the box with a body's inertia (mass m, inertia I about the COM): its principal axes and the
// side lengths of the uniform box of that inertia (each at least 2 cm)
json inertiaBox(const Link& l) {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(l.inertia);
  const Eigen::Vector3d I = es.eigenvalues();
  Eigen::Matrix3d R = es.eigenvectors();
  if (R.determinant() < 0) R.col(2) = -R.col(2);
  Eigen::Vector3d side;
  for (int k = 0; k < 3; ++k) {
    const double s2 = 6.0 * (I((k + 1) % 3) + I((k + 2) % 3) - I(k)) / l.mass;
    side(k) = std::max(0.02, std::sqrt(std::max(0.0, s2)));
  }
  return {{"type", "box"}, {"c", vec(l.com)}, {"q", quat(R)}, {"size", vec(side)}};
}

// the radius of a link's rods: from its bounding ellipsoids, else 4 cm
double rodRadius(const Link& l) {
  double r = 0.04;
  for (const Ellipsoid& e : l.volumes)
    r = std::min(r, std::max(0.015, 0.35 * std::min(e.semi_axes.x(), e.semi_axes.y())));
  return r;
}

// link k's drawn shapes in its frame: a rod from its origin to the next joint (or the end
// effector), a ball at a revolute joint, and the inertia box of the first body with mass
json linkShapes(const RobotModel& r, int k, bool base) {
  const auto uk = static_cast<std::size_t>(k);
  const Link& l = r.links[uk];
  json shapes = json::array();
  const double rad = rodRadius(l);
  const Eigen::Vector3d to = k + 1 < r.nq() ? r.joints[uk + 1].origin.p : r.ee.p;
  if (to.norm() > 1e-6)
    shapes.push_back(
        {{"type", "rod"}, {"a", vec(Eigen::Vector3d::Zero())}, {"b", vec(to)}, {"r", r4(rad)}});
  if (r.joints[uk].type == JointType::kRevolute && !base)
    shapes.push_back(
        {{"type", "ball"}, {"c", vec(Eigen::Vector3d::Zero())}, {"r", r4(1.25 * rad)}});
  if (base) shapes.push_back(inertiaBox(l));
  return shapes;
}

json robotJson(const RobotModel& r) {
  json links = json::array();
  bool base_drawn = false;
  for (int k = 0; k < r.nq(); ++k) {
    const Link& l = r.links[static_cast<std::size_t>(k)];
    const bool base = !base_drawn && l.mass > 0.0;
    base_drawn = base_drawn || base;
    json volumes = json::array();
    for (const Ellipsoid& e : l.volumes) volumes.push_back(ellipsoidJson(e));
    links.push_back({{"name", l.name}, {"shapes", linkShapes(r, k, base)}, {"volumes", volumes}});
  }
  return {{"name", r.name}, {"links", links}};
}

// the object's goal position: the position rows of x_des, the start position elsewhere
json goalJson(const Scenario& sc, const Eigen::Vector3d& start) {
  Eigen::Vector3d g = start;
  const ObjectModel& o = sc.team().object;
  for (int r = 0; r < o.m(); ++r)
    if (o.taskRow(r) < 3) g(o.taskRow(r)) = sc.x_des()(r);
  return vec(g);
}

// what the page draws that does not move: robots, object, obstacles
json sceneJson(const Scenario& sc) {
  const TeamModel& team = sc.team();
  json robots = json::array();
  for (const RobotModel& r : team.robots) robots.push_back(robotJson(r));
  json obstacles = json::array();
  for (const Ellipsoid& o : sc.obstacles()) obstacles.push_back(ellipsoidJson(o));
  return {{"scenario", sc.name()},
          {"robots", robots},
          {"object", ellipsoidJson(team.object.volume)},
          {"obstacles", obstacles},
          {"dt", sc.dt()}};
}

// the columns of agent 1's pose error: position rows, angle rows
struct ErrorColumns {
  std::vector<std::size_t> position, angle;
};

ErrorColumns errorColumns(const NumericCsv& traj) {
  ErrorColumns e;
  for (const char* n : {"e1_x", "e1_y", "e1_z"})
    if (const auto c = traj.findColumn(n)) e.position.push_back(*c);
  for (const char* n : {"e1_phi", "e1_theta", "e1_psi"})
    if (const auto c = traj.findColumn(n)) e.angle.push_back(*c);
  return e;
}

double norm(const std::vector<double>& v, const std::vector<std::size_t>& cols) {
  double s = 0.0;
  for (const std::size_t c : cols) s += v[c] * v[c];
  return std::sqrt(s);
}

// one frame: [t, position error, angle error, per agent every link's pose and the end
// effector's (p, quaternion), the object's pose]
json frameJson(const Scenario& sc, std::vector<RobotData>& rd,
               const std::vector<std::vector<std::size_t>>& qcol, const ErrorColumns& ec,
               const std::vector<double>& v, double t, Eigen::Vector3d& p_O) {
  const TeamModel& team = sc.team();
  json f = json::array({r4(t), r4(norm(v, ec.position)), r4(norm(v, ec.angle))});
  for (int i = 0; i < team.agents(); ++i) {
    const auto ui = static_cast<std::size_t>(i);
    const RobotModel& r = team.robots[ui];
    VecJ<double> q(r.nq());
    for (int k = 0; k < r.nq(); ++k) q(k) = v[qcol[ui][static_cast<std::size_t>(k)]];
    forwardKinematics(r, rd[ui], q);
    for (int k = 0; k < r.nq(); ++k) putPose(f, rd[ui].p_link[k], rd[ui].R_link[k]);
    putPose(f, rd[ui].p_E, rd[ui].R_E);
  }
  p_O = rd[0].p_E + rd[0].R_E * team.grasps[0].p_EO;  // where the leader holds it
  putPose(f, p_O, rd[0].R_E * team.grasps[0].R_EO);
  return f;
}

// trajectory.csv (every row checked, as `cotrans render` reads it) as at most kMaxFrames
// frames, evenly spaced in time, the last sample always among them
json readFrames(const Scenario& sc, const fs::path& dir, Eigen::Vector3d& start) {
  NumericCsv traj(dir / "trajectory.csv", kMaxTrajectoryCsvBytes, "trajectory file");
  const std::size_t tcol = traj.column("t");
  const std::vector<std::vector<std::size_t>> qcol = jointColumns(sc.team(), traj);
  const ErrorColumns ec = errorColumns(traj);
  std::vector<RobotData> rd;
  for (const RobotModel& r : sc.team().robots) rd.emplace_back(r);
  const double frame_dt = std::max(sc.dt() / 4, sc.duration() / (kMaxFrames - 1));
  json frames = json::array();
  std::vector<double> v, last;
  double next_t = -1.0, t_last = 0.0;
  Eigen::Vector3d p_O;
  bool pending = false;
  while (traj.next(v, tcol)) {
    const double t = v[tcol];
    pending = true;
    last = v;
    t_last = t;
    if (t + 1e-9 < next_t || static_cast<int>(frames.size()) >= kMaxFrames - 1) continue;
    next_t = t + frame_dt;
    frames.push_back(frameJson(sc, rd, qcol, ec, v, t, p_O));
    if (frames.size() == 1) start = p_O;
    pending = false;
  }
  if (frames.empty()) throw std::runtime_error(traj.path().string() + ": no sample rows");
  if (pending) frames.push_back(frameJson(sc, rd, qcol, ec, last, t_last, p_O));
  return frames;
}

// plans.csv's columns, in the order readPlans uses them
constexpr const char* kPlanColumns[] = {"t",    "agent", "node", "pE_x", "pE_y",
                                        "pE_z", "pO_x",  "pO_y", "pO_z"};

// one row of plans.csv checked: agent an integer in [1, N], node an integer in [0, horizon]
void checkPlanRow(const NumericCsv& plans, double a, double k, int N, int horizon) {
  if (a != std::floor(a) || a < 1 || a > N)
    throw std::runtime_error(plans.where() + "column 'agent': an integer from 1 to " +
                             std::to_string(N) + " expected, got " + fmt::format("{}", a));
  if (k != std::floor(k) || k < 0 || k > horizon)
    throw std::runtime_error(plans.where() + "column 'node': an integer from 0 to " +
                             std::to_string(horizon) + " expected, got " + fmt::format("{}", k));
}

// the planning instants kept (at most kMaxPlanInstants, evenly picked) as the page's JSON
json plansJson(const std::vector<double>& times,
               const std::vector<std::vector<std::vector<double>>>& instants, int nodes) {
  const std::size_t stride = times.size() / kMaxPlanInstants + 1;
  json out = {{"nodes", nodes}, {"t", json::array()}, {"p", json::array()}};
  for (std::size_t j = 0; j < times.size(); j += stride) {
    out["t"].push_back(r4(times[j]));
    json agents = json::array();
    for (const std::vector<double>& a : instants[j]) {
      json flat = json::array();
      for (const double x : a) flat.push_back(std::isfinite(x) ? json(r4(x)) : json(nullptr));
      agents.push_back(flat);
    }
    out["p"].push_back(agents);
  }
  return out;
}

// plans.csv, when the run wrote one (every row checked): per planning instant, per agent the
// predicted end-effector and object positions over the horizon [pE_0..pE_N, pO_0..pO_N] (flat
// x, y, z; null where the file has no node); null without the file
json readPlans(const Scenario& sc, const fs::path& dir) {
  const fs::path path = dir / "plans.csv";
  if (!fs::exists(fs::symlink_status(path))) return nullptr;
  NumericCsv plans(path, kMaxTrajectoryCsvBytes, "plans file");
  std::size_t col[9];
  for (std::size_t c = 0; c < 9; ++c) col[c] = plans.column(kPlanColumns[c]);
  const int N = sc.team().agents();
  const auto nodes = static_cast<std::size_t>(std::max(1, sc.settingsOf(0).horizon) + 1);
  std::vector<double> times;
  std::vector<std::vector<std::vector<double>>> instants;  // [instant][agent][pE..., pO...]
  std::vector<double> v;
  while (plans.next(v, col[0])) {
    checkPlanRow(plans, v[col[1]], v[col[2]], N, static_cast<int>(nodes) - 1);
    if (times.empty() || v[col[0]] != times.back()) {
      times.push_back(v[col[0]]);
      instants.emplace_back(static_cast<std::size_t>(N));
    }
    std::vector<double>& a = instants.back()[static_cast<std::size_t>(v[col[1]]) - 1];
    a.resize(6 * nodes, std::nan(""));
    const auto k = static_cast<std::size_t>(v[col[2]]);
    for (std::size_t c = 0; c < 3; ++c) {
      a[3 * k + c] = v[col[3 + c]];
      a[3 * nodes + 3 * k + c] = v[col[6 + c]];
    }
  }
  return plansJson(times, instants, static_cast<int>(nodes));
}

// summary.json: a JSON object (what the page shows of it: convergence, controller, solver)
json readSummary(const fs::path& dir) {
  const fs::path path = dir / "summary.json";
  checkInputFile(path, kMaxSummaryBytes, "summary file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read '" + path.string() + "'");
  json j;
  try {
    j = json::parse(in);
  } catch (const json::exception& e) {
    throw std::runtime_error(path.string() + ": not JSON: " + e.what());
  }
  if (!j.is_object()) throw std::runtime_error(path.string() + ": a JSON object expected");
  json out = json::object();
  for (const char* k : {"controller", "solver", "plant", "converged", "time_to_converge_s"}) {
    if (!j.contains(k)) throw std::runtime_error(path.string() + ": no field '" + k + "'");
    out[k] = j[k];
  }
  return out;
}

// text safe inside a <script> element: no "</" (JSON allows "<\/")
std::string scriptSafe(std::string s) {
  for (std::size_t p = s.find("</"); p != std::string::npos; p = s.find("</", p + 3))
    s.replace(p, 2, "<\\/");
  return s;
}

// a JavaScript module as a data: URL (base64)
std::string dataUrl(std::string_view js) {
  static const char* const digits =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out = "data:text/javascript;base64,";
  out.reserve(out.size() + (js.size() + 2) / 3 * 4);
  for (std::size_t i = 0; i < js.size(); i += 3) {
    const std::size_t n = std::min<std::size_t>(3, js.size() - i);
    unsigned b = 0;
    for (std::size_t k = 0; k < 3; ++k)
      b = (b << 8) | (k < n ? static_cast<unsigned char>(js[i + k]) : 0u);
    for (std::size_t k = 0; k < 4; ++k) out += k <= n ? digits[(b >> (18 - 6 * k)) & 63u] : '=';
  }
  return out;
}

// the page: the viewer's template with the import map of the inlined three.js and the data
std::string pageHtml(const json& data) {
  if (threeModuleJs().empty())
    throw std::runtime_error(
        "view: this cotrans was built without three.js (tools/viewer/node_modules): run "
        "scripts/install-deps.sh, then configure and build again");
  const json importmap = {
      {"imports",
       {{"three", dataUrl(threeModuleJs())},
        {"three/addons/controls/OrbitControls.js", dataUrl(orbitControlsJs())}}}};
  std::string html(viewerHtml());
  auto put = [&html](const std::string& token, const std::string& text) {
    const std::size_t p = html.find(token);
    if (p == std::string::npos) throw std::logic_error("viewer.html: no " + token);
    html.replace(p, token.size(), text);
  };
  put("__COTRANS_IMPORTMAP__", scriptSafe(importmap.dump()));
  put("__COTRANS_DATA__", scriptSafe(data.dump(-1, ' ', false, json::error_handler_t::replace)));
  return html;
}

}  // namespace

int viewRun(const std::string& dir_name, const std::string& out) {
  const fs::path dir(dir_name);
  if (!fs::is_directory(dir))
    throw std::invalid_argument("view: '" + dir_name + "' is not a run directory");
  const Scenario sc = loadScenarioFile((dir / "scenario.yaml").string());
  json data = sceneJson(sc);
  data["summary"] = readSummary(dir);
  Eigen::Vector3d start = Eigen::Vector3d::Zero();
  data["frames"] = readFrames(sc, dir, start);
  data["goal"] = goalJson(sc, start);
  data["plans"] = readPlans(sc, dir);
  const fs::path file = out.empty() ? dir / "view.html" : fs::path(out);
  writeFileAtomic(file, pageHtml(data));
  std::cout << "wrote " << file.string() << " (" << data["frames"].size() << " frames)\n";
  return 0;
}

}  // namespace cotrans::app
