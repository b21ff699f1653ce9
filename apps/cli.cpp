#include "cli.hpp"
#include "exo_options.hpp"

#include <hexo/bounds.hpp>
#include <hexo/io.hpp>

#include <CLI/CLI.hpp>

#include <cmath>
#include <filesystem>
#include <optional>
#include <cstdlib>
#include <ostream>
#include <sstream>

namespace hexo::cli {

namespace {
/// A finite number in [lo, hi]. (CLI::Range lets NaN through, since every comparison with NaN is
/// false, and prints its bounds with %f, which shows 1e-12 as 0.000000.)
CLI::Validator finiteIn(double lo, double hi) {
  return CLI::Validator(
      [lo, hi](std::string& text) -> std::string {
        const char* b = text.c_str();
        char* e = nullptr;
        const double v = std::strtod(b, &e);
        if (text.empty() || e != b + text.size()) return "'" + text + "' is not a number";
        if (!std::isfinite(v) || v < lo || v > hi) return "value " + text + " is out of range; expected a finite number in [" + fmt(lo) + ", " + fmt(hi) + "]";
        return std::string();
      },
      "FLOAT in [" + fmt(lo) + " - " + fmt(hi) + "]");
}

/// The option groups of hexo id and hexo verify, so that --help lists what acts where.
struct OptionGroups {
  CLI::App* input;   // the model, the gait and its events, the recording's reading
  CLI::App* dyn;     // the motion fit and the inverse dynamics (hexo verify: the torques it computes with --torques id)
  CLI::App* output;  // the results folder and the pictures
};

OptionGroups addGroups(CLI::App& app) {
  return {app.add_option_group("Input", "The model, the gait and its events, and how a recording is read"),
          app.add_option_group("Motion fit and inverse dynamics",
                               "How the motion is fitted to the model and the torques computed (hexo verify: those it replays with --torques id)"),
          app.add_option_group("Output", "The results folder and the pictures")};
}

void addCommon(const OptionGroups& g, CommonOptions& o) {
  CLI::App* input = g.input;
  CLI::App* dyn = g.dyn;
  CLI::App* output = g.output;
  input->add_option("--model", o.model, "Model URDF with hexo extensions (default: the shipped models/human_exo.urdf)")
      ->check(CLI::ExistingFile);
  input->add_option("--gait", o.gait,
                    "Gait CSV: 'time' (s) and pitch, hip_r, knee_r, ankle_r, hip_l, knee_l, ankle_l with _deg or _rad "
                    "(default: the shipped OpenSim subject01 cycle)")
      ->check(CLI::ExistingFile);
  input->add_option("--samples", o.samples, "Samples per cycle of the default gait")->check(CLI::Range(13, 1000000))->capture_default_str();
  output->add_option("--out", o.out, "Output folder")->capture_default_str();
  output->add_flag("--force", o.force, "Replace results already in the output folder");
  dyn->add_option("--exo-delay", o.exo_delay, "Delay of the exo's joint angles behind the wearer's (s)")
      ->check(finiteIn(0.0, 0.2))
      ->capture_default_str();
  dyn->add_option("--strap-stiffness", o.strap_k, "Stiffness of every strap (N/m; default: the model's, 3000)")
      ->check(finiteIn(0.0, bounds::kMaxStrapStiffness));
  dyn->add_option("--strap-damping", o.strap_c, "Damping of every strap (N s/m; default: the model's, 50)")->check(finiteIn(0.0, bounds::kMaxStrapDamping));
  dyn->add_option("--split", o.split,
                  "Double-support split of the ground reaction: ren (Ren et al. 2008), linear (in time), or lever (each foot's "
                  "centre of pressure on its rolling point, the shares by the lever rule from the moment balance; the default)")
      ->check(CLI::IsMember({"ren", "linear", "lever"}))
      ->capture_default_str();
  dyn->add_option("--ds-horizontal", o.ds_horizontal,
                  "Double support's horizontal force per foot: share (the split's anterior share of the total) or com "
                  "(each foot's force points at the centre of mass, so the leading foot brakes while the trailing one pushes) or "
                  "pivot (they point at a virtual pivot point above the centre of mass, by default the one that the gait's single "
                  "support points at; the default: on the shared trial and the default gait it follows OpenSim's moments best, "
                  "docs/validation.md)")
      ->check(CLI::IsMember({"share", "com", "pivot"}))
      ->capture_default_str();
  dyn->add_option("--pivot-height", o.pivot_height,
                  "With --ds-horizontal pivot: the virtual pivot point's height above the centre of mass (m), for wearer and exo; "
                  "default: estimated from the gait's single-support samples")
      ->check(finiteIn(-0.5, 5.0));
  dyn->add_option("--load-share", o.load_share,
                  "none, or paper: the exo thighs also carry the wearer's upper-body mass (Zhang et al. eqs. 20-22)")
      ->check(CLI::IsMember({"none", "paper"}))
      ->capture_default_str();
  dyn->add_flag("--no-straps", o.no_straps, "Leave the strap forces out of the inverse dynamics");
  input->add_option("--grf", o.grf,
                    "Measured ground reactions (OpenSim _grf.mot: ground_force_v*/p*, ground_torque_z, and 1_... for the left foot) "
                    "on the wearer's feet; contacts then come from their vertical force (20 N). hexo verify takes only these gait "
                    "events from them: its ground reactions come from its contact model")
      ->check(CLI::ExistingFile);
  input->add_option("--pelvis-to-hip", o.pelvis_to_hip,
                    "For an OpenSim motion file: the hip axis in the pelvis frame (m, 'x y'), to take the base path from pelvis_tx/ty "
                    "(default: the model's <hexo:pelvis>, if it has one)")
      ->expected(2)
      ->check(finiteIn(-1.0, 1.0));
  input->add_flag("--ignore-pelvis-path", o.ignore_pelvis_path,
                  "For an OpenSim motion file with pelvis_tx/ty: leave the recorded pelvis path out and place the body from the angles "
                  "and the feet (the motion fit)");
  input->add_option("--cycle", o.cycle,
                    "One gait cycle of a recording, from a heel strike of that foot to its next (right, left: the first such "
                    "cycle), all samples (all), or every complete cycle of both feet (each: hexo id writes one more file per "
                    "cycle); hexo verify verifies all the samples or one cycle (right, left), not each")
      ->check(CLI::IsMember({"all", "right", "left", "each"}))
      ->capture_default_str();
  input->add_option("--input-cutoff", o.input_cutoff,
                    "Zero-lag 3rd-order Butterworth low-pass of a recording's angles and base path (Hz; 0 = none; auto = 6 Hz, "
                    "OpenSim's ID default, for a recording, none for the smooth default gait)")
      ->check(CLI::Validator(
          [](std::string& text) { return text == "auto" ? std::string() : finiteIn(0.0, 1000.0)(text); }, "auto or FLOAT in [0 - 1000]"))
      ->capture_default_str();
  input->add_option("--column", o.columns,
                    "For a recorded --gait: which column holds an angle, ANGLE=COLUMN or ANGLE=-COLUMN to flip its sign "
                    "(ANGLE: pitch, hip_r, knee_r, ankle_r, hip_l, knee_l, ankle_l, or lumbar: the torso's angle to the pelvis, for a model with "
                    "<hexo:torso>; repeat per angle; the others keep the format's names)");
  input->add_option("--angle-unit", o.angle_unit, "Unit of the --column angles: deg, rad, or auto (the file's inDegrees or a _deg/_rad suffix)")
      ->check(CLI::IsMember({"auto", "deg", "rad"}))
      ->capture_default_str();
  input->add_option("--time-column", o.time_column, "For a recorded --gait: the name of its time column (s; default 'time')");
  dyn->add_option("--fit", o.fit,
                  "Fit the motion to the model before the inverse dynamics (docs/motion_fit.md): full (loaded feet on the ground "
                  "without sliding, swing feet above it, and the ground reaction the motion implies at the loaded feet's rolling "
                  "point, aimed at a virtual pivot point), contact (the feet only), none (the recorded angles as they are), or "
                  "auto (full for a gait without a recorded base path, none for one with it)")
      ->check(CLI::IsMember({"auto", "full", "contact", "none"}))
      ->capture_default_str();
  input->add_option("--events", o.events,
                    "Gait events instead of detecting them from the feet's heights: EVENT=T[,T...] with EVENT right_strike, right_off, "
                    "left_strike or left_off and T in s of the recording's time (or P% of the recording); repeat per event kind. "
                    "Before a foot's first event it is loaded if that event is a toe-off, after its last if that is a strike");
  input->add_option("--contact-height", o.contact_height,
                    "A foot is loaded when its lowest point is this close to the ground (m; gaits without events). Given, the events are "
                    "the feet's heights'; without it, where those are no walking's (segments that do not fit the angles), they come from "
                    "the feet's positions relative to the hip (Zeni et al. 2008)")
      ->check(finiteIn(0.0, 0.2))
      ->capture_default_str();
  output->add_flag("--no-figures", o.no_figures, "Write no pictures and no index.html (plots, renders, animation)");
  output->add_option("--frame-time", o.frame_time, "Time of the single rendered frame, frame.png (s; default: the middle of the written range)")
      ->check(finiteIn(-1e6, 1e6));
}

/// hexo id's per-link exo masses, strap positions and assist torque profile (docs/design_studies.md).
void addExoDesignMore(CLI::App& app, CommonOptions& o) {
  app.add_option("--assist-profile", o.assist_profile,
                 "With --exo-mode assist, instead of --assist: the exo's hip and knee torques over the cycle from a CSV file (first column "
                 "cycle_percent or time_s, then hip_r, knee_r, hip_l, knee_l with _Nm or _Nm_per_kg; docs/design_studies.md)")
      ->check(CLI::ExistingFile);
  app.add_option("--assist-scale", o.assist_scale, "The --assist-profile's torques times this factor")->check(finiteIn(-1.0, 2.0))->capture_default_str();
  app.add_option("--exo-link-mass", o.exo_link_mass,
                 "Exo link masses (kg), LINK=KG,...: upper_body, thigh, shank, foot (both sides) or thigh_r, shank_l, ...; each in [" +
                     fmt(kMinExoLinkMass) + ", " + fmt(kMaxExoLinkMass) + "], its inertia scaled with it (after --exo-mass-scale, which the other links keep)");
  app.add_option("--strap-position", o.strap_position,
                 "Strap attachment points, STRAP=MM,...: the strap (strap_thigh_r or thigh_r, ...) at MM mm from its segment's proximal "
                 "joint along the segment, on the wearer's and the exo's segment alike");
}

/// hexo id's exo modes and design parameters (docs/design_studies.md).
void addExoDesign(CLI::App& parent, CommonOptions& o) {
  CLI::App& app = *parent.add_option_group("Exo design", "What the exo's motors do, its masses, axes and straps (docs/design_studies.md)");
  app.add_option("--exo-mode", o.exo_mode,
                 "What the exo's motors do and so what the straps carry: kinematic (the paper's route: the straps' stretch from the two "
                 "models' motions, --exo-delay and the axis offsets; the default), transparent (the motors carry the exo, the straps "
                 "nothing), passive (no hip or knee torque: the straps hold the exo's legs, the belt takes their load to the wearer's "
                 "pelvis), assist (the hips and knees give --assist's share of the wearer's torque without the exo); in the last three "
                 "the exo moves with the wearer (no delay) and the strap forces are solved, their stretch is force / stiffness")
      ->check(CLI::IsMember({"kinematic", "transparent", "passive", "assist"}))
      ->capture_default_str();
  app.add_option("--assist", o.assist, "With --exo-mode assist: the exo's share of the wearer's hip and knee torque, hip=S,knee=S (each in [-1, 2]; "
                                       "one left out is 0)");
  app.add_option("--exo-load", o.exo_load,
                 "In the modes other than kinematic, who carries the exo's own weight and inertia: feet (the exo's feet, its load split "
                 "between them as the wearer's; the wearer's ground reactions stay those without the exo) or wearer (the exo's feet carry "
                 "nothing: the belt takes its whole load to the wearer's pelvis, and the wearer's feet carry the exo too)")
      ->check(CLI::IsMember({"feet", "wearer"}))
      ->capture_default_str();
  app.add_option("--exo-feet", o.exo_feet,
                 "bound (the default): each exo foot is strapped to the wearer's shoe on its side, so the ground sees the two as one "
                 "foot: their reactions together within the friction cone and on the soles, and what the exo's foot needs beyond its "
                 "own sole comes to it through the binding; own: each exo foot on the ground by itself, within its own friction cone "
                 "and on its own sole (the rest is the exo's base residual)")
      ->check(CLI::IsMember({"bound", "own"}))
      ->capture_default_str();
  app.add_option("--exo-mass-scale", o.exo_mass_scale, "Every exo segment's mass and inertia times this factor")
      ->check(finiteIn(0.01, 10.0))
      ->capture_default_str();
  app.add_option("--exo-hip-offset", o.exo_hip_offset, "The exo's hip axes off the wearer's (mm, 'x y': forward, up, standing)")
      ->expected(2)
      ->check(finiteIn(-100.0, 100.0));
  app.add_option("--exo-knee-offset", o.exo_knee_offset, "The exo's knee axes off the wearer's (mm, 'x y': forward, up, standing)")
      ->expected(2)
      ->check(finiteIn(-100.0, 100.0));
  addExoDesignMore(app, o);  // per-link masses, strap positions, the assist profile (apps/exo_options.cpp)
}

/// The options that act only when hexo verify replays its own Newton-Euler torques (--torques reference).
std::vector<CLI::Option*> addVerify(CLI::App& parent, VerifyCli& v) {
  CLI::App& app = *parent.add_option_group("Verification", "The forward model's run: whose torques it replays, IDA's settings, the residual support");
  app.add_option("--torques", v.torques,
                 "Whose hip and knee torques the replay drives: id (hexo id's, computed here on the same input with the same "
                 "options: its fitted motion, ground reactions and straps), reference (the verifier's own Newton-Euler torques on a "
                 "reference it builds in the DAE with its own contact forces), or FILE (an id.csv, hexo id's or edited, on the "
                 "same gait, --samples and --cycle)")
      ->check([](const std::string& x) {
        if (x == "id" || x == "reference" || std::filesystem::is_regular_file(x)) return std::string();
        return "--torques: " + x + " is neither id, reference nor a readable file";
      })
      ->capture_default_str();
  app.add_option("--rtol", v.rtol, "IDA relative tolerance")->check(finiteIn(1e-12, 1e-3))->capture_default_str();
  app.add_option("--max-step", v.max_step, "IDA's largest step (s); it also bounds the replayed torque splines' knot spacing")
      ->check(finiteIn(1e-5, 0.01))
      ->capture_default_str();
  app.add_option("--replay", v.replay, "Whose hips and knees the replay drives by torque: both, human or exo (the other follows its reference)")
      ->check(CLI::IsMember({"both", "human", "exo"}))
      ->capture_default_str();
  app.add_option("--support-omega", v.support_omega,
                 "Natural frequency of the residual base support, the spring-damper from each base to its path (rad/s; 0 = none)")
      ->check(finiteIn(0.0, 100.0))
      ->capture_default_str();
  std::vector<CLI::Option*> reference_only;
  reference_only.push_back(app.add_option("--replay-support", v.replay_support,
                 "The residual support in the replay: same (the reference's own elements: the upper bodies' pitch follows its "
                 "reference, the bases' spring-dampers pull toward the same path; how far they depart from what they applied in the "
                 "reference is reported) or recorded (what they applied in the reference, as functions of time: open loop)")
      ->check(CLI::IsMember({"same", "recorded"}))
      ->capture_default_str());
  app.add_flag("--solver-check", v.solver_check,
               "Run the verification again with half IDA's largest step and a tenth of its tolerance, and report how far the "
               "simulated angles move: how much of the errors is the solver's (about 2.5 times the run time)");
  app.add_option("--max-steps", v.max_steps, "The most IDA steps between two output samples, in the reference and in the replay (beyond, the run stops: exit code 3)")
      ->check(CLI::Range(1L, 100000000L))
      ->capture_default_str();
  auto* wrong = parent.add_option_group("deliberate errors", "Make the Newton-Euler torques wrong on purpose, to see the check fail");
  wrong->add_option("--torque-scale", v.torque_scale, "Replay the torques times this factor")->check(finiteIn(0.0, 10.0))->capture_default_str();
  reference_only.push_back(wrong->add_option("--wrong-mass-link", v.wrong_mass_link,
                                             "Give the Newton-Euler model a wrong mass for this link (--torques reference)"));
  reference_only.push_back(
      wrong->add_option("--wrong-mass-factor", v.wrong_mass_factor, "Factor for --wrong-mass-link")->check(finiteIn(0.01, 100.0))->capture_default_str());
  reference_only.push_back(wrong->add_flag("--id-no-straps", v.id_no_straps, "Leave the strap forces out of the Newton-Euler torques (--torques reference)"));
  return reference_only;
}
}  // namespace

int parseCommandLine(int argc, const char* const* argv, Command& cmd, std::ostream& out, std::ostream& err) {
  // An empty argument means nothing to hexo, and CLI11 (2.3) loops for ever on an empty argument
  // followed by an unknown option in a subcommand with an option group (found by fuzz_options).
  for (int i = 1; i < argc; ++i)
    if (argv[i][0] == '\0') {
      err << "argument " << i << " is empty; expected an option or a value\nRun with --help for more information.\n";
      return 2;
    }
  CLI::App app{"hexo: dynamics of a person walking in a lower-limb exoskeleton (and hexo sweep, hexo sweep merge, hexo sweep plot: "
               "design studies over many cases, docs/design_studies.md; hexo sweep --help)"};
  app.require_subcommand(1);
  CLI::App* id = app.add_subcommand("id", "Inverse dynamics of human and exo over a gait; writes id.csv and summary.json");
  const OptionGroups id_groups = addGroups(*id);
  addCommon(id_groups, cmd.id);
  id_groups.output->add_flag("--sto", cmd.id.sto,
                             "Also write the tables as OpenSim Storage files: id_moments.sto (joint moments), id_motion.mot (angles), "
                             "id_grf.mot and id_grf_exo.mot (ground reactions of wearer and exo, in the layout of an OpenSim _grf.mot)");
  id_groups.output->add_option("--compare", cmd.id.compare,
                               "Reference joint moments drawn under hexo's in the torque plots: an OpenSim inverse-dynamics .sto "
                               "(hip_flexion_r_moment, ...) or a CSV with id.csv's human_hip_r_torque_Nm, ... columns, against its own time");
  addExoDesign(*id, cmd.id);
  cmd.verify.samples = 250;
  CLI::App* ver = app.add_subcommand("verify", "Replay the inverse-dynamics torques on an IDA forward model and report hip and knee angle errors");
  const OptionGroups verify_groups = addGroups(*ver);
  addCommon(verify_groups, cmd.verify);
  const std::vector<CLI::Option*> reference_only = addVerify(*ver, cmd.verify_only);
  verify_groups.output->add_flag("--sto", cmd.verify.sto,
                                 "Also write the reference's and the replay's motions as OpenSim motion files (verify_reference.mot, "
                                 "verify_replay.mot: pelvis_tilt, the hip axis's path as pelvis_tx/ty, the joint angles in degrees)");
  CLI::App* mod = app.add_subcommand("model", "A subject's human-exo model (URDF) from stature and body mass, or from a subject file");
  addModelOptions(*mod, cmd.model);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e, out, err);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e, out, err);
  } catch (const CLI::ExtrasError& e) {
    // an option of hexo id's exo modes and design given to hexo verify: say where it belongs
    if (argc > 1 && std::string(argv[1]) == "verify")
      for (int i = 2; i < argc; ++i) {
        const std::string a = argv[i];
        if (id->get_option_no_throw(a) && !ver->get_option_no_throw(a)) {
          err << a << ": an option of hexo id (the exo's modes and design, docs/design_studies.md), not of hexo verify, which replays "
                      "the paper's route (--exo-mode kinematic) on the model as it is\nRun with --help for more information.\n";
          return 2;
        }
      }
    app.exit(e, out, err);
    return 2;
  } catch (const CLI::ParseError& e) {
    app.exit(e, out, err);
    return 2;
  }
  cmd.which = *id ? Command::Which::Id : (*ver ? Command::Which::Verify : (*mod ? Command::Which::Model : Command::Which::None));
  cmd.id.exo_delay_given = id->count("--exo-delay") > 0;
  cmd.id.assist_scale_given = id->count("--assist-scale") > 0;
  cmd.id.exo_feet_given = id->count("--exo-feet") > 0;
  // (the options sit in option groups, CLI11's nameless sub-apps of the subcommand)
  auto collect = [](auto& self, const CLI::App* a, std::set<std::string>& given) -> void {
    for (const CLI::Option* opt : a->get_options())
      if (opt->count() > 0) given.insert(opt->get_name());
    for (const CLI::App* g : a->get_subcommands([](const CLI::App*) { return true; })) self(self, g, given);
  };
  collect(collect, id, cmd.id.given);
  collect(collect, ver, cmd.verify.given);
  // options that would change nothing in the run they are given to are refused (as the verifier's are below)
  auto refuse = [&err](const std::string& msg) {
    err << msg << "\nRun with --help for more information.\n";
    return 2;
  };
  for (const CommonOptions* o : {&cmd.id, &cmd.verify}) {
    if (o->given.count("--frame-time") && o->no_figures) return refuse("--frame-time with --no-figures: the frame it places is not drawn");
    if (o->given.count("--samples") && !o->gait.empty())
      return refuse("--samples " + std::to_string(o->samples) + " with --gait: it samples the default gait; a recording keeps its own samples");
  }
  if (cmd.which == Command::Which::Id && cmd.id.no_straps && !cmd.id.verified)  // (a verified sweep's forward model has the straps)
    for (const char* name : {"--strap-stiffness", "--strap-damping"})
      if (cmd.id.given.count(name))
        return refuse(std::string(name) + " with --no-straps: hexo id then leaves the strap forces out, so the straps' " +
                      (name[8] == 's' ? "stiffness" : "damping") + " changes nothing");
  if (cmd.which == Command::Which::Verify) {
    // each option acts in the verification it is given to, or is refused
    const std::string& torques = cmd.verify_only.torques;
    const bool own_id = torques == "id";
    for (const char* name : {"--split", "--ds-horizontal", "--pivot-height", "--load-share"})
      if (!own_id && ver->get_option(name)->count() > 0) {
        err << name << ": it acts on the inverse dynamics whose torques hexo verify replays with --torques id; with --torques " << torques
            << " it would change nothing\nRun with --help for more information.\n";
        return 2;
      }
    // --no-straps leaves the straps out of hexo id's torques; the forward model keeps them
    if (!own_id && cmd.verify.no_straps)
      return refuse(torques == "reference"
                        ? "--no-straps with --torques reference: it would leave the straps out of the verifier's own Newton-Euler torques while "
                          "its forward model keeps them, which is the deliberate error --id-no-straps (give that to see the check fail)"
                        : "--no-straps with --torques " + torques + ": the file's torques are replayed as they are, so it would change nothing");
    for (const CLI::Option* opt : reference_only)
      if (torques != "reference" && opt->count() > 0) {
        err << opt->get_name() << ": it acts in the verification of the verifier's own Newton-Euler torques (--torques reference); with --torques " << torques
            << " it would change nothing\nRun with --help for more information.\n";
        return 2;
      }
  }
  return -1;
}

