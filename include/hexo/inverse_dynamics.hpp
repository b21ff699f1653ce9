// Inverse dynamics of the coupled human-exo system over a gait cycle
// (Zhang et al. 2019, sec. 2; docs/inverse_dynamics.md).
//
// Per sample, for each of the two models (human H, exo E):
//   1. forward kinematics of both models (poses, velocities, accelerations);
//   2. strap forces F_E = -k Delta - c dDelta/dt on E and -F_E on H (eqs. 16-26, sign corrected);
//   3. a first backward pass gives the base wrench W that gravity, inertia and the straps leave
//      unbalanced: the ground must supply exactly W through the feet;
//   4. W is split between the feet: all on the stance foot in single support; by the smooth
//      transition assumption (Ren, Jones & Howard 2008) in double support (eq. 27's F_N);
//   5. a second backward pass with the ground reactions gives the joint torques, and a base
//      residual that is zero up to round-off (reported as a check).
// Every buffer is allocated at construction: compute() allocates nothing.
#pragma once

#include <hexo/gait.hpp>
#include <hexo/rnea.hpp>
#include <hexo/system.hpp>

#include <array>
#include <iosfwd>
#include <limits>
#include <string>
#include <vector>

namespace hexo {

enum class SplitMethod {
  Ren,     // Ren et al. 2008: trailing share exp(-(2t/Tds)^3) vertical, k1 exp(-(2(t-Tds/3)/Tds)^2) - 2 k2 t/Tds anterior
  Linear,  // trailing share 1 - t/Tds for both components
  Lever    // default (it follows OpenSim's moments best: docs/validation.md): each foot's centre of pressure on its
           // rolling point: the vertical shares by the lever rule from the total's centre of pressure (clamped to
           // [0, 1]; feet closer than 2 cm: Ren's), the trailing share at most 1 - smoothstep(u) so that it carries
           // nothing at toe-off, the anterior share the same
};
/// How double support shares the horizontal (anterior) force between the feet.
enum class HorizontalSplit {
  Share,     // the split method's anterior share of the total, for both feet in the same direction
  TowardCom,   // each foot's force points at the whole-body centre of mass; what that leaves of the total by the vertical shares
  TowardPivot  // default: the same toward a virtual pivot point IdOptions::pivot_height above the centre of mass (Maus et
               // al. 2010; virtualPivotHeights estimates it from the gait's single support)
};
enum class LoadShare {
  None,   // default: the exo carries the wearer only through the straps
  Paper   // eqs. 20-22: the exo thighs also carry the wearer's upper-body mass, split by dL/dR
};

/// What the exo's motors do, and so what the straps carry (docs/design_studies.md, "Assistance modes").
enum class ExoMode {
  Kinematic,    // default, the paper's route: the straps' stretch comes from the two models' motions (exo delay,
                // joint-axis misalignment), their force is F_E = -k Delta - c dDelta/dt; the exo's motors carry the rest
  Transparent,  // the exo's motors carry the exo's own dynamics: straps and belt carry nothing
  Passive,      // the exo's hip and knee motors give no torque: the straps hold its legs, the belt takes their net
                // load back to the wearer's upper body
  Assist        // the exo's hip and knee motors give a share of the wearer's torque in the same gait without the exo
};

/// Who carries the exo's own load (weight and inertia) in the modes other than Kinematic.
enum class ExoLoad {
  Feet,   // default: the exo's feet, its base load split between them as the wearer's; straps and belt carry only
          // what the mode asks of the exo's hips and knees, so the wearer's ground reactions are those without the exo
  Wearer  // the exo's feet carry nothing (its foot plates ride on the wearer's shoes): the belt carries the exo's whole
          // base load to the wearer's upper body, and the wearer's feet carry the exo too
};

/// The defaults are `hexo id`'s, the best measured against OpenSim (docs/validation.md, docs/motion_fit.md):
/// the lever rule, the horizontal forces toward the virtual pivot point estimated from the gait's single
/// support (pivot heights NaN: inverseDynamics(sys, kin) estimates them, resolvePivotHeights does it for
/// a caller of InverseDynamics), the ground reactions the feet can give.
struct IdOptions {
  SplitMethod split = SplitMethod::Lever;
  HorizontalSplit horizontal = HorizontalSplit::TowardPivot;
  LoadShare load_share = LoadShare::None;
  bool straps = true;          // false leaves the strap forces out (a deliberately wrong variant)
  double cop_blend = 0.01;     // m: height scale that blends heel and toe into each foot's rolling point
  bool torso_motion = true;    // a model with <hexo:torso> and a recording with the lumbar angle: the torso's own motion enters
  // m above the wearer's centre of mass: the point double support's forces aim at (TowardPivot). NaN: from the gait
  // (resolvePivotHeights); an InverseDynamics given NaN aims kLiteraturePivotHeight above
  double pivot_height = std::numeric_limits<double>::quiet_NaN();
  double pivot_height_exo = std::numeric_limits<double>::quiet_NaN();  // m above the exo's centre of mass, the same for the exo's feet
  // Ground reactions the feet can give (a split of the base load; measured reactions are taken as
  // they are): on every loaded foot F_y >= 0, |F_x| <= mu F_y and the centre of pressure between its
  // heel and toe contact points. What the motion needs beyond that stays on the base as a residual
  // (IdSample::residual_*, as OpenSim's pelvis residuals), never in an impossible centre of pressure.
  bool feasible_grf = true;
  double mu = 0.3;             // the paper's Table 3 friction coefficient
  // Each exo foot bound to the wearer's shoe on its side (a foot plate strapped to it), so that the ground
  // sees the two as one foot: with feasible_grf the wearer's reaction is clipped first, as without the exo,
  // and the exo's then to what the pair can give together, |F_x,h + F_x,e| <= mu (F_y,h + F_y,e) and the
  // pair's centre of pressure on their soles; what the exo's foot gets beyond its own cone comes to it
  // through the binding (docs/inverse_dynamics.md, "The exo's feet bound to the shoes"). The exo's foot
  // always gets at least what its own sole could give. In Passive and Assist, whose strap forces come from
  // the exo's clipped reactions, they are bound to the wearer's reactions without the exo (its reactions
  // with it, as the straps' and the belt's net wrench on it is zero with ExoLoad::Feet). false: each
  // model's feet on their own (the rest the exo's base residual).
  bool exo_feet_bound = true;
  ExoMode exo_mode = ExoMode::Kinematic;
  ExoLoad exo_load = ExoLoad::Feet;  // not Kinematic: who carries the exo's own load
  double assist_hip = 0, assist_knee = 0;  // ExoMode::Assist: the exo's share of the wearer's hip and knee torque without the exo
  // ExoMode::Assist with a torque profile (hexo/assist_profile.hpp) instead of the shares: the exo's hip_r, knee_r, hip_l, knee_l
  // torque at each sample of the kinematics (N m), read by compute(kin, k); empty: the shares
  std::vector<std::array<double, 4>> assist_torque;
  bool wearer_alone = false;   // also compute the wearer's torques without the exo (IdSample::tau_h_alone); Assist always does
  // m above the wearer's centre of mass, the pivot point of the wearer without the exo (TowardPivot); NaN: pivot_height
  double pivot_height_alone = std::numeric_limits<double>::quiet_NaN();
  // the wearer's estimate with the straps' forces when it was no walk's and pivot_height is its own gait's
  // instead (resolvePivotHeights); NaN otherwise
  double pivot_height_with_straps = std::numeric_limits<double>::quiet_NaN();
  // inverseDynamics over a gait: its samples' two halves on this many threads (1 or 2; the same bits
  // either way; the second half goes to the process's side thread when it is free, docs/performance.md,
  // "One side thread"). A single InverseDynamics::compute uses none.
  int threads = 2;
};

/// The name of an exo mode as the command line spells it ("kinematic", "transparent", "passive", "assist").
const char* exoModeName(ExoMode m);
/// Whether the exo's feet are bound to the wearer's shoes in the ground reactions of these options:
/// IdOptions::exo_feet_bound with the clip on, when the exo's feet carry its load.
inline bool exoFeetBound(const IdOptions& o) {
  return o.exo_feet_bound && o.feasible_grf && (o.exo_mode == ExoMode::Kinematic || o.exo_load == ExoLoad::Feet);
}

struct FootReaction {
  Vec2<double> F = Vec2<double>::Zero();  // ground on foot, world frame, N
  double cop_x = 0;                        // centre of pressure on the ground (y = 0), m
  double free_moment = 0;                  // N m (non-zero only when the foot is unloaded vertically, feasible_grf off)
  bool loaded = false;
  bool cop_clipped = false;                // the split put the centre of pressure off the foot: clipped to it (feasible_grf)
  bool friction_clipped = false;           // the split asked for |F_x| > mu F_y (or F_y < 0): clipped (feasible_grf)
};

struct StrapReaction {
  Vec2<double> F_E = Vec2<double>::Zero();      // strap force on the exo segment (the human gets -F_E), world, N
  Vec2<double> stretch = Vec2<double>::Zero();  // Delta, world, m
};

/// Results of one sample. Torques are OpenSim-style net joint moments, positive in the
/// positive direction of the coordinate (hip + = flexor, knee + = extensor, ankle + = dorsiflexor).
struct IdSample {
  std::array<double, 6> tau_h{}, tau_e{};  // hip_r, knee_r, ankle_r, hip_l, knee_l, ankle_l, N m
  Vec3<double> residual_h = Vec3<double>::Zero(), residual_e = Vec3<double>::Zero();  // [Fx, Fy, Mz] left on the base after the ground reactions
  Vec3<double> base_load_h = Vec3<double>::Zero(), base_load_e = Vec3<double>::Zero();  // W before the ground reactions
  std::array<FootReaction, 2> grf_h, grf_e;  // [right, left]
  std::vector<StrapReaction> straps;         // one per System::straps
  // ExoMode Passive/Assist (and Transparent with ExoLoad::Wearer): the wrench the wearer's upper body applies to the exo's through the belt
  // [Fx, Fy (world, N), Mz (N m) about the exo's base origin]; the wearer gets minus it. Zero otherwise.
  Vec3<double> belt = Vec3<double>::Zero();
  // IdOptions::wearer_alone (or Assist): the wearer's torques in the same gait without the exo (no strap, no belt,
  // no load share), N m; zero otherwise
  std::array<double, 6> tau_h_alone{};
};

class InverseDynamics {
 public:
  InverseDynamics(const System& sys, IdOptions opt = {});
  IdSample makeSample() const;
  /// One sample. q/qd/qdd are the 9 coordinates of each model. Allocation-free. (An assist torque
  /// profile, IdOptions::assist_torque, is per gait sample: it needs compute(kin, k).)
  void compute(const Eigen::Ref<const VecX<double>>& q_h, const Eigen::Ref<const VecX<double>>& qd_h,
               const Eigen::Ref<const VecX<double>>& qdd_h, const Eigen::Ref<const VecX<double>>& q_e,
               const Eigen::Ref<const VecX<double>>& qd_e, const Eigen::Ref<const VecX<double>>& qdd_e,
               const SupportState& support, IdSample& out, const std::array<FootReaction, 2>* measured_h = nullptr,
               const Vec3<double>* lumbar = nullptr);
  /// Sample k of a gait's kinematics, with its lumbar angle when the gait records one.
  void compute(const GaitKinematics& kin, size_t k, IdSample& out, const std::array<FootReaction, 2>* measured_h = nullptr);
  const Workspace<double>& humanWorkspace() const { return wh_; }
  const Workspace<double>& exoWorkspace() const { return we_; }
  /// The wearer's centre of mass in the world at the last compute(), the torso where its recorded
  /// lumbar angle puts it (the workspace's bodies hold it at the lumped angle).
  Vec2<double> humanCenterOfMass() const;
  /// The ground reactions the motion asked of the feet at the last compute(), before
  /// IdOptions::feasible_grf clipped them to what the feet can give: the wearer's [0], the exo's [1]
  /// (the same as IdSample::grf_h and grf_e when nothing was clipped; unloaded with measured ones).
  const std::array<FootReaction, 2>& askedReactions(int who) const { return asked_[static_cast<size_t>(who)]; }
  /// Where a foot rolls on the ground (x, world): its contact points blended by their heights.
  double rollingPointX(const Model& m, const Segments& seg, const Workspace<double>& ws, int side) const;

