#include "cotrans/sim/mujoco_model.hpp"

#include <cstring>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <mujoco/mujoco.h>

#include "cotrans/model/mjcf.hpp"

namespace cotrans {

std::string mujocoVersion() {
  const int v = mj_version();
  return std::to_string(v / 100) + "." + std::to_string(v / 10 % 10) + "." + std::to_string(v % 10);
}

MujocoModel::MujocoModel(const std::string& xml) {
  // load through a virtual file system: no temporary files. mjVFS is large (about 2 MB): heap.
  auto vfs_owner = std::make_unique<mjVFS>();
  mjVFS& vfs = *vfs_owner;
  mj_defaultVFS(&vfs);
  const char* fname = "model.xml";
  if (mj_makeEmptyFileVFS(&vfs, fname, static_cast<int>(xml.size())) != 0) {
    mj_deleteVFS(&vfs);
    throw std::runtime_error("MuJoCo: cannot create a virtual file");
  }
  const int id = mj_findFileVFS(&vfs, fname);
  std::memcpy(vfs.filedata[id], xml.data(), xml.size());
  std::vector<char> err(1000, '\0');
  m_ = mj_loadXML(fname, &vfs, err.data(), static_cast<int>(err.size()));
  mj_deleteVFS(&vfs);
  if (m_ == nullptr) throw std::runtime_error(std::string("MuJoCo: ") + err.data());
  d_ = mj_makeData(m_);
}

MujocoModel::~MujocoModel() {
  if (d_ != nullptr) mj_deleteData(d_);
  if (m_ != nullptr) mj_deleteModel(m_);
}

MujocoModel::MujocoModel(MujocoModel&& o) noexcept
    : m_(std::exchange(o.m_, nullptr)), d_(std::exchange(o.d_, nullptr)) {}

MujocoModel& MujocoModel::operator=(MujocoModel&& o) noexcept {
  std::swap(m_, o.m_);
  std::swap(d_, o.d_);
  return *this;
}

int MujocoModel::nq() const {
  return m_->nq;
}
int MujocoModel::nv() const {
  return m_->nv;
}

void MujocoModel::jointSpaceTerms(const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                                  Eigen::MatrixXd& M, Eigen::VectorXd& bias) {
  if (q.size() != m_->nq || qd.size() != m_->nv)
    throw std::invalid_argument("MujocoModel::jointSpaceTerms: wrong state size");
  for (int k = 0; k < m_->nq; ++k) d_->qpos[k] = q(k);
  for (int k = 0; k < m_->nv; ++k) d_->qvel[k] = qd(k);
  mj_forward(m_, d_);
  std::vector<mjtNum> dense(static_cast<std::size_t>(m_->nv * m_->nv));
  mj_fullM(m_, dense.data(), d_->qM);
  M = Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
      dense.data(), m_->nv, m_->nv);
  bias = Eigen::Map<Eigen::VectorXd>(d_->qfrc_bias, m_->nv);
}

MujocoBuoyancy::MujocoBuoyancy(const mjModel* m, const RobotModel& robot,
                               const std::string& prefix) {
  for (int k = 0; k < robot.nq(); ++k) {
    const Link& l = robot.links[static_cast<std::size_t>(k)];
    if (!(l.buoyancy_volume > 0.0)) continue;
    const std::string name = prefix + l.name + kMjcfBuoyancySuffix;
    const int id = mj_name2id(m, mjOBJ_SITE, name.c_str());
    if (id < 0) throw std::runtime_error("MuJoCo model: no buoyancy site named '" + name + "'");
    if (robot.buoyantMass(k) == 0.0) continue;
    site_.push_back(id);
    body_.push_back(m->site_bodyid[id]);
    force_.push_back(-robot.buoyantMass(k) * robot.gravity);
  }
}

void MujocoBuoyancy::addTo(const mjModel* m, mjData* d, double* qfrc) const {
  mjtNum torque[3] = {0, 0, 0};
  for (std::size_t s = 0; s < site_.size(); ++s) {
    mjtNum force[3] = {force_[s](0), force_[s](1), force_[s](2)};
    mj_applyFT(m, d, force, torque, d->site_xpos + 3 * site_[s], body_[s], qfrc);
  }
}

}  // namespace cotrans