std::string parseSubcommandOptions(const std::string& subcommand, const std::vector<std::string>& args, Command& cmd) {
  std::vector<const char*> argv{"hexo", subcommand.c_str()};
  for (const std::string& a : args) argv.push_back(a.c_str());
  std::ostringstream out, err;
  const int rc = parseCommandLine(static_cast<int>(argv.size()), argv.data(), cmd, out, err);
  if (rc < 0) return "";
  std::string msg = rc == 0 ? "help is for the command line" : err.str();
  const auto hint = msg.find("\nRun with --help");
  if (hint != std::string::npos) msg.erase(hint);
  while (!msg.empty() && msg.back() == '\n') msg.pop_back();
  return msg.empty() ? "bad options" : msg;
}

double groundSpeed(const Prepared& p) {
  return p.gait.has_base && p.stance_foot_speed < -kStanceFootSlide ? p.stance_foot_speed : 0.0;
}

CommonOptions withModelPelvis(const CommonOptions& o, const System& sys) {
  CommonOptions r = o;
  if (!sys.pelvis_to_hip || !o.pelvis_to_hip.empty() || o.ignore_pelvis_path || o.gait.empty()) return r;
  const std::string ext = std::filesystem::path(o.gait).extension().string();
  if (ext == ".mot" || ext == ".sto") r.pelvis_to_hip = {sys.pelvis_to_hip->x(), sys.pelvis_to_hip->y()};
  return r;
}

