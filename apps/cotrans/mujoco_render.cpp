#include "mujoco_render.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

#include <fmt/core.h>
#include <zlib.h>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "cotrans/io/files.hpp"
#include "cotrans/model/mjcf.hpp"
#include "cotrans/model/robot_algorithms.hpp"
#include "cotrans/sim/mujoco_model.hpp"
#include "trajectory_csv.hpp"

#if COTRANS_HAS_OSMESA
#include <GL/osmesa.h>
#include <mujoco/mujoco.h>
#endif

namespace cotrans::app {

namespace fs = std::filesystem;

namespace {

void putU32(std::string& s, std::uint32_t v) {
  for (int k = 3; k >= 0; --k) s += static_cast<char>((v >> (8 * k)) & 0xffu);
}

// one PNG chunk: length, type, data, CRC of type and data
void putChunk(std::string& png, const char* type, const std::string& data) {
  putU32(png, static_cast<std::uint32_t>(data.size()));
  const std::string body = std::string(type, 4) + data;
  png += body;
  putU32(png, static_cast<std::uint32_t>(crc32(0L, reinterpret_cast<const Bytef*>(body.data()),
                                               static_cast<uInt>(body.size()))));
}

}  // namespace

void writePng(const fs::path& path, int w, int h, const std::vector<unsigned char>& rgb) {
  const auto stride = static_cast<std::size_t>(w) * 3;
  if (w <= 0 || h <= 0 || rgb.size() != stride * static_cast<std::size_t>(h))
    throw std::invalid_argument("writePng: " + path.string() + ": bad image size");
  std::string raw;  // each row: filter type 0 (none), then its pixels
  raw.reserve((stride + 1) * static_cast<std::size_t>(h));
  for (int y = 0; y < h; ++y) {
    raw += '\0';
    raw.append(reinterpret_cast<const char*>(rgb.data()) + static_cast<std::size_t>(y) * stride,
               stride);
  }
  uLongf zlen = compressBound(static_cast<uLong>(raw.size()));
  std::string z(zlen, '\0');
  if (compress2(reinterpret_cast<Bytef*>(z.data()), &zlen,
                reinterpret_cast<const Bytef*>(raw.data()), static_cast<uLong>(raw.size()),
                6) != Z_OK)
    throw std::runtime_error("writePng: " + path.string() + ": zlib failed");
  z.resize(zlen);
  std::string png = "\x89PNG\r\n\x1a\n";
  std::string ihdr;
  putU32(ihdr, static_cast<std::uint32_t>(w));
  putU32(ihdr, static_cast<std::uint32_t>(h));
  ihdr += std::string("\x08\x02\x00\x00\x00", 5);  // 8 bits, RGB, deflate, no filter, no interlace
  putChunk(png, "IHDR", ihdr);
  putChunk(png, "IDAT", z);
  putChunk(png, "IEND", "");
  writeFileAtomic(path, png);
}

#if !COTRANS_HAS_OSMESA

bool mujocoRendererBuilt() {
  return false;
}

MujocoRenderOutput renderRunMujoco(const Scenario&, const fs::path&) {
  throw RendererUnavailable(
      "this cotrans was built without OSMesa (libosmesa6-dev, pkg-config osmesa)");
}

#else

bool mujocoRendererBuilt() {
  return true;
}

namespace {

constexpr int kWidth = 800, kHeight = 600;
constexpr double kFrameDt = 0.2;  // simulated seconds per frame, as the matplotlib renderer

// an OSMesa context (software OpenGL, no display) current on this thread while it lives
class OffscreenGl {
 public:
  OffscreenGl() : buffer_(static_cast<std::size_t>(kWidth) * kHeight * 4) {
    ctx_ = OSMesaCreateContextExt(OSMESA_RGBA, 24, 8, 0, nullptr);
    if (ctx_ == nullptr) throw RendererUnavailable("OSMesaCreateContextExt failed");
    if (!OSMesaMakeCurrent(ctx_, buffer_.data(), GL_UNSIGNED_BYTE, kWidth, kHeight)) {
      OSMesaDestroyContext(ctx_);
      throw RendererUnavailable("OSMesaMakeCurrent failed");
    }
  }
  OffscreenGl(const OffscreenGl&) = delete;
  OffscreenGl& operator=(const OffscreenGl&) = delete;
  ~OffscreenGl() { OSMesaDestroyContext(ctx_); }

