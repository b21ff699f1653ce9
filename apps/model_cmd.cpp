#include "model_cmd.hpp"

#include "cli.hpp"

#include <hexo/errors.hpp>
#include <hexo/io.hpp>
#include <hexo/system.hpp>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <ostream>
#include <sstream>

namespace hexo::cli {

void addModelOptions(CLI::App& app, ModelCli& m) {
  // a finite number (the ranges are winterSegments' checks, named there)
  const CLI::Validator finite(
      [](std::string& text) -> std::string {
        const char* b = text.c_str();
        char* e = nullptr;
        const double v = std::strtod(b, &e);
        if (text.empty() || e != b + text.size() || !std::isfinite(v)) return "'" + text + "' is not a finite number";
        return std::string();
      },
      "FLOAT");
  app.add_option("--height", m.height,
                 "The subject's stature (m, " + fmt(kMinSubjectHeight) + " to " + fmt(kMaxSubjectHeight) +
                     "): segment lengths from Winter (2009) Fig. 4.1")
      ->check(finite);
  app.add_option("--mass", m.mass,
                 "The subject's body mass (kg, " + fmt(kMinSubjectMass) + " to " + fmt(kMaxSubjectMass) +
                     "): segment masses, centres of mass and inertias from Winter (2009) Table 4.1")
      ->check(finite);
  app.add_option("--subject", m.subject,
                 "A subject file instead of height and mass: per segment mass, centre of mass, inertia and joints "
                 "(docs/model.md; models/osim_to_subject.py writes one from an OpenSim model)")
      ->check(CLI::ExistingFile);
  app.add_option("--residuals-gait", m.residuals_gait,
                 "With --subject: a recording of the subject (an OpenSim motion file with the pelvis path) whose force plates "
                 "(--residuals-grf) set the torso's centre of mass, as OpenSim's residual reduction does: moved forward along the "
                 "torso so that the base's residual pitch moment is smallest (docs/model.md, \"The residual reduction's torso\")")
      ->check(CLI::ExistingFile);
  app.add_option("--residuals-grf", m.residuals_grf, "With --residuals-gait: its force plates (an OpenSim _grf.mot)")->check(CLI::ExistingFile);
  app.add_option("--residuals-cycle", m.residuals_cycle,
                 "With --residuals-gait: the samples whose residual counts: the first right or left gait cycle (from the plates' "
                 "heel strikes), or all")
      ->check(CLI::IsMember({"all", "right", "left"}))
      ->capture_default_str();
  app.add_option("--out", m.out, "The URDF to write (for hexo id --model)")->required();
  app.add_flag("--force", m.force, "Replace the file if it exists");
}

namespace {
Vec2<double> point(const nlohmann::json& v, const std::string& where) {
  if (!v.is_array() || v.size() != 2 || !v[0].is_number() || !v[1].is_number())
    throw InputError(where + " must be [x, y] in m");
  const Vec2<double> p(v[0].get<double>(), v[1].get<double>());
  if (!(std::abs(p.x()) <= 5 && std::abs(p.y()) <= 5)) throw InputError(where + " = [" + fmt(p.x()) + ", " + fmt(p.y()) + "]; expected a point within 5 m");
  return p;
}
double number(const nlohmann::json& v, const std::string& where) {
  if (!v.is_number() || !std::isfinite(v.get<double>())) throw InputError(where + " must be a finite number");
  return v.get<double>();
}
}  // namespace

// The format of models/make_human_exo.py's subject_segments(), entry for entry and with its messages.
SubjectSegments readSubjectFile(const std::string& path) {
  nlohmann::json d;
  try {
    d = nlohmann::json::parse(readInputFile(path, "subject file", 1u << 20));
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path + ": not JSON (" + e.what() + ")");
  }
  if (!d.is_object()) throw InputError(path + ": expected a JSON object with the segments upper_body, thigh, shank, foot");
  const std::pair<const char*, std::vector<const char*>> need[] = {{"upper_body", {"mass", "com", "I", "length"}},
                                                                   {"thigh", {"mass", "com", "I", "knee"}},
                                                                   {"shank", {"mass", "com", "I", "ankle"}},
                                                                   {"foot", {"mass", "com", "I", "heel", "toe"}}};
  for (const auto& [seg, keys] : need) {
    for (const char* k : keys)
      if (!d.contains(seg) || !d[seg].is_object() || !d[seg].contains(k)) throw InputError(path + ": segment '" + seg + "' needs '" + k + "'");
    const std::string w = path + ": segment '" + seg + "'";
    if (!(number(d[seg]["mass"], w + " mass") > 0) || !(number(d[seg]["I"], w + " I") > 0)) throw InputError(w + ": mass and I must be > 0");
  }
  SubjectSegments s;
  if (d.contains("name") && d["name"].is_string()) s.name = d["name"].get<std::string>();
  auto seg = [&](const char* k) {
    SubjectSegment g;
    const std::string w = path + ": segment '" + k + "'";
    g.mass = number(d[k]["mass"], w + " mass");
    g.com = point(d[k]["com"], w + " com");
    g.I = number(d[k]["I"], w + " I");
    return g;
  };
  s.upper_body = seg("upper_body"), s.thigh = seg("thigh"), s.shank = seg("shank"), s.foot = seg("foot");
  s.upper_body.length = number(d["upper_body"]["length"], path + ": segment 'upper_body' length");
  s.thigh.distal = point(d["thigh"]["knee"], path + ": segment 'thigh' knee");
  s.thigh.length = s.thigh.distal.norm();
  s.shank.distal = point(d["shank"]["ankle"], path + ": segment 'shank' ankle");
  s.shank.length = s.shank.distal.norm();
  s.foot.heel = point(d["foot"]["heel"], path + ": segment 'foot' heel");
  s.foot.toe = point(d["foot"]["toe"], path + ": segment 'foot' toe");
  s.foot.length = s.foot.toe.x() - s.foot.heel.x();
  if (d.contains("torso")) {
    const nlohmann::json& t = d["torso"];
    for (const char* k : {"mass", "I", "lumbar", "com"})
      if (!t.is_object() || !t.contains(k)) throw InputError(path + ": 'torso' needs '" + k + "'");
    Torso to;
    to.mass = number(t["mass"], path + ": 'torso' mass");
    to.I_com = number(t["I"], path + ": 'torso' I");
    if (!(to.mass > 0 && to.mass < s.upper_body.mass) || !(to.I_com > 0))
      throw InputError(path + ": 'torso': mass must be > 0 and below the upper body's, I > 0");
    to.lumbar = point(t["lumbar"], path + ": 'torso' lumbar");
    to.com = point(t["com"], path + ": 'torso' com");
    to.lumped_angle = t.contains("lumped_angle") ? number(t["lumped_angle"], path + ": 'torso' lumped_angle") : 0.0;
    s.torso = to;
  }
  if (d.contains("pelvis_to_hip")) {
    const Vec2<double> p = point(d["pelvis_to_hip"], path + ": 'pelvis_to_hip'");
    if (!(std::abs(p.x()) <= 1 && std::abs(p.y()) <= 1)) throw InputError(path + ": 'pelvis_to_hip' must be [x, y] in m, each within 1 m");
    s.pelvis_to_hip = p;
  }
  return s;
}