Gait readGaitOf(const CommonOptions& o) {
  const Vec2<double> hip_offset = o.pelvis_to_hip.size() == 2 ? Vec2<double>(o.pelvis_to_hip[0], o.pelvis_to_hip[1]) : Vec2<double>::Zero();
  if (o.gait.empty() && !o.pelvis_to_hip.empty()) throw InputError("--pelvis-to-hip needs a recorded --gait");
  const ColumnMap map = parseColumnMap(o.columns, o.angle_unit, o.time_column);
  if (o.gait.empty() && !map.empty()) throw InputError("--column, --angle-unit and --time-column need a recorded --gait");
  if (!o.pelvis_to_hip.empty()) {
    const std::string ext = std::filesystem::path(o.gait).extension().string();
    if (ext != ".mot" && ext != ".sto")
      throw InputError("--pelvis-to-hip: " + o.gait + " is not an OpenSim motion file (.mot, .sto); the offset places the hip axis "
                       "from its pelvis_tx and pelvis_ty");
  }
  Gait gait = o.gait.empty() ? defaultGait(o.samples) : readGait(o.gait, o.pelvis_to_hip.empty() ? nullptr : &hip_offset, map);
  // (its bounds and the low-pass's cut-off: checkRecording, in prepareRun, for a gait from a file or from arrays alike)
  if (gait.pelvis_translation && o.pelvis_to_hip.empty() && !o.ignore_pelvis_path)
    throw InputError(o.gait + ": the recording has the pelvis's path (pelvis_tx, pelvis_ty), but where the model's hip axis sits in "
                     "the pelvis frame is not known to the model or the command line: give --pelvis-to-hip X Y (m; OpenSim's subject01: -0.0724 "
                     "-0.0677), a model that carries it (<hexo:pelvis>: hexo model --subject with a subject file from an .osim), or "
                     "--ignore-pelvis-path to place the body from the angles and the feet alone");
  if (o.ignore_pelvis_path && !o.pelvis_to_hip.empty()) throw InputError("--ignore-pelvis-path and --pelvis-to-hip exclude each other");
  if (o.ignore_pelvis_path && !gait.pelvis_translation)
    throw InputError("--ignore-pelvis-path: " + gait.name + " has no pelvis path (pelvis_tx, pelvis_ty) to leave out" +
                     (o.gait.empty() ? " (the default gait's body is placed by the motion fit)" : ""));
  return gait;
}

