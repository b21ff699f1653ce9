// OpenSim Storage output (.sto/.mot, version 1 header): the tables of `hexo id` in the names and
// layouts that OpenSim's tools read unchanged (docs/inverse_dynamics.md, "OpenSim files").
#pragma once

#include <hexo/inverse_dynamics.hpp>
#include <hexo/planar.hpp>

#include <Eigen/Core>

#include <cstdint>
#include <string>
#include <vector>

namespace hexo {

/// An OpenSim Storage file: `title`, version=1, nRows, nColumns, inDegrees, endheader, then a
/// tab-separated row of `columns` (the first is "time") and one row per row of `values`.
/// Throws std::invalid_argument if the column count differs from values' (a programming error).
std::string storageText(const std::string& title, const std::vector<std::string>& columns, const Eigen::MatrixXd& values,
                        bool in_degrees);

/// The joint moments of rows [first, last], as OpenSim's inverse dynamics writes them (N m,
/// inDegrees=no): hip_flexion_r_moment, knee_angle_r_moment, ankle_angle_r_moment and the _l
/// ones for the wearer, the same with an `exo_` prefix for the exo.
std::string idMomentsSto(const IdResult& r, size_t first = 0, size_t last = SIZE_MAX);

/// The motion of rows [first, last] as an OpenSim motion file (degrees, inDegrees=yes):
/// pelvis_tilt (the upper body's pitch), pelvis_tx and pelvis_ty (m: the hip axis's path minus
/// R(pelvis_tilt) pelvis_to_hip, which is the pelvis origin when pelvis_to_hip is the model's, and
/// the hip axis itself when it is zero), hip_flexion_r, knee_angle_r, ankle_angle_r and the _l
/// ones, lumbar_extension when the gait records it; then the exo's six joint angles with an
/// `exo_` prefix. readGaitMot with the same pelvis_to_hip reads it back. `title` is the file's first line.
std::string idMotionMot(const GaitKinematics& kin, const Vec2<double>& pelvis_to_hip = Vec2<double>::Zero(), size_t first = 0,
                        size_t last = SIZE_MAX, const std::string& title = "hexo id motion");

/// The ground reactions on the feet of the wearer (`exo` false) or of the exo, in the layout of an
/// OpenSim `_grf.mot`: ground_force_vx/vy/vz (N), ground_force_px/py/pz (m, the centre of pressure
/// on the ground y = 0), then the same with a `1_` prefix for the left foot, then ground_torque_x/y/z
/// (N m; z is the free moment about the plane's normal) and the left foot's. A foot that carries
/// nothing has zeros, as in OpenSim's files. readGrfMot reads it back.
std::string idGrfMot(const IdResult& r, bool exo, size_t first = 0, size_t last = SIZE_MAX);

}  // namespace hexo