namespace {
/// The residual reduction's torso on a subject (--residuals-gait): the recording read as hexo id
/// reads it (its pelvis path placed by the subject's pelvis-to-hip offset, OpenSim's 6 Hz low-pass,
/// the plates' events), the samples of the chosen cycle, torsoShiftForResiduals.
TorsoShift residualTorsoShift(const SubjectSegments& s, const ModelCli& m) {
  CommonOptions o;
  o.gait = m.residuals_gait;
  o.grf = m.residuals_grf;
  o.no_straps = true;
  o.fit = "none";  // the recorded motion as it is, as OpenSim's residual reduction starts from
  const System sys = loadSystemFromString(humanExoUrdf(s, "residual reduction"), m.subject);
  o = withModelPelvis(o, sys);
  Gait gait = readGaitOf(o);
  if (!gait.has_base)
    throw InputError("--residuals-gait " + m.residuals_gait + ": no pelvis path (pelvis_tx and pelvis_ty); the residual reduction "
                     "needs the recorded motion of the whole body");
  const Prepared p = prepareRun(o, sys, std::move(gait), m.subject);
  SampleRange r{0, p.kin.t.size() - 1};
  if (m.residuals_cycle != "all") {
    const int side = m.residuals_cycle == "left" ? 1 : 0;
    const std::vector<SampleRange> cycles = gaitCycles(p.kin, side);
    if (cycles.empty())
      throw InputError("--residuals-cycle " + m.residuals_cycle + ": " + m.residuals_grf + " holds no complete " + m.residuals_cycle +
                       " cycle (from one heel strike to the next)");
    r = cycles.front();
  }
  return torsoShiftForResiduals(s, p.kin, p.grf, r.first, r.last);
}
}  // namespace