Prepared prepare(const CommonOptions& o, bool store_kinematics) {
  std::string model_path = o.model.empty() ? defaultModelPath() : o.model;
  System sys = loadSystem(model_path);
  for (const std::string& spec : o.columns)
    if (spec.rfind("lumbar=", 0) == 0 && !sys.torso)
      throw InputError("--column " + spec + ": the model (" + model_path + ") has no <hexo:torso>, so the lumbar angle would be read and "
                       "not used; a model with the torso on its own joint uses it (docs/model.md)");
  if (o.gait.empty() && (!o.pelvis_to_hip.empty() || !o.grf.empty()))
    throw InputError("--pelvis-to-hip and --grf need a recorded --gait");
  return prepareRun(o, std::move(sys), readGaitOf(withModelPelvis(o, sys)), std::move(model_path), store_kinematics);
}

std::array<double, 2> parseAssist(const std::string& spec) {
  std::array<double, 2> share{0, 0};
  std::array<bool, 2> seen{false, false};
  std::istringstream in(spec);
  std::string item;
  const std::string expect = "; expected hip=SHARE,knee=SHARE with each share a number in [-1, 2]";
  while (std::getline(in, item, ',')) {
    const auto eq = item.find('=');
    const std::string key = item.substr(0, eq);
    if (eq == std::string::npos || (key != "hip" && key != "knee")) throw InputError("--assist '" + spec + "': '" + item + "'" + expect);
    const std::string val = item.substr(eq + 1);
    char* end = nullptr;
    const double v = std::strtod(val.c_str(), &end);
    if (val.empty() || end != val.c_str() + val.size() || !std::isfinite(v) || v < -1 || v > 2)
      throw InputError("--assist '" + spec + "': " + key + " share '" + val + "'" + expect);
    if (seen[key == "hip" ? 0 : 1]) throw InputError("--assist '" + spec + "': " + key + " given twice" + expect);
    seen[key == "hip" ? 0 : 1] = true;
    share[key == "hip" ? 0 : 1] = v;
  }
  return share;
}

