// A wearer's seven links from a subject's height and body mass (an anthropometric table) or from a
// subject file, and the URDF of the human-exo system built on them (docs/model.md, "A subject's
// model"): the same file layout as models/make_human_exo.py writes, so that `hexo id --model`
// loads it.
#pragma once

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

}  // namespace hexo