 private:
  OSMesaContext ctx_ = nullptr;
  std::vector<unsigned char> buffer_;
};

// the team's MJCF with what a picture needs: the offscreen size, a floor, lights
std::string sceneXml(const Scenario& sc) {
  std::string xml = teamToMjcf(sc.team(), sc.obstacles());
  const std::string head = "<mujoco model=\"team\">\n";
  const std::size_t at = xml.find(head);
  if (at == std::string::npos) throw std::runtime_error("render: unexpected MJCF");
  xml.insert(at + head.size(),
             fmt::format("  <visual><global offwidth=\"{}\" offheight=\"{}\"/>"
                         "<quality shadowsize=\"2048\"/><headlight ambient=\"0.25 0.25 0.25\" "
                         "diffuse=\"0.45 0.45 0.45\"/></visual>\n"
                         "  <asset><texture name=\"grid\" type=\"2d\" builtin=\"checker\" "
                         "rgb1=\"0.52 0.55 0.6\" rgb2=\"0.42 0.45 0.5\" width=\"256\" "
                         "height=\"256\"/><material name=\"floor\" texture=\"grid\" "
                         "texrepeat=\"8 8\" reflectance=\"0.05\"/></asset>\n",
                         kWidth, kHeight));
  const std::string wb = "<worldbody>\n";
  const std::size_t w = xml.find(wb);
  xml.insert(w + wb.size(),
             "    <light directional=\"true\" pos=\"0 0 6\" dir=\"0.3 0.2 -1\" "
             "diffuse=\"0.6 0.6 0.6\" castshadow=\"true\"/>\n"
             "    <geom name=\"floor\" type=\"plane\" size=\"20 20 0.1\" material=\"floor\" "
             "contype=\"0\" conaffinity=\"0\"/>\n");
  return xml;
}

const std::array<std::array<float, 4>, 6> kAgentColours = {{{0.12f, 0.47f, 0.71f, 1.f},
                                                            {0.17f, 0.63f, 0.17f, 1.f},
                                                            {0.58f, 0.40f, 0.74f, 1.f},
                                                            {0.09f, 0.75f, 0.81f, 1.f},
                                                            {0.74f, 0.74f, 0.13f, 1.f},
                                                            {0.55f, 0.34f, 0.29f, 1.f}}};

// one more geom in the scene (none when it is full)
mjvGeom* addGeom(mjvScene& scn, int type, const Eigen::Vector3d& size, const Eigen::Vector3d& pos,
                 const Eigen::Matrix3d& R, const std::array<float, 4>& rgba) {
  if (scn.ngeom >= scn.maxgeom) return nullptr;
  mjvGeom* g = &scn.geoms[scn.ngeom++];
  const Eigen::Matrix<double, 3, 3, Eigen::RowMajor> Rr = R;
  mjv_initGeom(g, type, size.data(), pos.data(), Rr.data(), rgba.data());
  g->category = mjCAT_DECOR;
  return g;
}

void addRod(mjvScene& scn, const Eigen::Vector3d& a, const Eigen::Vector3d& b, double r,
            const std::array<float, 4>& rgba) {
  if ((b - a).norm() < 1e-6) return;
  mjvGeom* g = addGeom(scn, mjGEOM_CAPSULE, Eigen::Vector3d::Constant(r), a,
                       Eigen::Matrix3d::Identity(), rgba);
  if (g != nullptr) mjv_makeConnector(g, mjGEOM_CAPSULE, r, a(0), a(1), a(2), b(0), b(1), b(2));
}

// the radius of a link's rods: from its bounding ellipsoids, else 4 cm (as cotrans view)
double rodRadius(const Link& l) {
  double r = 0.04;
  for (const Ellipsoid& e : l.volumes)
    r = std::min(r, std::max(0.015, 0.35 * std::min(e.semi_axes.x(), e.semi_axes.y())));
  return r;
}

// the body of a link with mass as the uniform box of its inertia (principal axes), in its frame
void addInertiaBox(mjvScene& scn, const Link& l, const Eigen::Vector3d& p, const Eigen::Matrix3d& R,
                   const std::array<float, 4>& rgba) {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(l.inertia);
  const Eigen::Vector3d I = es.eigenvalues();
  Eigen::Matrix3d P = es.eigenvectors();
  if (P.determinant() < 0) P.col(2) = -P.col(2);
  Eigen::Vector3d half;
  for (int k = 0; k < 3; ++k) {
    const double s2 = 6.0 * (I((k + 1) % 3) + I((k + 2) % 3) - I(k)) / l.mass;
    half(k) = 0.5 * std::max(0.02, std::sqrt(std::max(0.0, s2)));
  }
  addGeom(scn, mjGEOM_BOX, half, p + R * l.com, R * P, rgba);
}

// every robot's links at the joint angles of rd: a rod from each joint from the base on to the
// next (or the end effector), a ball at each revolute joint, the inertia box of the base (the
// first body with mass)
void addRobots(mjvScene& scn, const Scenario& sc, const std::vector<RobotData>& rd) {
  const TeamModel& team = sc.team();
  for (int i = 0; i < team.agents(); ++i) {
    const auto ui = static_cast<std::size_t>(i);
    const RobotModel& r = team.robots[ui];
    const std::array<float, 4>& col = kAgentColours[ui % kAgentColours.size()];
    bool base_drawn = false;
    for (int k = 0; k < r.nq(); ++k) {
      const auto uk = static_cast<std::size_t>(k);
      const Link& l = r.links[uk];
      const double rad = rodRadius(l);
      const Eigen::Vector3d a = rd[ui].p_link[uk];
      const Eigen::Vector3d b =
          k + 1 < r.nq() ? Eigen::Vector3d(rd[ui].p_link[uk + 1]) : Eigen::Vector3d(rd[ui].p_E);
      const bool base = !base_drawn && l.mass > 0.0;
      // the massless links before the base are the base's virtual joints (slides, a floating
      // base's six): nothing drawn
      if (!base_drawn && !base) continue;
      addRod(scn, a, b, rad, col);
      if (r.joints[uk].type == JointType::kRevolute && !base)
        addGeom(scn, mjGEOM_SPHERE, Eigen::Vector3d::Constant(1.25 * rad), a,
                Eigen::Matrix3d::Identity(), {0.25f, 0.25f, 0.28f, 1.f});
      if (base) addInertiaBox(scn, l, a, rd[ui].R_link[uk], col);
      base_drawn = base_drawn || base;
    }
  }
}

// what the frames are drawn from: the logged rows kept (one per kFrameDt), the object's path
struct RunFrames {
  std::vector<double> t;
  std::vector<std::vector<double> > rows;
  std::vector<std::vector<std::size_t> > qcol;
  double t_converged = -1.0;  ///< summary.json time_to_converge_s (-1: did not converge)
};

// summary.json's time_to_converge_s (-1: the run did not converge)
double convergenceTime(const fs::path& dir) {
  const fs::path sp = dir / "summary.json";
  checkInputFile(sp, kMaxTrajectoryCsvBytes, "summary file");
  std::ifstream in(sp);
  const nlohmann::json s = nlohmann::json::parse(in, nullptr, false);
  if (!s.is_object()) throw std::runtime_error(sp.string() + ": not a JSON object");
  if (s.contains("time_to_converge_s") && s["time_to_converge_s"].is_number())
    return s["time_to_converge_s"].get<double>();
  return -1.0;
}

// trajectory.csv (every row checked, as the matplotlib renderer's input) at one row per
// kFrameDt, up to 5 s after convergence
RunFrames readRunFrames(const Scenario& sc, const fs::path& dir) {
  RunFrames f;
  NumericCsv traj(dir / "trajectory.csv", kMaxTrajectoryCsvBytes, "trajectory file");
  const std::size_t tcol = traj.column("t");
  f.qcol = jointColumns(sc.team(), traj);
  std::vector<double> v;
  double next_t = 0.0;
  while (traj.next(v, tcol)) {
    const double t = v[tcol];
    if (t + 1e-9 < next_t) continue;
    next_t = t + kFrameDt;
    f.t.push_back(t);
    f.rows.push_back(v);
  }
  if (f.rows.empty()) throw std::runtime_error(traj.path().string() + ": no sample rows");
  f.t_converged = convergenceTime(dir);
  std::size_t n = 0;
  while (n < f.t.size() && (f.t_converged < 0.0 || f.t[n] <= f.t_converged + 5.0 + 1e-9)) ++n;
  f.t.resize(std::max<std::size_t>(n, 1));
  f.rows.resize(f.t.size());
  return f;
}

// the MuJoCo model of the run, posed frame by frame
class PosedTeam {
 public:
  explicit PosedTeam(const Scenario& sc) : sc_(sc), model_(sceneXml(sc)) {
    const TeamModel& team = sc.team();
    for (const RobotModel& r : team.robots) rd_.emplace_back(r);
    for (int i = 0; i < team.agents(); ++i) {
      std::vector<int> adr;
      for (const Joint& j : team.robots[static_cast<std::size_t>(i)].joints) {
        const int id =
            mj_name2id(model_.model(), mjOBJ_JOINT, (teamAgentPrefix(i) + j.name).c_str());
        if (id < 0)
          throw std::runtime_error("render: no MuJoCo joint " + teamAgentPrefix(i) + j.name);
        adr.push_back(model_.model()->jnt_qposadr[id]);
      }
      qadr_.push_back(adr);
    }
    const int obj = mj_name2id(model_.model(), mjOBJ_JOINT, kMjcfObjectName);
    if (obj < 0) throw std::runtime_error("render: no MuJoCo joint for the object");
    object_adr_ = model_.model()->jnt_qposadr[obj];
  }