double inputCutoff(const CommonOptions& o, const Gait& gait) {
  if (o.input_cutoff != "auto") return std::stod(o.input_cutoff);
  if (gait.periodic || gait.t.size() < 2) return 0.0;
  // Raw recordings need it: the shared trial's 60 Hz angles with their own pelvis path leave a base
  // residual of 916 N unfiltered and 0 N (370 N m) at 6 Hz; fitted unfiltered (--fit full) the fit
  // changed the hip by 76 deg and left 14.7 kN (docs/validation.md, docs/design.md "Errors")
  constexpr double kOpenSimCutoff = 6.0;  // Hz, OpenSim's inverse dynamics tool's low-pass
  const double fs = filterRate(gait.t);  // the low-pass's rate (a recording with frames missing: its median step's)
  return kOpenSimCutoff <= 0.4 * fs ? kOpenSimCutoff : 0.0;
}

namespace {
/// Below this range (rad) of every leg joint a recording is warned of as not walking (5 deg).
constexpr double kMinWalkingJointRange = 5.0 * std::numbers::pi / 180.0;

/// A recording's bounds (bounds::checkGait) and the low-pass's cut-off against its sampling rate: for a
/// gait read from a file and one made from arrays (the Python package) alike. The periodic default gait
/// is a smooth series, never filtered.
void checkRecording(const CommonOptions& o, const Gait& gait) {
  if (!gait.periodic) bounds::checkGait(gait);
  // the low-pass runs at the recording's sampling rate (gaitKinematics; with frames missing, on a uniform
  // grid at its median step, lowpassFiltFiltAt); its cut-off must be below half of it
  const double cutoff = o.input_cutoff == "auto" ? 0.0 : std::stod(o.input_cutoff);  // a number (the option's check)
  if (gait.periodic && cutoff > 0)
    throw InputError("--input-cutoff filters a recorded --gait; the default gait is a smooth series, never filtered");
  if (cutoff > 0 && gait.t.size() >= 2) {
    const double fs = filterRate(gait.t);
    auto r3 = [](double x) { return fmt(std::round(x * 1000) / 1000); };
    if (!(cutoff < fs / 2))
      throw InputError("--input-cutoff " + fmt(cutoff) + " Hz: " + gait.name + " is sampled at " + r3(fs) + " Hz (" +
                       std::to_string(gait.t.size()) + " samples over " + r3(gait.t.back() - gait.t.front()) +
                       " s); expected a cut-off below half of it, " + r3(fs / 2) + " Hz");
  }
}
}  // namespace

System designedSystem(const CommonOptions& o, System sys) {
  if (o.strap_k >= 0 || o.strap_c >= 0) {
    const double k = o.strap_k >= 0 ? o.strap_k : (sys.straps.empty() ? 0 : sys.straps[0].stiffness);
    sys = sys.withStraps(k, o.strap_c);
  }
  if (o.exo_mass_scale != 1.0 || !o.exo_hip_offset.empty() || !o.exo_knee_offset.empty()) {
    auto mm = [](const std::vector<double>& v) { return v.size() == 2 ? Vec2<double>(v[0] / 1000, v[1] / 1000) : Vec2<double>::Zero(); };
    sys = sys.withExoDesign(o.exo_mass_scale, mm(o.exo_hip_offset), mm(o.exo_knee_offset));
  }
  if (!o.exo_link_mass.empty()) sys = withExoLinkMasses(sys, o.exo_link_mass);
  if (!o.strap_position.empty()) sys = withStrapPositions(sys, o.strap_position);
  return sys;
}

