// The pictures of `hexo id` and `hexo verify` (docs/pictures.md): plots of every result, renders of
// the walking models, and an index.html that shows the run. Everything here reads the in-memory
// results; nothing re-parses the CSV files the commands write.
#pragma once

#include <hexo/gait.hpp>
#include <hexo/inverse_dynamics.hpp>
#include <hexo/system.hpp>
#include <hexo/verify.hpp>

#include <nlohmann/json.hpp>

#include <array>
#include <filesystem>
#include <string>
#include <vector>

namespace hexo::figures {

/// One picture written into the output folder.
struct Picture {
  std::string file;     // name inside the folder, e.g. "torques_human.png"
  std::string title;    // one line for the page
  std::string vector;   // the same figure as SVG (empty for renders)
};

/// Reference joint moments to draw under hexo's (`hexo id --compare`): an OpenSim inverse-dynamics
/// storage (hip_flexion_r_moment, knee_angle_r_moment, ankle_angle_r_moment and the _l ones, N m), or a
/// CSV with hexo's id.csv names (human_hip_r_torque_Nm, ...). Times are the file's own.
struct MomentTable {
  std::string source;
  std::vector<double> t;
  std::array<std::vector<double>, 6> tau;  // per kJointNames; empty when the file lacks that joint
};
/// Throws InputError naming the file when it has no time column or none of the six moment columns.
MomentTable readMomentTable(const std::string& path);

/// Plots (PNG + SVG) and renders of an inverse-dynamics run over the samples `rows`. `one_cycle`: the
/// rows are one gait cycle (captions then give the % of it). `frame_time` (s): the single frame's
/// time (NaN: the middle of the rows).
std::vector<Picture> idFigures(const std::filesystem::path& dir, const System& sys, const GaitKinematics& kin, const IdResult& r,
                               SampleRange rows, const MomentTable* compare, bool one_cycle, double frame_time);

/// Plots (PNG + SVG) and renders of a verification (one cycle).
std::vector<Picture> verifyFigures(const std::filesystem::path& dir, const System& sys, const GaitKinematics& kin, const VerifyResult& r,
                                   double frame_time);

/// index.html: the run's summary (every scalar of `summary`, the warnings) and every picture, with
/// relative links only, so the folder reads offline and can be moved.
void writeIndexHtml(const std::filesystem::path& dir, const std::string& heading, const nlohmann::json& summary,
                    const std::vector<std::string>& warnings, const std::vector<Picture>& pictures,
                    const std::vector<std::string>& data_files);

}  // namespace hexo::figures
