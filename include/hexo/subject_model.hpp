// A wearer's seven links from a subject's height and body mass (an anthropometric table) or from a
// subject file, and the URDF of the human-exo system built on them (docs/model.md, "A subject's
// model"): the same file layout as models/make_human_exo.py writes, so that `hexo id --model`
// loads it.
#pragma once

#include <hexo/inverse_dynamics.hpp>
#include <hexo/planar.hpp>
#include <hexo/system.hpp>

#include <optional>
#include <string>

namespace hexo {

/// One segment of the wearer, in its body frame (origin on its proximal joint, x forward, y up when
/// standing; the upper body's origin on the hip axis).
struct SubjectSegment {
  double mass = 0;                              // kg
  Vec2<double> com = Vec2<double>::Zero();      // m
  double I = 0;                                 // kg m^2 about the centre of mass
  Vec2<double> distal = Vec2<double>::Zero();   // thigh: the knee, shank: the ankle (m)
  Vec2<double> heel = Vec2<double>::Zero();     // foot: sole contact points (m)
  Vec2<double> toe = Vec2<double>::Zero();
  double length = 0;                            // m (upper body: drawn length only)
};

struct SubjectSegments {
  std::string name = "subject";
  SubjectSegment upper_body, thigh, shank, foot;
  std::optional<Torso> torso;                   // the torso inside the upper body (<hexo:torso>)
  std::optional<Vec2<double>> pelvis_to_hip;    // the hip axis in a recording's pelvis frame (<hexo:pelvis>)
};

/// Winter (2009) anthropometry: the ranges `winterSegments` accepts.
inline constexpr double kMinSubjectHeight = 1.0, kMaxSubjectHeight = 2.5;  // m
inline constexpr double kMinSubjectMass = 25.0, kMaxSubjectMass = 300.0;   // kg

/// The wearer's seven links scaled from stature H (m) and body mass M (kg) by Winter (2009),
/// "Biomechanics and Motor Control of Human Movement", 4th ed.: segment lengths from the standing
/// heights of Fig. 4.1 (after Drillis & Contini 1966), masses, centre-of-mass positions and radii of
/// gyration from Table 4.1 (after Dempster 1955). Throws InputError (naming --height or --mass)
/// outside [kMinSubjectHeight, kMaxSubjectHeight] m and [kMinSubjectMass, kMaxSubjectMass] kg.
SubjectSegments winterSegments(double height_m, double mass_kg);

/// The URDF text of the human-exo system on the wearer `h`: the exo keeps its masses (about 12 kg)
/// and follows the wearer's segment lengths and joint positions, four straps at the centroids.
/// `comment` goes into the file's second line. The layout is models/make_human_exo.py's, number for
/// number (test: `hexo model --subject models/subject01.json` against models/subject01_exo.urdf).
std::string humanExoUrdf(const SubjectSegments& h, const std::string& comment);

/// The subject with the torso's centre of mass moved `shift` (m) forward along the torso's own x
/// axis (at its lumped angle), the upper body's centre of mass and inertia their composite's (its
/// first moment and its inertia about the hip axis changed by the torso's); without a torso the
/// upper body's own centre of mass moves along its x axis, its inertia about it kept.
SubjectSegments withTorsoShift(const SubjectSegments& s, double shift);

/// The residual reduction's mass-centre step (OpenSim's RRA, which moves the torso's centre of mass
/// to take out the average residual moment: Delp et al. 2007, IEEE TBME 54:1940; the RRA chapter of
/// OpenSim's user guide), for the planar wearer: with measured ground reactions the base keeps a
/// residual pitch moment M_r(t_k) that model, kinematics and plates leave unbalanced
/// (IdSample::residual_h, OpenSim's pelvis_tilt_moment). Moving the torso's centre of mass forward
/// by d changes it by about +m_T g d (measured: +317 N m/m on the shared trial); d minimises
/// sum_k M_r(t_k; d)^2 over the samples [first, last] (a Gauss-Newton step on the slope from d = 0
/// and 1 cm, then one more at the new d). The straps are left out (the plates carry the wearer alone).
struct TorsoShift {
  double shift = 0;                        // m, forward along the torso's x axis (the upper body's without a torso)
  double mean_before = 0, mean_after = 0;  // N m: the residual pitch moment's mean over the samples
  double rms_before = 0, rms_after = 0;    // N m: its RMS
  size_t samples = 0;
};
/// The largest shift accepted (m): beyond it the recording, plates and model do not belong together.
inline constexpr double kMaxTorsoShift = 0.15;
/// Throws InputError when a shift beyond kMaxTorsoShift would be needed or the samples are out of
/// range. `kin` and `grf` are the recording's (its kinematics do not depend on the masses moved).
TorsoShift torsoShiftForResiduals(const SubjectSegments& s, const GaitKinematics& kin, const MeasuredReactions& grf, size_t first,
                                  size_t last);

}  // namespace hexo