ExoSettings checkedExoSettings(const CommonOptions& o, const System& sys) {
  const ExoMode exo_mode = o.exo_mode == "transparent" ? ExoMode::Transparent
                           : o.exo_mode == "passive"   ? ExoMode::Passive
                           : o.exo_mode == "assist"    ? ExoMode::Assist
                                                       : ExoMode::Kinematic;
  if (!o.assist.empty() && exo_mode != ExoMode::Assist) throw InputError("--assist '" + o.assist + "' needs --exo-mode assist");
  if (!o.assist_profile.empty() && exo_mode != ExoMode::Assist) throw InputError("--assist-profile " + o.assist_profile + " needs --exo-mode assist");
  if (exo_mode == ExoMode::Assist && o.assist.empty() && o.assist_profile.empty())
    throw InputError("--exo-mode assist needs --assist hip=SHARE,knee=SHARE or --assist-profile FILE");
  if (!o.assist.empty() && !o.assist_profile.empty())
    throw InputError("--assist '" + o.assist + "' and --assist-profile " + o.assist_profile + ": the exo's torques come from one; give one");
  if (o.assist_scale_given && o.assist_profile.empty())
    throw InputError("--assist-scale " + fmt(o.assist_scale) + " scales the torques of --assist-profile; give the profile");
  if (o.exo_load != "feet" && exo_mode == ExoMode::Kinematic)
    throw InputError("--exo-load " + o.exo_load + " needs --exo-mode transparent, passive or assist (in kinematic the exo's feet carry its load)");
  if (o.exo_feet_given && o.exo_load == "wearer")
    throw InputError("--exo-feet " + o.exo_feet + " with --exo-load wearer: the exo's feet then carry nothing");
  const std::array<double, 2> assist = o.assist.empty() ? std::array<double, 2>{0, 0} : parseAssist(o.assist);
  if (exo_mode != ExoMode::Kinematic && o.exo_delay_given && o.exo_delay != 0)
    throw InputError("--exo-delay " + fmt(o.exo_delay) + " s with --exo-mode " + o.exo_mode +
                     ": in that mode the exo moves with the wearer and its strap forces are solved; the delay acts only with --exo-mode kinematic");
  // the strap's spring and damper: in the solved modes the stiffness only gives the stretch, the damper nothing
  if (exo_mode != ExoMode::Kinematic && o.strap_c >= 0)
    throw InputError("--strap-damping with --exo-mode " + o.exo_mode + ": there the strap forces are solved and the stretch is force / stiffness; "
                     "the damping acts only with --exo-mode kinematic");
  if (exo_mode == ExoMode::Transparent && o.strap_k >= 0)
    throw InputError("--strap-stiffness with --exo-mode transparent: the straps carry nothing there; the stiffness acts in the other modes");
  if ((exo_mode == ExoMode::Passive || exo_mode == ExoMode::Assist) && o.no_straps)
    throw InputError("--no-straps with --exo-mode " + o.exo_mode + ": that mode solves the strap forces");
  for (const Strap& st : sys.straps)
    if ((exo_mode == ExoMode::Passive || exo_mode == ExoMode::Assist) && !(st.stiffness > 0))
      throw InputError("--exo-mode " + o.exo_mode + ": strap '" + st.name + "' has stiffness " + fmt(st.stiffness) +
                       " N/m; its stretch is force / stiffness, so give --strap-stiffness > 0");
  return {exo_mode, assist};
}