  // qpos from the logged row (every joint; the object where agent 1 holds it), then the
  // kinematics; returns the object's position
  Eigen::Vector3d pose(const RunFrames& f, std::size_t k) {
    const TeamModel& team = sc_.team();
    mjData* d = model_.data();
    for (int i = 0; i < team.agents(); ++i) {
      const auto ui = static_cast<std::size_t>(i);
      const RobotModel& r = team.robots[ui];
      VecJ<double> q(r.nq());
      for (int j = 0; j < r.nq(); ++j) {
        q(j) = f.rows[k][f.qcol[ui][static_cast<std::size_t>(j)]];
        d->qpos[qadr_[ui][static_cast<std::size_t>(j)]] = q(j);
      }
      forwardKinematics(r, rd_[ui], q);
    }
    const Eigen::Vector3d p_O = rd_[0].p_E + rd_[0].R_E * team.grasps[0].p_EO;
    const Eigen::Quaterniond qO(Eigen::Matrix3d(rd_[0].R_E * team.grasps[0].R_EO));
    const std::array<double, 7> free = {p_O.x(), p_O.y(), p_O.z(), qO.w(), qO.x(), qO.y(), qO.z()};
    for (std::size_t c = 0; c < free.size(); ++c)
      d->qpos[object_adr_ + static_cast<int>(c)] = free[c];
    mj_kinematics(model_.model(), d);
    mj_camlight(model_.model(), d);
    return p_O;
  }