 private:
  void applyStraps(IdSample& out);
  void wearerAlone(const SupportState& support, const Vec3<double>* lumbar, const Vec3<double>& pitch_h,
                   const std::array<FootReaction, 2>* measured_h, IdSample& out);
  void solveStraps(IdSample& out);
  void computeAt(const Eigen::Ref<const VecX<double>>& q_h, const Eigen::Ref<const VecX<double>>& qd_h,
                 const Eigen::Ref<const VecX<double>>& qdd_h, const Eigen::Ref<const VecX<double>>& q_e,
                 const Eigen::Ref<const VecX<double>>& qd_e, const Eigen::Ref<const VecX<double>>& qdd_e, const SupportState& support,
                 IdSample& out, const std::array<FootReaction, 2>* measured_h, const Vec3<double>* lumbar, long sample);
  void applyBelt(IdSample& out, const Vec3<double>& base_before);
  void applyLoadShare();
  void applyTorso(const Vec3<double>& lumbar, double w_U, double a_U);
  void feasible(const Model& m, const Segments& seg, const Workspace<double>& ws, int side, FootReaction& f) const;
  void feasibleBound(int side, const FootReaction& h, FootReaction& e) const;
  void applyReactions(const Model& m, const Segments& seg, Workspace<double>& ws, const std::array<FootReaction, 2>& grf) const;
  void distribute(const Model& m, const Segments& seg, Workspace<double>& ws, const SupportState& s,
                  std::array<FootReaction, 2>& grf, double pivot_height, const Vec2<double>& com_shift,
                  std::array<FootReaction, 2>* asked = nullptr, bool clip_and_apply = true) const;

