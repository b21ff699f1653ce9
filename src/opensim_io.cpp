#include <hexo/io.hpp>
#include <hexo/opensim_io.hpp>
#include <hexo/system.hpp>

#include <algorithm>
#include <sstream>
#include <stdexcept>

namespace hexo {

namespace {
/// The rows [first, last] of n (first > last: none).
size_t rowCount(size_t n, size_t first, size_t& last) {
  if (n == 0) return 0;
  last = std::min(last, n - 1);
  return first > last ? 0 : last - first + 1;
}
// OpenSim's Gait10dof coordinate names of hexo's six joints (kJointNames' order)
constexpr const char* kOsimJoints[6] = {"hip_flexion_r", "knee_angle_r", "ankle_angle_r", "hip_flexion_l", "knee_angle_l", "ankle_angle_l"};
}  // namespace

std::string storageText(const std::string& title, const std::vector<std::string>& columns, const Eigen::MatrixXd& values,
                        bool in_degrees) {
  if (static_cast<Eigen::Index>(columns.size()) != values.cols())
    throw std::invalid_argument("storageText: " + std::to_string(columns.size()) + " column names for " + std::to_string(values.cols()) +
                                " columns");
  std::ostringstream os;
  os << title << "\nversion=1\nnRows=" << values.rows() << "\nnColumns=" << values.cols() << "\ninDegrees=" << (in_degrees ? "yes" : "no")
     << "\nendheader\n";
  for (size_t c = 0; c < columns.size(); ++c) os << (c ? "\t" : "") << columns[c];
  os << "\n";
  for (Eigen::Index i = 0; i < values.rows(); ++i) {
    for (Eigen::Index c = 0; c < values.cols(); ++c) os << (c ? "\t" : "") << fmt(values(i, c));
    os << "\n";
  }
  return os.str();
}

std::string idMomentsSto(const IdResult& r, size_t first, size_t last) {
  std::vector<std::string> cols{"time"};
  for (const char* prefix : {"", "exo_"})
    for (const char* j : kOsimJoints) cols.push_back(std::string(prefix) + j + "_moment");
  const size_t n = rowCount(r.samples.size(), first, last);
  Eigen::MatrixXd v(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(cols.size()));
  for (size_t i = 0; i < n; ++i) {
    const auto row = static_cast<Eigen::Index>(i);
    const IdSample& s = r.samples[first + i];
    v(row, 0) = r.t[first + i];
    for (int j = 0; j < 6; ++j) v(row, 1 + j) = s.tau_h[static_cast<size_t>(j)], v(row, 7 + j) = s.tau_e[static_cast<size_t>(j)];
  }
  return storageText("Inverse Dynamics Generalized Forces", cols, v, false);
}

std::string idMotionMot(const GaitKinematics& kin, const Vec2<double>& pelvis_to_hip, size_t first, size_t last, const std::string& title) {
  const bool lumbar = kin.lumbar.rows() > 0;
  std::vector<std::string> cols{"time", "pelvis_tilt", "pelvis_tx", "pelvis_ty"};
  for (const char* j : kOsimJoints) cols.emplace_back(j);
  if (lumbar) cols.emplace_back("lumbar_extension");
  for (const char* j : kOsimJoints) cols.push_back(std::string("exo_") + j);
  const size_t n = rowCount(kin.t.size(), first, last);
  Eigen::MatrixXd v(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(cols.size()));
  for (size_t i = 0; i < n; ++i) {
    const auto row = static_cast<Eigen::Index>(i);
    const int k = static_cast<int>(first + i);
    Eigen::Index c = 0;
    v(row, c++) = kin.t[first + i];
    const double tilt = kin.q_h(k, kPitch);
    // readGaitMot's base path, hip = (pelvis_tx, pelvis_ty) + R(pelvis_tilt) pelvis_to_hip, solved for the pelvis
    const Vec2<double> pelvis = Vec2<double>(kin.q_h(k, kBaseX), kin.q_h(k, kBaseY)) - Transform2<double>::fromAngle(tilt).rotate(pelvis_to_hip);
    v(row, c++) = tilt * kRad2Deg;
    v(row, c++) = pelvis.x();
    v(row, c++) = pelvis.y();
    for (int j = 0; j < 6; ++j) v(row, c++) = kin.q_h(k, kHipR + j) * kRad2Deg;
    if (lumbar) v(row, c++) = kin.lumbar(k, 0) * kRad2Deg;
    for (int j = 0; j < 6; ++j) v(row, c++) = kin.q_e(k, kHipR + j) * kRad2Deg;
  }
  return storageText(title, cols, v, true);
}

std::string idGrfMot(const IdResult& r, bool exo, size_t first, size_t last) {
  std::vector<std::string> cols{"time"};
  for (const char* side : {"", "1_"})
    for (const char* c : {"vx", "vy", "vz", "px", "py", "pz"}) cols.push_back(std::string(side) + "ground_force_" + c);
  for (const char* side : {"", "1_"})
    for (const char* c : {"x", "y", "z"}) cols.push_back(std::string(side) + "ground_torque_" + c);
  const size_t n = rowCount(r.samples.size(), first, last);
  Eigen::MatrixXd v = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(cols.size()));
  for (size_t i = 0; i < n; ++i) {
    const auto row = static_cast<Eigen::Index>(i);
    const IdSample& s = r.samples[first + i];
    v(row, 0) = r.t[first + i];
    for (int side = 0; side < 2; ++side) {
      const FootReaction& f = (exo ? s.grf_e : s.grf_h)[static_cast<size_t>(side)];
      if (!f.loaded) continue;  // zeros
      v(row, 1 + 6 * side + 0) = f.F.x();
      v(row, 1 + 6 * side + 1) = f.F.y();
      v(row, 1 + 6 * side + 3) = f.cop_x;  // on the ground: py = 0; the plane: vz = pz = 0
      v(row, 13 + 3 * side + 2) = f.free_moment;
    }
  }
  return storageText(exo ? "hexo id exo ground reactions" : "hexo id ground reactions", cols, v, true);
}

}  // namespace hexo