Prepared prepareRun(const CommonOptions& o, System sys, Gait gait, std::string model_path, bool store_kinematics,
                    std::shared_ptr<SharedFit> shared_fit) {
  checkRecording(o, gait);
  sys = designedSystem(o, std::move(sys));
  const ExoSettings exo = checkedExoSettings(o, sys);
  const ExoMode exo_mode = exo.mode;
  const std::array<double, 2> assist = exo.assist;
  if (!o.grf.empty() && gait.periodic) throw InputError("--grf needs a recorded --gait, not the periodic default gait");
  // the plates' centres of pressure lie in the recording's frame, where its pelvis path places the body;
  // placed anew from the angles and the feet, the body walks elsewhere (on the shared treadmill trial its
  // feet were 1.7-2.3 m from the plates' centres of pressure)
  if (!o.grf.empty() && gait.pelvis_translation && !gait.has_base)
    throw InputError("--grf with the pelvis path left out (--ignore-pelvis-path): the plates' centres of pressure lie in the recording's "
                     "frame, where its pelvis path places the body; without it the body is placed anew from the angles and the feet, away "
                     "from the plates. Keep the path, or give the events with --events instead of --grf");
  MeasuredReactions grf;
  if (!o.grf.empty()) {
    grf = readGrfMot(o.grf, gait.t);  // its time and values checked (hexo/bounds.hpp)
    gait.contact = contactsFromReactions(grf);
  }
  // --contact-height finds the contacts from the feet's heights: a gait with events (given, from the
  // plates, or the default gait's own) has them already
  if (o.given.count("--contact-height") && (gait.has_events || !gait.contact.empty() || !o.events.empty()))
    throw InputError("--contact-height " + fmt(o.contact_height) + " m: it finds the feet's contacts from their heights, and " + gait.name +
                     " has its contacts from " + (!o.grf.empty() ? "the force plates (--grf)" : !o.events.empty() ? "--events" : "its own gait events") +
                     ", so it would change nothing");
  std::vector<std::string> edge_warnings;  // the given events' ends (eventEdgeWarnings)
  if (!o.events.empty()) {
    if (!o.grf.empty()) throw InputError("--events and --grf both give the gait events; give one");
    EventTimes ev;
    const double span = gait.periodic ? gait.period : gait.t.back() - gait.t.front();
    for (const std::string& spec : o.events) parseEventSpec(spec, gait.t.front(), span, ev);
    gait.contact = contactsFromEventTimes(gait.t, ev, gait.periodic ? gait.period : 0);
    gait.has_events = true;
    gait.event_times = ev;
    edge_warnings = eventEdgeWarnings(gait.t, ev, gait.periodic ? gait.period : 0);
  }
  GaitOptions go;
  go.exo_delay = exo_mode == ExoMode::Kinematic ? o.exo_delay : 0.0;
  go.contact_height = o.contact_height;
  go.positions_fallback = !o.given.count("--contact-height");  // asked for the heights' threshold: the heights' events
  go.input_cutoff = inputCutoff(o, gait);
  go.stored = store_kinematics;
  go.shared_fit = std::move(shared_fit);
  using FitMode = MotionFitOptions::Mode;
  go.fit.threads = go.threads = o.threads;
  go.fit.mode = o.fit == "full" ? FitMode::Full : o.fit == "contact" ? FitMode::Contact : o.fit == "none" ? FitMode::Off : FitMode::Auto;
  IdOptions id;
  id.split = o.split == "linear" ? SplitMethod::Linear : (o.split == "lever" ? SplitMethod::Lever : SplitMethod::Ren);
  id.horizontal = o.ds_horizontal == "com"     ? HorizontalSplit::TowardCom
                  : o.ds_horizontal == "pivot" ? HorizontalSplit::TowardPivot
                                               : HorizontalSplit::Share;
  if (!std::isnan(o.pivot_height) && id.horizontal != HorizontalSplit::TowardPivot)
    throw InputError("--pivot-height needs --ds-horizontal pivot");
  id.load_share = o.load_share == "paper" ? LoadShare::Paper : LoadShare::None;
  id.straps = !o.no_straps;
  id.exo_mode = exo_mode;
  id.assist_hip = assist[0], id.assist_knee = assist[1];
  id.exo_load = o.exo_load == "wearer" ? ExoLoad::Wearer : ExoLoad::Feet;
  id.exo_feet_bound = o.exo_feet == "bound";
  id.wearer_alone = true;  // the wearer without the exo: the baseline of summary.json's energetics
  id.threads = o.threads;
  InverseDynamics{sys, id};  // the remaining checks of the options, before any output
  // --assist-profile: the file read and checked before the motion fit, its torques at the samples after it
  const std::optional<AssistProfile> profile = o.assist_profile.empty() ? std::nullopt : std::optional(readAssistProfile(o.assist_profile));
  GaitKinematics kin = gaitKinematics(sys, gait, go);
  if (!o.grf.empty()) checkMeasuredCop(sys, kin, grf, o.grf);  // swapped plates, positions in mm: exit 2, not absurd torques
  if (profile) id.assist_torque = assistProfileTorques(o, *profile, sys, kin);
  std::vector<std::string> warnings = std::move(edge_warnings);
  // frames missing from a recording (steps of one and a half times its median step or more): the low-pass
  // ran on a uniform grid across them (lowpassFiltFiltAt), and the motion there is the splines'
  if (size_t widest = 0; !gait.periodic && gait.t.size() >= 3 && !uniformlySampled(gait.t, &widest)) {
    const double h = medianStep(gait.t);
    size_t gaps = 0;
    for (size_t k = 0; k + 1 < gait.t.size(); ++k) gaps += gait.t[k + 1] - gait.t[k] >= 1.5 * h;
    if (gaps) {
      auto ms = [](double x) { return fmt(std::round(x * 1e4) / 10) + " ms"; };
      const double d = gait.t[widest + 1] - gait.t[widest];
      warnings.push_back(gait.name + ": " + std::to_string(gaps) + " step(s) of frames missing (or of a clock that jitters: 1.5 times its " +
                         "median step or more), the widest from " + fmtTime(gait.t[widest]) + " to " + fmtTime(gait.t[widest + 1]) + " s (" + ms(d) +
                         " where its step is " + ms(h) + ", about " + std::to_string(static_cast<long>(std::llround(d / h)) - 1) + " frame(s))" +
                         (go.input_cutoff > 0 ? "; the low-pass ran on a uniform grid at that step" : "") +
                         ": across a gap the motion is the splines', not recorded");
    }
  }
  // a fit that ran out of iterations: its last iterate is what the inverse dynamics gets (before the
  // fit's grid, GaitOptions::fit_grid_per_knot, the default gait at 16, 20 and 28 samples a cycle:
  // base residuals of 227-393 N; with it converged at every count measured, 13-62 samples a cycle)
  if (kin.fit.applied && !kin.fit.converged)
    warnings.push_back("the motion fit did not converge in " + std::to_string(kin.fit.iterations) +
                       " iterations: the motion is its last iterate, and the moments may be far off");
  // the virtual pivot point: --pivot-height, or estimated from the gait's single support
  if (id.horizontal == HorizontalSplit::TowardPivot) {
    id.pivot_height = id.pivot_height_exo = o.pivot_height;
    const size_t before = warnings.size();
    id = resolvePivotHeights(sys, kin, id, &warnings);
    if (warnings.size() > before) warnings.back() += "; give --pivot-height to choose";
  }
  // no foot on the ground (a flight, by the events or the plates): walking has none, and the base
  // residual then carries the whole body; the longest such stretch, warned of
  {
    size_t best = 0, best_first = 0;
    for (size_t k = 0, run = 0; k < kin.support.size(); ++k) {
      const bool none = !kin.support[k].contact[0] && !kin.support[k].contact[1];
      run = none ? run + 1 : 0;
      if (run > best) best = run, best_first = k + 1 - run;
    }
    if (best > 1) {
      auto r3 = [](double x) { return fmt(std::round(x * 1000) / 1000); };
      const std::string span = r3(kin.t[best_first]) + " to " + r3(kin.t[best_first + best - 1]) + " s (" + std::to_string(best) + " samples";
      warnings.push_back(!o.grf.empty()
                             ? "no foot is on the force plates from " + span +
                                   "): the plates did not see those steps, so the base residual carries the body there and those rows "
                                   "are no result (the events with --events instead of --grf split the ground reactions from the motion)"
                             : "no foot is on the ground from " + span + (o.events.empty() ? "" : ", by the given --events") +
                                   "): walking has no flight, so the ground gives nothing there and the base residual carries the body; "
                                   "are the events right?");
    }
  }
  // the exo's mass in the kinematic mode: its motion is prescribed and its motors carry it, so the wearer
  // feels the exo only through the straps' stretch (the delay); measured: --exo-mass-scale 2 moves the
  // wearer's torques by 0.0 N m and the exo's hip by up to 12.7 N m
  if (exo_mode == ExoMode::Kinematic && (o.exo_mass_scale != 1.0 || !o.exo_link_mass.empty()))
    warnings.push_back(std::string(o.exo_mass_scale != 1.0 ? "--exo-mass-scale" : "--exo-link-mass") +
                       " in the kinematic mode changes the exo's torques, not the wearer's: the exo's motion is prescribed and its "
                       "motors carry its own mass, and the wearer feels it only through the straps' stretch; --exo-mode passive or "
                       "assist puts the exo's load on the wearer");
  // a recording whose legs hardly move: walking's hips and knees move through 40-60 deg, so angles
  // that span a few degrees are most likely radians read as degrees
  if (!gait.periodic && gait.angles.rows() > 1) {
    double widest = 0;
    for (int c = 1; c < kNumAngles; ++c) widest = std::max(widest, gait.angles.col(c).maxCoeff() - gait.angles.col(c).minCoeff());
    if (widest < kMinWalkingJointRange)
      warnings.push_back(gait.name + ": its hip, knee and ankle angles span at most " + fmt(std::round(widest * kRad2Deg * 100) / 100) +
                         " deg, where walking's hips and knees move through 40-60 deg: are they radians in a file that says degrees "
                         "(inDegrees=yes, a _deg column, --angle-unit deg)?");
  }
  // what the recording lacks, or says of where it was made
  if (!gait.periodic && !gait.has_base && !gait.pelvis_translation)  // a recording (a file or arrays), not the default gait
    warnings.push_back(gait.name + " has no pelvis translation (pelvis_tx and pelvis_ty, or base_x_m and base_y_m): the body's path was " +
                       (kin.fit.applied ? "fitted to the feet (docs/motion_fit.md)" : "rebuilt from the feet rolling on the ground") +
                       ", and the moments are less certain than with a recorded path (on the shared OpenSim trial their correlation with "
                       "OpenSim's falls from 0.888-0.985 to 0.639-0.857 without it; docs/validation.md)");
  const double foot_speed = stanceFootSpeed(sys, kin);
  if (gait.has_base && foot_speed < -kStanceFootSlide)
    warnings.push_back("the stance feet move back at " + fmt(std::round(-foot_speed * 100) / 100) + " m/s while the recorded pelvis advances at " +
                       fmt(std::round(kin.speed * 100) / 100 + 0.0) + " m/s: a treadmill's belt (walking at about " +
                       fmt(std::round((kin.speed - foot_speed) * 100) / 100) +
                       " m/s over it). A belt at a constant speed changes no moment, but the mean speed reported is the pelvis's over the "
                       "floor, not the walking speed");
  else if (gait.has_base && foot_speed > kStanceFootSlide)
    warnings.push_back("the stance feet slide forward at " + fmt(std::round(foot_speed * 100) / 100) +
                       " m/s in the recorded motion (a stance foot stands still over ground, and a treadmill carries it back): the pelvis "
                       "path, the angles and the model do not agree");
  Prepared p{std::move(sys), std::move(gait), std::move(kin), id, std::move(model_path), std::move(grf), std::move(warnings), go.input_cutoff};
  p.stance_foot_speed = foot_speed;
  return p;
}

