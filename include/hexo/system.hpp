// The coupled human-exoskeleton system: two planar Models (each a 7-link tree rooted
// at its upper body by a planar floating joint) and the straps between them.
#pragma once

#include <hexo/model.hpp>

#include <array>
#include <optional>
#include <string>
#include <vector>

namespace hexo {

/// The seven segments of a 7-link gait model, as body indices into its Model.
/// (Zhang et al. 2019 number them 1-7 for the human and 8-14 for the exo, starting at the right foot.)
struct Segments {
  int upper_body = -1, thigh_r = -1, shank_r = -1, foot_r = -1, thigh_l = -1, shank_l = -1, foot_l = -1;
  int foot(int side) const { return side == 0 ? foot_r : foot_l; }
};

/// Generalized-coordinate layout shared by both models: [x, y, pitch, hip_r, knee_r, ankle_r, hip_l, knee_l, ankle_l].
/// Angles follow OpenSim: hip + = flexion, knee + = extension, ankle + = dorsiflexion, pitch + = leaning back.
enum Coord : int { kBaseX = 0, kBaseY, kPitch, kHipR, kKneeR, kAnkleR, kHipL, kKneeL, kAnkleL, kNumCoords };
inline constexpr std::array<const char*, 6> kJointNames = {"hip_r", "knee_r", "ankle_r", "hip_l", "knee_l", "ankle_l"};

/// A strap (cuff) between a human segment and an exo segment, modelled as a linear
/// spring-damper between two attachment points (Zhang et al. 2019, eqs. 16-26):
///   Delta   = p_E - p_H - R_WH r0_H              (stretch from the standing rest offset)
///   F_E     = -k Delta - c dDelta/dt              (force on the exo; the human gets -F_E)
/// Both forces act at the midpoint of the two attachment points, so the pair is free of
/// any net moment. The paper writes F' = k Delta with Delta = c_exo - c_human, which pushes the
/// two apart; a strap pulls them together, hence the minus sign here.
struct Strap {
  std::string name;
  int human_body = -1, exo_body = -1;
  Vec2<double> p_H = Vec2<double>::Zero();   // attachment on the human segment (its body frame)
  Vec2<double> p_E = Vec2<double>::Zero();   // attachment on the exo segment (its body frame)
  Vec2<double> r0_H = Vec2<double>::Zero();  // rest offset p_E - p_H in the standing pose, human body frame
  double stiffness = 0;                      // k, N/m
  double damping = 0;                        // c, N s/m
};

/// The torso inside the wearer's upper body. The 7-link upper body lumps pelvis and torso at one
/// lumbar angle; a model that also describes the torso (<hexo:torso>) lets the inverse dynamics
/// add the torso's own rotation about its lumbar joint when a recording gives that angle
/// (docs/inverse_dynamics.md, "The torso's own motion"). Frames: the upper body's (U); the torso's
/// (T) is U turned by the lumbar angle about the lumbar joint.
struct Torso {
  double mass = 0, I_com = 0;                   // kg; kg m^2 about its centre of mass
  Vec2<double> lumbar = Vec2<double>::Zero();   // lumbar joint, U frame, m
  Vec2<double> com = Vec2<double>::Zero();      // centre of mass from the lumbar joint, T frame, m
  double lumped_angle = 0;                      // rad: the lumbar angle at which the upper body's inertia holds the torso
};

/// The bounds on an exo link's mass (System::withExoLinkMass), kg: a link outside them is not worn.
inline constexpr double kMinExoLinkMass = 0.01, kMaxExoLinkMass = 50.0;
/// The least distance of a strap's centre from either joint of its segment (System::withStrapPosition), m: a
/// cuff has a width, and one on a joint's axis has no lever arm about it (the solved modes' strap forces
/// would grow without bound).
inline constexpr double kStrapJointClearance = 0.03;

struct System {
  Model human, exo;
  Segments human_seg, exo_seg;
  std::vector<Strap> straps;
  std::optional<Torso> torso;  // the wearer's, if the model describes it
  std::string source;  // where it was loaded from
  // where the hip axis sits in the pelvis frame of the wearer's recordings (<hexo:pelvis>, written for a
  // model made from an OpenSim model): places the base from a motion file's pelvis_tx/ty
  std::optional<Vec2<double>> pelvis_to_hip;

  /// A copy with every strap's stiffness (and damping, if >= 0) replaced.
  System withStraps(double stiffness, double damping = -1) const;

  /// A copy with the exo redesigned (docs/design_studies.md, "Design parameters"): every exo body's mass
  /// and inertia times `mass_scale`; the exo's hip axes moved by `hip_offset` and its knee axes by
  /// `knee_offset` from the wearer's (m, x forward and y up in the standing pose). Moving an axis moves
  /// only that axis: the next joint down stays where it was in the standing pose, so a segment then runs
  /// from the moved axis to the unmoved one. Each strap's rest offset is taken again in the standing
  /// pose, so a standing wearer still loads no strap. Throws InputError for a scale outside (0, 10] or
  /// an offset beyond 0.1 m.
  System withExoDesign(double mass_scale, const Vec2<double>& hip_offset, const Vec2<double>& knee_offset) const;

  /// A copy with exo body `body`'s mass set to `mass` (kg) and its inertia about its centre of mass
  /// scaled with it (the same shape: the same radius of gyration). Throws InputError for a mass outside
  /// [kMinExoLinkMass, kMaxExoLinkMass].
  System withExoLinkMass(int body, double mass) const;
  /// A copy with strap `i` attached `along` (m) from the proximal joint of its human and of its exo
  /// segment, each on its segment's line from that joint to the joint below (the cuff at one place on
  /// the leg); every strap's rest offset is taken again in the standing pose. Throws InputError when
  /// `along` is outside [kStrapJointClearance, the shorter of the two segments' lengths - kStrapJointClearance].
  System withStrapPosition(size_t i, double along) const;
  /// The distance from body `b`'s joint to the joint of the body below it (m; 0 for a body with none).
  static double segmentLength(const Model& m, int b);
};

/// Loads the system from a URDF with hexo extension elements (docs/model.md):
///   <hexo:system name="human|exo" upper_body=".." thigh_r=".." shank_r=".." foot_r=".." thigh_l=".." shank_l=".." foot_l=".."/>
///   <hexo:strap name=".." human_link=".." exo_link=".." stiffness="N/m" damping="N s/m" [human_point="x y"] [exo_point="x y"]/>
///   optionally <hexo:torso link="(the human upper body)" mass="kg" inertia="kg m^2" lumbar="x y" com="x y" [lumped_angle="rad"]/>
///   optionally <hexo:pelvis link="(the human upper body)" hip="x y"/>: the hip axis in the recordings' pelvis frame (m)
/// Throws InputError naming the file and the element on any problem.
System loadSystem(const std::string& urdf_path);
System loadSystemFromString(const std::string& urdf_xml, const std::string& source_name);

/// Path of the shipped human_exo.urdf: $HEXO_MODEL_DIR if set, else the installed copy, else the source tree.
std::string defaultModelPath();

/// Joint angles (OpenSim convention, rad) -> the 9 generalized coordinates of a 7-link model.
/// Models built by loadSystem() order their coordinates exactly so; this checks it.
void checkCoordinateLayout(const Model& model, const Segments& seg);

}  // namespace hexo
