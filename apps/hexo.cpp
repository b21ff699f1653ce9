// hexo: command-line front end.
//   hexo id      inverse dynamics of human and exo over a gait, written as CSV
// Exit codes: 0 success, 2 bad input (file, option), 3 computation failed.
#include <hexo/gait.hpp>
#include <hexo/inverse_dynamics.hpp>
#include <hexo/io.hpp>
#include <hexo/system.hpp>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iostream>
#include <map>

namespace {

using namespace hexo;
using json = nlohmann::json;

struct CommonOptions {
  std::string model;
  std::string gait;
  int samples = 1000;
  std::string out = "hexo_out";
  bool force = false;
  double exo_delay = 0.010;
  double strap_k = -1, strap_c = -1;
  std::string split = "ren";
  std::string load_share = "none";
  bool no_straps = false;
  double contact_height = 0.010;
};

void addCommon(CLI::App& app, CommonOptions& o) {
  app.add_option("--model", o.model, "Model URDF with hexo extensions (default: the shipped models/human_exo.urdf)")
      ->check(CLI::ExistingFile);
  app.add_option("--gait", o.gait,
                 "Gait CSV: 'time' (s) and pitch, hip_r, knee_r, ankle_r, hip_l, knee_l, ankle_l with _deg or _rad "
                 "(default: the shipped OpenSim subject01 cycle)")
      ->check(CLI::ExistingFile);
  app.add_option("--samples", o.samples, "Samples per cycle of the default gait")->check(CLI::Range(13, 1000000))->capture_default_str();
  app.add_option("--out", o.out, "Output folder")->capture_default_str();
  app.add_flag("--force", o.force, "Replace results already in the output folder");
  app.add_option("--exo-delay", o.exo_delay, "Delay of the exo's joint angles behind the wearer's (s)")
      ->check(CLI::Range(0.0, 0.2))
      ->capture_default_str();
  app.add_option("--strap-stiffness", o.strap_k, "Stiffness of every strap (N/m; default: the model's, 3000)")
      ->check(CLI::Range(0.0, 1e8));
  app.add_option("--strap-damping", o.strap_c, "Damping of every strap (N s/m; default: the model's, 50)")->check(CLI::Range(0.0, 1e6));
  app.add_option("--split", o.split, "Double-support split of the ground reaction: ren (Ren et al. 2008) or linear")
      ->check(CLI::IsMember({"ren", "linear"}))
      ->capture_default_str();
  app.add_option("--load-share", o.load_share,
                 "none, or paper: the exo thighs also carry the wearer's upper-body mass (Zhang et al. eqs. 20-22)")
      ->check(CLI::IsMember({"none", "paper"}))
      ->capture_default_str();
  app.add_flag("--no-straps", o.no_straps, "Leave the strap forces out of the inverse dynamics");
  app.add_option("--contact-height", o.contact_height,
                 "A foot is loaded when its lowest point is this close to the ground (m; gaits without events)")
      ->check(CLI::Range(0.0, 0.2))
      ->capture_default_str();
}

struct Prepared {
  System sys;
  Gait gait;
  GaitKinematics kin;
  IdOptions id;
  std::string model_path;
};

Prepared prepare(const CommonOptions& o) {
  const std::string model_path = o.model.empty() ? defaultModelPath() : o.model;
  System sys = loadSystem(model_path);
  if (o.strap_k >= 0 || o.strap_c >= 0) {
    const double k = o.strap_k >= 0 ? o.strap_k : (sys.straps.empty() ? 0 : sys.straps[0].stiffness);
    sys = sys.withStraps(k, o.strap_c);
  }
  Gait gait = o.gait.empty() ? defaultGait(o.samples) : readGaitCsv(o.gait);
  GaitOptions go;
  go.exo_delay = o.exo_delay;
  go.contact_height = o.contact_height;
  IdOptions id;
  id.split = o.split == "linear" ? SplitMethod::Linear : SplitMethod::Ren;
  id.load_share = o.load_share == "paper" ? LoadShare::Paper : LoadShare::None;
  id.straps = !o.no_straps;
  GaitKinematics kin = gaitKinematics(sys, gait, go);
  return Prepared{std::move(sys), std::move(gait), std::move(kin), id, model_path};
}

json parameters(const CommonOptions& o, const Prepared& p) {
  json straps = json::array();
  for (const Strap& s : p.sys.straps)
    straps.push_back({{"name", s.name}, {"stiffness_N_per_m", s.stiffness}, {"damping_Ns_per_m", s.damping}});
  return {{"model", p.model_path},
          {"gait", p.gait.name},
          {"samples", p.kin.t.size()},
          {"exo_delay_s", o.exo_delay},
          {"split", o.split},
          {"load_share", o.load_share},
          {"straps_in_inverse_dynamics", !o.no_straps},
          {"straps", straps},
          {"contact_height_m", o.contact_height}};
}

int runId(const CommonOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  prepareOutputDir(o.out, o.force);
  Prepared p = prepare(o);
  const IdResult r = inverseDynamics(p.sys, p.kin, p.id);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  json peaks;
  for (const char* who : {"human", "exo"}) {
    for (int j = 0; j < 6; ++j) {
      double lo = 1e300, hi = -1e300;
      for (const IdSample& s : r.samples) {
        const double v = (std::string(who) == "human" ? s.tau_h : s.tau_e)[static_cast<size_t>(j)];
        lo = std::min(lo, v), hi = std::max(hi, v);
      }
      peaks[who][kJointNames[static_cast<size_t>(j)]] = {{"min_Nm", lo}, {"max_Nm", hi}};
    }
  }
  double max_strap = 0;
  for (const IdSample& s : r.samples)
    for (const StrapReaction& sr : s.straps) max_strap = std::max(max_strap, sr.F_E.norm());
  const json summary = {{"command", "id"},
                        {"parameters", parameters(o, p)},
                        {"mean_speed_m_per_s", p.kin.speed},
                        {"torque_range", peaks},
                        {"max_strap_force_N", max_strap},
                        {"max_base_residual_N", r.max_residual_force},
                        {"max_base_residual_Nm", r.max_residual_moment},
                        {"wall_time_s", wall}};
  const std::filesystem::path dir(o.out);
  writeFileAtomic(dir / "id.csv", idCsv(p.sys, p.kin, r));
  writeFileAtomic(dir / "summary.json", summary.dump(2) + "\n");

  std::cout << "hexo id: " << r.samples.size() << " samples of " << p.gait.name << "\n"
            << "  model " << p.model_path << "\n"
            << "  mean speed " << p.kin.speed << " m/s, max strap force " << max_strap << " N\n"
            << "  joint torque range (N m):        human             exo\n";
  for (int j = 0; j < 6; ++j) {
    const auto& h = peaks["human"][kJointNames[static_cast<size_t>(j)]];
    const auto& e = peaks["exo"][kJointNames[static_cast<size_t>(j)]];
    std::printf("    %-8s %8.1f .. %-8.1f %8.2f .. %-8.2f\n", kJointNames[static_cast<size_t>(j)], h["min_Nm"].get<double>(),
                h["max_Nm"].get<double>(), e["min_Nm"].get<double>(), e["max_Nm"].get<double>());
  }
  std::cout << "  base residual after the ground reactions: " << r.max_residual_force << " N, " << r.max_residual_moment
            << " N m (round-off)\n"
            << "  wrote " << (dir / "id.csv").string() << " and " << (dir / "summary.json").string() << " in " << wall << " s\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"hexo: dynamics of a person walking in a lower-limb exoskeleton"};
  app.require_subcommand(1);
  CommonOptions id_opt;
  CLI::App* id = app.add_subcommand("id", "Inverse dynamics of human and exo over a gait; writes id.csv and summary.json");
  addCommon(*id, id_opt);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return 2;
  }
  try {
    if (*id) return runId(id_opt);
  } catch (const InputError& e) {
    std::cerr << "hexo: error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "hexo: failed: " << e.what() << "\n";
    return 3;
  }
  return 0;
}