void checkVerifyInput(const CommonOptions& o, const VerifyCli& v, const Prepared& p) {
  if (o.cycle == "each") throw InputError("--cycle each: hexo verify verifies one range of samples; give --cycle right, left or all");
  if (!v.wrong_mass_link.empty() && p.sys.human.find(v.wrong_mass_link) < 0 && p.sys.exo.find(v.wrong_mass_link) < 0)
    throw InputError("--wrong-mass-link: the model has no link named '" + v.wrong_mass_link + "'");
}

namespace {
/// A non-finite or absurd value in sample k of the inverse dynamics (a torque or moment beyond
/// bounds::kMaxResultTorque, a force beyond bounds::kMaxResultForce), as "<column> = <value> ...", or empty.
std::string badValue(const System& sys, const GaitKinematics& kin, size_t k, const IdSample& s) {
  std::string what;
  // the value's name is made only for the message: built for every check of every sample, the
  // names were 5 % of a default hexo id's instructions (callgrind)
  auto bad = [&](double v, double bound, auto name, const char* unit) {
    if (std::abs(v) <= bound) return false;
    what = std::string(name()) + " = " + fmt(v) + " " + unit + (std::isfinite(v) ? " (beyond +-" + fmt(bound) + " " + unit + ")" : " (not finite)");
    return true;
  };
  auto text = [](const char* t) { return [t] { return std::string(t); }; };
  const double T = bounds::kMaxResultTorque, F = bounds::kMaxResultForce;
  bool b = false;
  for (int c = 0; c < kNumCoords && !b; ++c)
    b = bad(kin.q_h(static_cast<Eigen::Index>(k), c), bounds::kMaxBaseX, [c] { return "human coordinate " + std::to_string(c); }, "") ||
        bad(kin.q_e(static_cast<Eigen::Index>(k), c), bounds::kMaxBaseX, [c] { return "exo coordinate " + std::to_string(c); }, "");
  for (size_t j = 0; j < 6 && !b; ++j)
    b = bad(s.tau_h[j], T, [j] { return std::string("human_") + kJointNames[j] + "_torque_Nm"; }, "N m") ||
        bad(s.tau_e[j], T, [j] { return std::string("exo_") + kJointNames[j] + "_torque_Nm"; }, "N m");
  for (int i = 0; i < 3 && !b; ++i)
    b = bad(s.residual_h[i], i < 2 ? F : T, [i] { return "human_residual[" + std::to_string(i) + "]"; }, i < 2 ? "N" : "N m") ||
        bad(s.residual_e[i], i < 2 ? F : T, [i] { return "exo_residual[" + std::to_string(i) + "]"; }, i < 2 ? "N" : "N m");
  for (size_t side = 0; side < 2 && !b; ++side)
    for (const auto* g : {&s.grf_h[side], &s.grf_e[side]})
      b = b || bad(g->F.x(), F, text("a ground reaction Fx"), "N") || bad(g->F.y(), F, text("a ground reaction Fy"), "N") ||
          bad(g->cop_x, 2 * bounds::kMaxBaseX, text("a centre of pressure"), "m") || bad(g->free_moment, T, text("a ground free moment"), "N m");
  for (size_t j = 0; j < s.straps.size() && !b; ++j)
    b = bad(s.straps[j].F_E.norm(), F, [&, j] { return "strap '" + sys.straps[j].name + "' force"; }, "N") ||
        bad(s.straps[j].stretch.norm(), 2 * bounds::kMaxBaseX, [&, j] { return "strap '" + sys.straps[j].name + "' stretch"; }, "m");
  return what;
}


/// A sample whose base residual means the feet do not carry the body: beyond the wearer's weight for a
/// fitted motion (the fit failed: a raw 60 Hz recording fitted unfiltered left 14.7 kN with the hip
/// changed by 76 deg), beyond kMaxResidualWeights weights on an unfitted route (recorded motion, with
/// or without measured reactions: the shared trial unfiltered at 60 Hz with its force plates, the noisiest
/// legitimate run, leaves 926 N, 1.3 body weights; a hip axis turned the other way, axis 0 0 -1, 2019 N
/// with the plates and 3750 N without). When the straps pull a quarter of the weight and half the
/// residual or more (stiff straps stretched by the exo's delay: 1e5 N/m left 705 N), the message says
/// so; the unfiltered trial's default straps, 183 N beside a residual beyond the weight, are not the
/// cause. Empty if the feet carry the body.
std::string residualFailure(const System& sys, const GaitKinematics& kin, const IdSample& s, bool measured) {
  constexpr double kMaxResidualWeights = 2.0;
  const double weight = sys.human.totalMass() * sys.human.gravity().norm(), force = std::hypot(s.residual_h[0], s.residual_h[1]);
  const bool fitted = kin.fit.applied;  // (with measured reactions too: the fit failed)
  if (force <= (fitted ? 1.0 : kMaxResidualWeights) * weight) return {};
  double strap = 0;
  for (const StrapReaction& r : s.straps) strap = std::max(strap, r.F_E.norm());
  const std::string straps = strap < 0.25 * weight || strap < 0.5 * force
                                 ? ""
                                 : "; the straps pull with up to " + fmt(std::round(strap)) + " N here (" +
                                       fmt(sys.straps.empty() ? 0.0 : sys.straps.front().stiffness) +
                                       " N/m, stretched by the exo's delay behind the wearer): stiffer straps need a smaller --exo-delay";
  const std::string head = "the wearer's base residual is " + fmt(std::round(force)) + " N, more than " +
                           (fitted ? std::string("the wearer's weight (") : fmt(kMaxResidualWeights) + " times the wearer's weight (") +
                           fmt(std::round(weight)) + " N): ";
  if (fitted) {
    double worst = 0;
    for (double c : kin.fit.max_change) worst = std::max(worst, c);
    return head + "the fitted motion (" + (kin.fit.converged ? "converged" : "NOT converged") + ", angles changed by up to " +
           fmt(std::round(worst * kRad2Deg * 10) / 10) + " deg) is not carried by the feet" +
           (straps.empty() ? "; a noisy recording needs its low-pass (--input-cutoff), a recording the model does not fit --fit none" : straps);
  }
  return head +
         (measured ? "the force plates, the motion and the model do not agree (the model's joint axes and segments, --pelvis-to-hip, the "
                     "plates' frame)"
                   : "the motion (not fitted) is not one the feet can carry (the model's joint axes and segments against the recording; "
                     "an unfiltered recording needs --input-cutoff)") +
         straps;
}
}  // namespace

std::string resultProblem(const System& sys, const GaitKinematics& kin, size_t k, const IdSample& s, bool measured) {
  if (std::string bad = badValue(sys, kin, k, s); !bad.empty()) return bad;
  return residualFailure(sys, kin, s, measured);
}

}  // namespace hexo::cli