std::string modelUrdf(const ModelCli& m, TorsoShift* shift) {
  const bool hm = !std::isnan(m.height) || !std::isnan(m.mass);
  if (!m.subject.empty() && hm) throw InputError("--subject gives the whole wearer; give it without --height and --mass");
  const bool rra = !m.residuals_gait.empty() || !m.residuals_grf.empty();
  if (rra && m.subject.empty()) throw InputError("--residuals-gait sets a subject's torso: give it with --subject");
  if (rra && (m.residuals_gait.empty() || m.residuals_grf.empty()))
    throw InputError("--residuals-gait and --residuals-grf go together: the recording and its force plates");
  if (!rra && m.residuals_cycle != "all") throw InputError("--residuals-cycle " + m.residuals_cycle + " needs --residuals-gait");
  if (!m.subject.empty()) {
    SubjectSegments s = readSubjectFile(m.subject);
    if (!rra) return humanExoUrdf(s, "Generated by hexo model --subject " + m.subject + " (" + s.name + "); docs/model.md.");
    const TorsoShift t = residualTorsoShift(s, m);
    if (shift) *shift = t;
    s = withTorsoShift(s, t.shift);
    return humanExoUrdf(s, "Generated by hexo model --subject " + m.subject + " (" + s.name + ") --residuals-gait " + m.residuals_gait +
                               " --residuals-cycle " + m.residuals_cycle + ": the torso's centre of mass moved " +
                               fmt(std::round(t.shift * 1e4) / 1e4) + " m forward (the residual reduction's torso); docs/model.md.");
  }
  if (std::isnan(m.height)) throw InputError("--height is required (the subject's stature, m), or give --subject");
  if (std::isnan(m.mass)) throw InputError("--mass is required (the subject's body mass, kg), or give --subject");
  const SubjectSegments s = winterSegments(m.height, m.mass);
  return humanExoUrdf(s, "Generated by hexo model --height " + fmt(m.height) + " --mass " + fmt(m.mass) +
                             ": Winter (2009), Fig. 4.1 and Table 4.1; docs/model.md, \"A subject's model\".");
}