  MujocoModel& model() { return model_; }
  const Scenario& scenario() const { return sc_; }
  const std::vector<RobotData>& robots() const { return rd_; }

 private:
  const Scenario& sc_;
  MujocoModel model_;
  std::vector<RobotData> rd_;
  std::vector<std::vector<int> > qadr_;
  int object_adr_ = 0;
};

// the camera on the workspace: every geom's bounding sphere over every frame in view
mjvCamera workspaceCamera(PosedTeam& team, const RunFrames& f) {
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e9), hi = Eigen::Vector3d::Constant(-1e9);
  const mjModel* m = team.model().model();
  const mjData* d = team.model().data();
  for (std::size_t k = 0; k < f.rows.size(); ++k) {
    team.pose(f, k);
    for (int g = 0; g < m->ngeom; ++g) {
      if (m->geom_type[g] == mjGEOM_PLANE) continue;  // the floor
      const Eigen::Vector3d c(d->geom_xpos[3 * g], d->geom_xpos[3 * g + 1],
                              d->geom_xpos[3 * g + 2]);
      const double r = std::min(m->geom_rbound[g], 2.0);
      lo = lo.cwiseMin((c.array() - r).matrix());
      hi = hi.cwiseMax((c.array() + r).matrix());
    }
  }
  mjvCamera cam;
  mjv_defaultCamera(&cam);
  cam.type = mjCAMERA_FREE;
  const Eigen::Vector3d mid = 0.5 * (lo + hi);
  for (int c = 0; c < 3; ++c) cam.lookat[c] = mid(c);
  const double extent = std::max((hi - lo).head<2>().norm(), 0.5);
  cam.distance = 0.5 * extent / std::tan(0.5 * m->vis.global.fovy * std::numbers::pi / 180.0);
  cam.azimuth = -60.0;
  cam.elevation = -40.0;
  return cam;
}

// the five key frames' indices: start, 1/4, 1/2, 3/4 of the way to convergence, the last
std::vector<std::size_t> keyFrames(const RunFrames& f) {
  const double t_move = f.t_converged >= 0.0 ? f.t_converged : f.t.back();
  std::vector<std::size_t> keys;
  for (const double q : {0.0, 0.25, 0.5, 0.75}) {
    std::size_t best = 0;
    for (std::size_t k = 0; k < f.t.size(); ++k)
      if (std::abs(f.t[k] - q * t_move) < std::abs(f.t[best] - q * t_move)) best = k;
    keys.push_back(best);
  }
  keys.push_back(f.t.size() - 1);
  std::sort(keys.begin(), keys.end());
  keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
  return keys;
}

std::string shellQuoted(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

// run.mp4 and run.gif from the frames (the matplotlib renderer's ffmpeg settings); false when
// ffmpeg is missing
bool makeVideos(const fs::path& out, std::vector<std::string>& written) {
  if (std::system("command -v ffmpeg >/dev/null 2>&1") != 0) return false;
  const std::string pattern = shellQuoted((out / "frames" / "frame_%05d.png").string());
  const std::string q = "ffmpeg -hide_banner -loglevel error -y -framerate 15 -i " + pattern;
  const fs::path mp4 = out / "run.mp4", gif = out / "run.gif";
  std::fflush(stdout);
  if (std::system((q + " -c:v libx264 -pix_fmt yuv420p -vf 'scale=trunc(iw/2)*2:trunc(ih/2)*2' " +
                   shellQuoted(mp4.string()))
                      .c_str()) != 0)
    throw std::runtime_error("render: ffmpeg failed on " + mp4.string());
  written.push_back(mp4.string());
  if (std::system((q +
                   " -vf 'fps=7.5,scale=400:-1:flags=lanczos,split[a][b];[a]palettegen=max_colors="
                   "64[p];[b][p]paletteuse=dither=bayer' " +
                   shellQuoted(gif.string()))
                      .c_str()) != 0)
    throw std::runtime_error("render: ffmpeg failed on " + gif.string());
  written.push_back(gif.string());
  return true;
}

// the MuJoCo viewer's state of one run: scene, options, the GL resources
struct Renderer {
  mjvScene scn;
  mjvOption opt;
  mjrContext con;
  explicit Renderer(const mjModel* m) {
    mjv_defaultScene(&scn);
    mjv_defaultOption(&opt);
    mjr_defaultContext(&con);
    mjv_makeScene(m, &scn, 4000);
    mjr_makeContext(m, &con, mjFONTSCALE_150);
    if (con.offFBO == 0) {
      freeAll();
      throw RendererUnavailable("mjr_makeContext made no offscreen framebuffer");
    }
    mjr_setBuffer(mjFB_OFFSCREEN, &con);
  }
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;
  ~Renderer() { freeAll(); }
  void freeAll() {
    mjr_freeContext(&con);
    mjv_freeScene(&scn);
  }
};

// draws frame k into rgb (rows top-down): the model, the robots' links, the object's path so
// far, the goal, and a caption
void drawFrame(Renderer& rr, PosedTeam& team, mjvCamera& cam, const RunFrames& f, std::size_t k,
               std::vector<Eigen::Vector3d>& path, const Eigen::Vector3d& goal,
               const std::string& title, std::vector<unsigned char>& rgb) {
  const Eigen::Vector3d p_O = team.pose(f, k);
  path.push_back(p_O);
  mjv_updateScene(team.model().model(), team.model().data(), &rr.opt, nullptr, &cam, mjCAT_ALL,
                  &rr.scn);
  addRobots(rr.scn, team.scenario(), team.robots());
  for (std::size_t s = 1; s < path.size(); ++s)
    addRod(rr.scn, path[s - 1], path[s], 0.012, {0.95f, 0.55f, 0.05f, 1.f});
  addGeom(rr.scn, mjGEOM_SPHERE, Eigen::Vector3d::Constant(0.05), goal, Eigen::Matrix3d::Identity(),
          {0.1f, 0.8f, 0.2f, 0.6f});
  const mjrRect vp = {0, 0, kWidth, kHeight};
  mjr_render(vp, &rr.scn, &rr.con);
  const std::string t = fmt::format("t = {:.1f} s", f.t[k]);
  mjr_overlay(mjFONT_NORMAL, mjGRID_TOPLEFT, vp, title.c_str(), t.c_str(), &rr.con);
  std::vector<unsigned char> up(rgb.size());
  mjr_readPixels(up.data(), nullptr, vp, &rr.con);
  const std::size_t stride = static_cast<std::size_t>(kWidth) * 3;
  for (int y = 0; y < kHeight; ++y)  // OpenGL's rows are bottom-up
    std::copy_n(up.data() + static_cast<std::size_t>(kHeight - 1 - y) * stride, stride,
                rgb.data() + static_cast<std::size_t>(y) * stride);
}

}  // namespace

MujocoRenderOutput renderRunMujoco(const Scenario& sc, const fs::path& dir) {
  const RunFrames f = readRunFrames(sc, dir);
  const OffscreenGl gl;  // before MuJoCo's renderer: it loads OpenGL from the current context
  PosedTeam team(sc);
  mjvCamera cam = workspaceCamera(team, f);
  Renderer rr(team.model().model());
  // the goal: the position rows of x_des, the start position elsewhere
  Eigen::Vector3d goal = team.pose(f, 0);
  const ObjectModel& obj = sc.team().object;
  for (int c = 0; c < obj.m(); ++c)
    if (obj.taskRow(c) < 3) goal(obj.taskRow(c)) = sc.x_des()(c);
  const fs::path out = dir / "render";
  fs::create_directories(out / "frames");
  const std::vector<std::size_t> keys = keyFrames(f);
  const std::string title =
      fmt::format("{}: {} plant, MuJoCo renderer", sc.name(), sc.spec().plant.type);
  MujocoRenderOutput res;
  std::vector<Eigen::Vector3d> path;
  std::vector<unsigned char> rgb(static_cast<std::size_t>(kWidth) * kHeight * 3);
  for (std::size_t k = 0; k < f.rows.size(); ++k) {
    drawFrame(rr, team, cam, f, k, path, goal, title, rgb);
    writePng(out / "frames" / fmt::format("frame_{:05d}.png", k), kWidth, kHeight, rgb);
    const auto it = std::find(keys.begin(), keys.end(), k);
    if (it != keys.end()) {
      const fs::path kp = out / fmt::format("keyframe_{}.png", it - keys.begin());
      writePng(kp, kWidth, kHeight, rgb);
      res.written.push_back(kp.string());
    }
  }
  res.videos = makeVideos(out, res.written);
  if (res.videos) fs::remove_all(out / "frames");
  return res;
}

#endif

}  // namespace cotrans::app