  const System& sys_;
  IdOptions opt_;
  Workspace<double> wh_, we_;
  Vec2<double> torso_com_shift_ = Vec2<double>::Zero();  // m_T (p_T(lambda) - p_T(lambda_0)) / m: the wearer's COM moved by the torso
  // one gait sample's coordinates, rates and accelerations of both models, copied out of the gait's
  // (row-major access to column-major) matrices into storage made at construction: compute(kin, k)
  // allocates nothing either
  std::array<VecX<double>, 6> row_;
  // ExoMode Passive/Assist, sized at construction (compute() allocates nothing): the hip and knee torques'
  // sensitivity to the strap forces, J (4 x 2 n_straps), the solved forces (2 n_straps) and each strap's point
  Eigen::MatrixXd J_;
  VecX<double> F_;
  std::vector<Vec2<double>> strap_point_;
  long sample_ = -1;  // the gait sample compute(kin, k) is at (IdOptions::assist_torque's row); -1: none
  std::array<std::array<FootReaction, 2>, 2> asked_{};  // askedReactions()
  std::array<FootReaction, 2> grf_alone_{};  // the wearer's reactions without the exo (wearerAlone): clipped, or the measured ones
};

/// Ren et al. (2008) trailing-foot share of the vertical and anterior force at fraction u in [0, 1].
double renVerticalShare(double u);
double renAnteriorShare(double u);

struct IdResult {
  std::vector<double> t;
  std::vector<IdSample> samples;
  double max_residual_force = 0, max_residual_moment = 0;  // over both models and all samples
  IdOptions options;                  // the options the samples were computed with, the pivot heights resolved
  std::vector<std::string> warnings;  // e.g. a gait too short to place the virtual pivot point
};

/// Measured ground reactions on the wearer's feet, one [right, left] pair per gait sample.
using MeasuredReactions = std::vector<std::array<FootReaction, 2>>;

/// When the System describes the torso (System::torso), `kin` has the lumbar angle and
/// `opt.torso_motion` is on, the torso's rotation about its lumbar joint enters the wearer's upper body.
/// With `measured`, the wearer's feet take the measured reactions instead of the split of the base
/// load, and the base residual is what kinematics, model and force plates leave unbalanced (like
/// OpenSim's pelvis residuals); the exo is still balanced by its own feet.
/// Pivot heights left NaN are estimated from `kin` first (resolvePivotHeights): with the default
/// options this is what `hexo id` computes.
IdResult inverseDynamics(const System& sys, const GaitKinematics& kin, const IdOptions& opt = {},
                         const MeasuredReactions* measured = nullptr);

/// The virtual pivot point of a gait: the height above the centre of mass that single support's
/// ground reactions pass closest to (least squares, weighted by the horizontal force), for the
/// wearer [0] and the exo [1]. Walking humans direct the ground reaction at a point above the
/// centre of mass (Maus, Lipfert, Gross, Rummel & Seyfarth 2010, "Upright human gait did not provide
/// a major mechanical challenge for walking", J Theor Biol 264:1-7); in single support the motion
/// alone fixes the reaction, so this is measured from the kinematics, without force plates.
/// Throws InputError naming the gait when it has too few single-support samples with a horizontal force.
/// With ExoLoad::Wearer (not Kinematic) the exo's feet carry nothing and its height is returned as 0.
std::array<double, 2> virtualPivotHeights(const System& sys, const GaitKinematics& kin, const IdOptions& opt = {});

/// `opt` with its pivot heights that are NaN estimated from the gait (virtualPivotHeights), as `hexo id`
/// does: the wearer's and the exo's, and with IdOptions::wearer_alone (or ExoMode::Assist) the wearer's
/// without the exo (the same gait with straps and belt that carry nothing; where that has too few leaning
/// samples, the coupled run's). A gait with too little single support to place them gets
/// kLiteraturePivotHeight, and a warning in `warnings` (when given). Heights already set are kept; without
/// HorizontalSplit::TowardPivot nothing changes. Where the straps carry load (any exo mode but
/// Transparent, straps on) and the wearer's estimate falls outside kMinWalkingPivotHeight ..
/// kMaxWalkingPivotHeight, the wearer's forces aim at the pivot point of its own gait instead (the same
/// gait with straps and belt that carry nothing), with a warning, when that one lies inside: strap
/// forces large against a light wearer's weight (a 40 kg wearer in the shipped exo: 0.73 m below the
/// centre of mass) tilt the single-support reaction lines the estimate reads.
IdOptions resolvePivotHeights(const System& sys, const GaitKinematics& kin, IdOptions opt, std::vector<std::string>* warnings = nullptr);

/// Reads an OpenSim ground-reaction file (`_grf.mot`: ground_force_v{x,y}, ground_force_p{x,y},
/// ground_torque_z for the right foot, the same with a `1_` prefix for the left) at the times t
/// (linear interpolation). A foot whose vertical force is below `unloaded_below` N carries nothing.
/// Throws InputError naming the file and column, or the time that the file does not cover; its
/// time must increase strictly and its values stay within hexo/bounds.hpp's force-plate bounds.
MeasuredReactions readGrfMot(const std::string& path, const std::vector<double>& t, double unloaded_below = 20.0);
/// The same, from a table already read (`g.source` names it in messages).
MeasuredReactions grfFromStorage(const StorageTable& g, const std::vector<double>& t, double unloaded_below = 20.0);

/// How far a measured centre of pressure may lie outside its loaded foot's sole (heel to toe contact
/// point along the motion) before the reactions are taken for a mistake in the file (measureCopOffSole).
/// On the shared OpenSim trial, the subject's own model along its recorded motion, where a foot carries
/// kCopCheckMinLoad or more: at most 0.072 m (ahead of the toe point near toe-off, where the subject's
/// toes reach past the model's; 0.089 m at any load); with Table 2's longer feet 0.005 m. Plates
/// swapped between the feet put it 0.56 m off, one plate's positions shifted by 0.5 m 0.48 m, positions
/// in mm hundreds of metres.
inline constexpr double kMaxCopOffSole = 0.15;  // m
inline constexpr double kCopCheckMinLoad = 0.1;  // body weights: the samples checked carry at least this

/// The largest distance of a loaded foot's measured centre of pressure outside its sole (the x range of
/// the foot's contact points at that sample's pose): where, which foot, and by how much (m; 0 inside).
struct CopOffSole {
  double distance = 0;
  size_t sample = 0;
  int side = 0;
  double cop_x = 0, sole_lo = 0, sole_hi = 0;
};
CopOffSole measureCopOffSole(const System& sys, const GaitKinematics& kin, const MeasuredReactions& grf);

/// Throws InputError naming `source` (the force-plate file), the foot's column, the time, the centre
/// of pressure and the sole's range when measureCopOffSole finds one beyond kMaxCopOffSole.
void checkMeasuredCop(const System& sys, const GaitKinematics& kin, const MeasuredReactions& grf, const std::string& source);

/// Foot contacts from measured reactions: loaded when the vertical force exceeds `threshold` N.
std::vector<std::array<bool, 2>> contactsFromReactions(const MeasuredReactions& r, double threshold = 20.0);

}  // namespace hexo