int runModel(const ModelCli& m, std::ostream& out) {
  namespace fs = std::filesystem;
  TorsoShift shift;
  const std::string urdf = modelUrdf(m, &shift);
  // what the file holds, as loaded back (the loader's checks included)
  // (named by its input: a subject file's segments, or the stature and mass, make what fails there)
  const std::string made_from = m.subject.empty() ? "the model of --height and --mass" : "the model made from " + m.subject;
  const System sys = loadSystemFromString(urdf, made_from);
  if (fs::is_directory(m.out)) throw InputError("--out " + m.out + " is a directory; expected the URDF file to write");
  if (fs::exists(m.out) && !m.force) throw InputError("--out " + m.out + " exists; give --force to replace it");
  {
    std::ofstream f(m.out, std::ios::binary | std::ios::trunc);
    f << urdf;
    f.close();
    if (!f) throw InputError("--out " + m.out + ": cannot write it (does its folder exist?)");
  }
  auto fmt = [](double x) {  // 4 decimals, for reading
    std::ostringstream os;
    os << std::round(x * 1e4) / 1e4;
    return os.str();
  };
  const Model& h = sys.human;
  const Segments& sg = sys.human_seg;
  auto len = [&](int child) { return h.body(child).X_parent_joint.p.norm(); };
  const double sole = -h.body(sg.foot_r).contacts.front().p_B.y() + h.body(sg.foot_r).contacts.front().radius;
  out << "hexo model: wrote " << m.out << "\n"
      << "  wearer " << fmt(h.totalMass()) << " kg: upper body " << fmt(h.body(sg.upper_body).inertia.mass) << ", thigh "
      << fmt(h.body(sg.thigh_r).inertia.mass) << ", shank " << fmt(h.body(sg.shank_r).inertia.mass) << ", foot "
      << fmt(h.body(sg.foot_r).inertia.mass) << " kg (each leg)\n"
      << "  thigh " << fmt(len(sg.shank_r)) << " m, shank " << fmt(len(sg.foot_r)) << " m, ankle " << fmt(sole)
      << " m above the sole: hip axis " << fmt(len(sg.shank_r) + len(sg.foot_r) + sole) << " m above the ground standing\n"
      << "  exo " << fmt(sys.exo.totalMass()) << " kg on the wearer's segment lengths; " << sys.straps.size() << " straps\n";
  // the exo keeps the adult device's masses (docs/model.md): on a light wearer it is a large share
  if (sys.exo.totalMass() > 0.25 * h.totalMass())
    out << "  WARNING: the exo's " << fmt(sys.exo.totalMass()) << " kg is " << fmt(std::round(100 * sys.exo.totalMass() / h.totalMass()))
        << " % of the wearer's " << fmt(h.totalMass()) << " kg: its masses are an adult device's; hexo id --exo-mass-scale or --exo-link-mass "
        << "sizes them\n";
  // Winter's fractions are of adults of ordinary build: far from it (WHO's severe thinness below 16 kg/m^2,
  // its class III obesity from 40) a segment's share of the mass is not the table's
  if (!std::isnan(m.height) && !std::isnan(m.mass)) {
    const double bmi = std::round(m.mass / (m.height * m.height) * 10) / 10;  // as printed
    if (bmi < 16 || bmi > 40)
      out << "  WARNING: --height " << fmt(m.height) << " m and --mass " << fmt(m.mass) << " kg give a body mass index of " << fmt(bmi)
          << " kg/m^2, outside 16 to 40 (WHO's severe thinness and class III obesity): Winter's (2009) shares of mass per segment are "
             "of adults of ordinary build and will not be this subject's\n";
  }
  if (!m.residuals_gait.empty())
    out << "  torso's centre of mass moved " << fmt(std::round(shift.shift * 1e4) / 10) << " mm forward along the torso (the residual reduction's step, "
        << m.residuals_cycle << " of " << m.residuals_gait << ", " << shift.samples << " samples): the base's residual pitch moment with the "
        << "force plates, mean " << fmt(shift.mean_before) << " -> " << fmt(shift.mean_after) << " N m, RMS " << fmt(shift.rms_before)
        << " -> " << fmt(shift.rms_after) << " N m\n";
  if (sys.pelvis_to_hip)
    out << "  hip axis in the recordings' pelvis frame: " << fmt(sys.pelvis_to_hip->x()) << " " << fmt(sys.pelvis_to_hip->y())
        << " m (motion files need no --pelvis-to-hip)\n";
  return 0;
}

}  // namespace hexo::cli
