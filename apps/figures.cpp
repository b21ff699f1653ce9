// The pictures of `hexo id` and `hexo verify` (apps/figures.hpp, docs/pictures.md).
#include "figures.hpp"

#include <hexo/errors.hpp>
#include <hexo/io.hpp>
#include <hexo/plot.hpp>
#include <hexo/render.hpp>
#include <hexo/rnea.hpp>
#include <hexo/tables.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <future>
#include <limits>
#include <sstream>

namespace hexo::figures {

namespace {

using plot::Axes;
using plot::Dash;
using plot::Figure;
namespace colors = plot::colors;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// OpenSim's guidance for residuals (OpenSim documentation, "Simulation with OpenSim: best practices"):
// residual forces below about 20 N, residual moments below about 75 N m in a walking trial
constexpr double kGuideForce = 20, kGuideMoment = 75;

/// Writes the figure as PNG and SVG; returns the picture's entry.
Picture save(const std::filesystem::path& dir, const std::string& stem, const Figure& fig) {
  plot::save(fig, dir / (stem + ".png"));
  plot::save(fig, dir / (stem + ".svg"));
  return {stem + ".png", fig.title, stem + ".svg"};
}

/// The double-support intervals among the samples [first, last], as shaded spans.
void shadeSupport(Axes& ax, const std::vector<double>& t, const std::vector<SupportState>& support, size_t first, size_t last) {
  for (size_t k = first; k <= last;) {
    if (!support[k].doubleSupport()) {
      ++k;
      continue;
    }
    const size_t k0 = k;
    while (k <= last && support[k].doubleSupport()) ++k;
    ax.span(t[k0], t[std::min(k, last)], "double support");
  }
}
std::string supportPhrase(const SupportState& s) {
  if (s.doubleSupport()) return "double support";
  if (s.contact[0]) return "right single support";
  if (s.contact[1]) return "left single support";
  return "no foot on the ground";
}

std::vector<double> slice(const std::vector<double>& v, size_t first, size_t last) {
  return {v.begin() + static_cast<std::ptrdiff_t>(first), v.begin() + static_cast<std::ptrdiff_t>(last) + 1};
}
template <class F> std::vector<double> column(size_t first, size_t last, F f) {
  std::vector<double> out;
  out.reserve(last - first + 1);
  for (size_t k = first; k <= last; ++k) out.push_back(f(k));
  return out;
}

const char* kJointTitle[3] = {"hip (+ flexion)", "knee (+ extension)", "ankle (+ dorsiflexion)"};

/// Hip, knee and ankle moments of one model, right solid and left dashed, OpenSim's (or another
/// reference's) grey under them; the right scale per kg of the wearer's mass, for the exo too (an
/// exo's torques are weighed against its wearer's, as assistance in N m/kg of body mass is).
Figure torqueFigure(const std::string& who, double mass, const Eigen::Ref<const Eigen::MatrixXd>& tau /* n x 6 */,
                    const std::vector<double>& t, const std::vector<SupportState>& support, size_t first, size_t last,
                    const MomentTable* compare, const plot::Color& color) {
  Figure fig(who + " joint moments", 3, 1, 960, 780);
  fig.note = "net joint moments, OpenSim's signs; shaded: double support" +
             (compare ? std::string("; grey: ") + std::filesystem::path(compare->source).filename().string() : std::string());
  for (int j = 0; j < 3; ++j) {
    Axes& ax = fig.at(j, 0);
    ax.title = kJointTitle[j];
    ax.ylabel = "moment (N m)";
    ax.y2_factor = 1 / mass;
    ax.y2label = "N m per kg of the wearer";
    if (j == 2) ax.xlabel = "time (s)";
    ax.xlim = std::pair(t[first], t[last]);
    shadeSupport(ax, t, support, first, last);
    if (compare)
      for (int side = 0; side < 2; ++side)
        if (!compare->tau[static_cast<size_t>(3 * side + j)].empty())
          ax.line(side == 0 ? "reference right" : "reference left", compare->t, compare->tau[static_cast<size_t>(3 * side + j)],
                  plot::Color{0.55, 0.55, 0.55}, side == 0 ? Dash::Solid : Dash::Dashed, 3.0);
    for (int side = 0; side < 2; ++side) {
      const int c = 3 * side + j;
      ax.line(side == 0 ? "right" : "left", slice(t, first, last), column(first, last, [&](size_t k) { return tau(static_cast<Eigen::Index>(k), c); }),
              color, side == 0 ? Dash::Solid : Dash::Dashed);
    }
  }
  return fig;
}

/// The ground reaction of each foot in a DAE frame: the force and its centre of pressure.
std::array<render::Reaction, 4> frameReactions(const System& sys, const SimFrame& fr) {
  const FrameGround g = frameGround(sys, fr);
  std::array<render::Reaction, 4> out{};
  for (size_t f = 0; f < 4; ++f) {
    out[f].F = g.foot[f];
    out[f].loaded = out[f].F.y() > 1.0;  // N: less is a foot skimming the ground
    out[f].cop_x = out[f].loaded ? g.cop_x[f] : 0;
  }
  return out;
}

/// Evenly spaced sample indices over [first, last] (n of them, the last excluded for a full cycle).
std::vector<size_t> spread(size_t first, size_t last, int n) {
  std::vector<size_t> out;
  for (int i = 0; i < n; ++i) out.push_back(first + static_cast<size_t>(std::lround(static_cast<double>(last - first) * i / n)));
  return out;
}
std::string percentOf(double t, double t0, double T) {
  char b[64];
  std::snprintf(b, sizeof b, "%.0f %%", 100 * (t - t0) / T);
  return b;
}
size_t nearestSample(const std::vector<double>& t, double at, size_t first, size_t last) {
  size_t best = first;
  for (size_t k = first; k <= last; ++k)
    if (std::abs(t[k] - at) < std::abs(t[best] - at)) best = k;
  return best;
}

/// Strip, frame and animation from a pose maker.
template <class MakePose>
void renders(const std::filesystem::path& dir, const System& sys, const std::vector<double>& t, size_t first, size_t last, double cycle_T,
             double frame_time, double strap_max, const std::string& what, MakePose makePose, std::vector<Picture>& out) {
  render::Style style;
  style.strap_force_max = std::max(10.0, 10 * std::ceil(strap_max / 10));
  render::Renderer ren(sys, style);
  const double t0 = t[first];
  auto caption = [&](size_t k, bool full) {
    std::string c = full ? "t = " + fmtFixed(t[k], 3) + " s" : "";
    if (cycle_T > 0) c += (full ? ",  " : "") + percentOf(t[k], t0, cycle_T) + (full ? " of the cycle" : "");
    return c;
  };
  const bool periodic_range = cycle_T > 0;
  // the strip: 8 poses across the range
  std::vector<render::Pose> poses;
  for (size_t k : spread(first, periodic_range ? last + 1 : last, 8)) {
    k = std::min(k, last);
    render::Pose p = makePose(k);
    p.caption = (periodic_range ? caption(k, false) : "t = " + fmtFixed(t[k], 2) + " s") + "  " + p.caption;
    poses.push_back(std::move(p));
  }
  const std::string across = periodic_range ? " across the cycle" : " across the written range";
  render::writePng(ren.strip(poses, what + across + " (wearer blue, exo orange; side view from the right)", 200, 360), dir / "strip.png");
  out.push_back({"strip.png", what + ": eight poses" + across, ""});
  // one frame at the chosen time (default: the middle of the range)
  const size_t kf = nearestSample(t, std::isnan(frame_time) ? 0.5 * (t[first] + t[last]) : frame_time, first, last);
  {
    render::Pose p = makePose(kf);
    p.caption = caption(kf, true) + ",  " + p.caption;
    render::writePng(ren.frame(p, 960, 540), dir / "frame.png");
    out.push_back({"frame.png", what + " at t = " + fmtFixed(t[kf], 3) + " s", ""});
  }
  // the animation: 24 frames across the range, at half the frame's size
  std::vector<render::Image> frames;
  const int n = 24;
  for (size_t k : spread(first, periodic_range ? last + 1 : last, n)) {
    k = std::min(k, last);
    render::Pose p = makePose(k);
    p.caption = caption(k, true) + ",  " + p.caption;
    frames.push_back(ren.frame(p, 480, 270, 2));
  }
  const double T = t[last] - t[first];
  render::writeGif(frames, dir / "cycle.gif", T / n);
  out.push_back({"cycle.gif", what + ": the whole range, animated (" + std::to_string(n) + " frames)", ""});
}

}  // namespace

MomentTable readMomentTable(const std::string& path) {
  const std::string ext = std::filesystem::path(path).extension().string();
  CsvTable table;
  if (ext == ".sto" || ext == ".mot") table = readStorage(path);
  else table = readIdCsv(path);  // a CSV: hexo's id.csv (its text column `support` left out) or any table of numbers
  MomentTable m;
  m.source = path;
  int tc = table.column("time");
  if (tc < 0) tc = table.column("time_s");
  if (tc < 0) throw InputError(path + ": --compare: no 'time' (or 'time_s') column; expected a moment table with a time column in s");
  for (const auto& row : table.rows) m.t.push_back(row[static_cast<size_t>(tc)]);
  const char* osim[6] = {"hip_flexion_r_moment", "knee_angle_r_moment", "ankle_angle_r_moment",
                         "hip_flexion_l_moment", "knee_angle_l_moment", "ankle_angle_l_moment"};
  int found = 0;
  for (size_t j = 0; j < 6; ++j) {
    int c = table.column(osim[j]);
    if (c < 0) c = table.column(std::string("human_") + kJointNames[j] + "_torque_Nm");
    if (c < 0) continue;
    ++found;
    for (const auto& row : table.rows) m.tau[j].push_back(row[static_cast<size_t>(c)]);
  }
  if (found == 0)
    throw InputError(path + ": --compare: none of the joint-moment columns hip_flexion_r_moment, knee_angle_r_moment, ankle_angle_r_moment "
                     "(and _l; OpenSim's inverse dynamics) or human_hip_r_torque_Nm, ... (hexo's id.csv)");
  if (m.t.size() < 2) throw InputError(path + ": --compare: fewer than two rows");
  return m;
}

std::vector<Picture> idFigures(const std::filesystem::path& dir, const System& sys, const GaitKinematics& kin, const IdResult& r,
                               SampleRange rows, const MomentTable* compare, bool one_cycle, double frame_time) {
  std::vector<Picture> out;
  const size_t a = rows.first, b = rows.last;
  const std::vector<double>& t = r.t;
  const std::vector<double> ts = slice(t, a, b);
  const size_t n = r.samples.size();
  // the renders run on a thread of their own while the plots are drawn (cairo and OSMesa keep no
  // shared state between surfaces and contexts): on two cores about half the wall time
  auto rendered = std::async(std::launch::async, [&] {
    std::vector<Picture> v;
    double strap_max = 0;
    for (size_t k = a; k <= b; ++k)
      for (const StrapReaction& s : r.samples[k].straps) strap_max = std::max(strap_max, s.F_E.norm());
    auto makePose = [&](size_t k) {
      render::Pose p;
      p.q_h = kin.q_h.row(static_cast<Eigen::Index>(k)).transpose();
      p.q_e = kin.q_e.row(static_cast<Eigen::Index>(k)).transpose();
      for (const StrapReaction& s : r.samples[k].straps) p.straps.push_back(s.F_E);
      for (int m = 0; m < 2; ++m)
        for (int side = 0; side < 2; ++side) {
          const FootReaction& f = (m == 0 ? r.samples[k].grf_h : r.samples[k].grf_e)[static_cast<size_t>(side)];
          p.grf[static_cast<size_t>(2 * m + side)] = {f.F, f.cop_x, f.loaded};
          p.contact[static_cast<size_t>(2 * m + side)] = kin.support[k].contact[static_cast<size_t>(side)];
        }
      p.caption = supportPhrase(kin.support[k]);
      return p;
    };
    const double T = one_cycle ? t[b] - t[a] + (kin.period > 0 && b + 1 == n ? t[1] - t[0] : 0.0) : 0.0;
    renders(dir, sys, t, a, b, T, frame_time, strap_max, "Inverse dynamics", makePose, v);
    return v;
  });
  // torques
  Eigen::MatrixXd th(static_cast<Eigen::Index>(n), 6), te(static_cast<Eigen::Index>(n), 6);
  for (size_t k = 0; k < n; ++k)
    for (int j = 0; j < 6; ++j)
      th(static_cast<Eigen::Index>(k), j) = r.samples[k].tau_h[static_cast<size_t>(j)],
                                 te(static_cast<Eigen::Index>(k), j) = r.samples[k].tau_e[static_cast<size_t>(j)];
  out.push_back(save(dir, "torques_human", torqueFigure("Wearer", sys.human.totalMass(), th, t, kin.support, a, b, compare, colors::human)));
  out.push_back(save(dir, "torques_exo", torqueFigure("Exo", sys.human.totalMass(), te, t, kin.support, a, b, nullptr, colors::exo)));
  // straps
  {
    Figure fig("Strap forces", 2, 1, 960, 620);
    fig.note = std::string(r.options.exo_mode == ExoMode::Kinematic ? "each strap's spring-damper force on the exo"
                                                                     : "each strap's force on the exo, solved from the exo's torques (its stretch: force / stiffness)") +
               " (the wearer gets the opposite); shaded: double support";
    const plot::Color pal[4] = {colors::purple, colors::green, colors::red, colors::human};
    Axes& f = fig.at(0, 0);
    Axes& s = fig.at(1, 0);
    f.title = "force magnitude", f.ylabel = "force (N)";
    s.title = "stretch from the standing rest offset", s.ylabel = "stretch (mm)", s.xlabel = "time (s)";
    for (Axes* ax : {&f, &s}) ax->xlim = std::pair(t[a], t[b]), shadeSupport(*ax, t, kin.support, a, b);
    for (size_t i = 0; i < sys.straps.size(); ++i) {
      // thigh straps green, shank straps purple, the left side dashed (other names: the palette in turn)
      const std::string& name = sys.straps[i].name;
      const bool left = name.size() > 2 && name.compare(name.size() - 2, 2, "_l") == 0;
      const plot::Color c = name.find("thigh") != std::string::npos ? colors::green
                            : name.find("shank") != std::string::npos ? colors::purple
                                                                     : pal[i % 4];
      const Dash d = left ? Dash::Dashed : Dash::Solid;
      f.line(sys.straps[i].name, ts, column(a, b, [&](size_t k) { return r.samples[k].straps[i].F_E.norm(); }), c, d);
      s.line(sys.straps[i].name, ts, column(a, b, [&](size_t k) { return 1000 * r.samples[k].straps[i].stretch.norm(); }), c, d);
    }
    out.push_back(save(dir, "straps", fig));
  }
  // joint power, P = tau qd (docs/design_studies.md): wearer, the wearer in the same gait without the exo, and exo
  {
    Figure fig("Joint power (right leg)", 1, 3, 960, 360);
    fig.note = "P = torque x joint angular velocity; positive: the joint does work; grey dashed: the wearer without the exo; shaded: double support";
    bool alone = false;
    for (size_t k = a; k <= b && !alone; ++k)
      for (double v : r.samples[k].tau_h_alone) alone = alone || v != 0;
    for (int j = 0; j < 3; ++j) {
      Axes& ax = fig.at(0, j);
      ax.title = std::string(kJointNames[static_cast<size_t>(j)]).substr(0, std::string(kJointNames[static_cast<size_t>(j)]).size() - 2);
      ax.ylabel = j == 0 ? "power (W)" : "", ax.xlabel = "time (s)";
      ax.xlim = std::pair(t[a], t[b]);
      shadeSupport(ax, t, kin.support, a, b);
      const int c = kHipR + j;
      auto power = [&](auto tau, const Eigen::MatrixXd& qd) {
        return column(a, b, [&](size_t k) { return tau(k) * qd(static_cast<Eigen::Index>(k), c); });
      };
      const auto js = static_cast<size_t>(j);
      if (alone) ax.line("wearer without the exo", ts, power([&](size_t k) { return r.samples[k].tau_h_alone[js]; }, kin.qd_h), colors::reference, Dash::Dashed);
      ax.line("wearer", ts, power([&](size_t k) { return r.samples[k].tau_h[js]; }, kin.qd_h), colors::human);
      ax.line("exo", ts, power([&](size_t k) { return r.samples[k].tau_e[js]; }, kin.qd_e), colors::exo);
    }
    out.push_back(save(dir, "joint_power", fig));
  }
  // ground reactions per foot
  {
    Figure fig("Ground reaction per foot", 2, 1, 960, 620);
    fig.note = std::string("force of the ground on each foot") +
               (exoFeetBound(r.options) ? " (on an exo foot, bound to the wearer's shoe, the ground's and the binding's together)" : "") +
               "; shaded: double support";
    Axes& v = fig.at(0, 0);
    Axes& h = fig.at(1, 0);
    v.title = "vertical", v.ylabel = "force (N)";
    h.title = "horizontal (+ forward)", h.ylabel = "force (N)", h.xlabel = "time (s)";
    for (Axes* ax : {&v, &h}) ax->xlim = std::pair(t[a], t[b]), shadeSupport(*ax, t, kin.support, a, b);
    for (int m = 0; m < 2; ++m)
      for (int side = 0; side < 2; ++side) {
        const std::string label = std::string(m == 0 ? "wearer " : "exo ") + (side == 0 ? "right" : "left");
        auto grf = [&](size_t k) -> const FootReaction& { return (m == 0 ? r.samples[k].grf_h : r.samples[k].grf_e)[static_cast<size_t>(side)]; };
        const plot::Color c = m == 0 ? colors::human : colors::exo;
        const Dash d = side == 0 ? Dash::Solid : Dash::Dashed;
        v.line(label, ts, column(a, b, [&](size_t k) { return grf(k).F.y(); }), c, d);
        h.line(label, ts, column(a, b, [&](size_t k) { return grf(k).F.x(); }), c, d);
      }
    out.push_back(save(dir, "ground_reactions", fig));
  }
  // centre of pressure along each foot, from the heel
  {
    Figure fig("Centre of pressure on the foot", 2, 1, 960, 620);
    fig.note = std::string("distance of each loaded foot's centre of pressure from its heel contact point, along the foot's heel-toe line") +
               (exoFeetBound(r.options) ? "; an exo foot's, bound to the wearer's shoe, may lie off its own sole (the pair's lies on the soles)" : "");
    Workspace<double> wh(sys.human), we(sys.exo);
    const VecX<double> zero = VecX<double>::Zero(kNumCoords);
    for (int side = 0; side < 2; ++side) {
      Axes& ax = fig.at(side, 0);
      ax.title = side == 0 ? "right foot" : "left foot";
      ax.ylabel = "from the heel (m)";
      if (side == 1) ax.xlabel = "time (s)";
      ax.xlim = std::pair(t[a], t[b]);
      shadeSupport(ax, t, kin.support, a, b);
      double foot_len = 0;
      for (int m = 0; m < 2; ++m) {
        const Model& model = m == 0 ? sys.human : sys.exo;
        const Segments& seg = m == 0 ? sys.human_seg : sys.exo_seg;
        Workspace<double>& ws = m == 0 ? wh : we;
        const auto& cs = model.body(seg.foot(side)).contacts;
        const auto [heel, toe] = std::minmax_element(cs.begin(), cs.end(), [](const ContactPoint& p, const ContactPoint& q) { return p.p_B.x() < q.p_B.x(); });
        foot_len = std::max(foot_len, (toe->p_B - heel->p_B).norm());
        std::vector<double> s;
        for (size_t k = a; k <= b; ++k) {
          const FootReaction& f = (m == 0 ? r.samples[k].grf_h : r.samples[k].grf_e)[static_cast<size_t>(side)];
          if (!f.loaded) {
            s.push_back(kNaN);
            continue;
          }
          const Eigen::VectorXd q = (m == 0 ? kin.q_h : kin.q_e).row(static_cast<Eigen::Index>(k)).transpose();
          forwardKinematics<double>(model, ws, q, zero, zero);
          const Vec2<double> ph = pointPosition(ws, seg.foot(side), heel->p_B), pt = pointPosition(ws, seg.foot(side), toe->p_B);
          const Vec2<double> u = (pt - ph).normalized();
          s.push_back((Vec2<double>(f.cop_x, 0) - ph).dot(u));  // the projection of (cop - heel) on the heel-toe line
        }
        ax.line(m == 0 ? "wearer" : "exo", ts, s, m == 0 ? colors::human : colors::exo, m == 0 ? Dash::Solid : Dash::Dashed);
      }
      ax.hline(0, "heel", colors::reference, Dash::Dotted);
      ax.hline(foot_len, "toe", colors::reference, Dash::Dashed);
    }
    out.push_back(save(dir, "centre_of_pressure", fig));
  }
  // base residuals
  {
    Figure fig("Base residuals after the ground reactions", 3, 1, 960, 780);
    fig.note = "what the ground reactions leave unbalanced on each model's base (like OpenSim's pelvis residuals); red: OpenSim's guidance";
    const char* titles[3] = {"horizontal force", "vertical force", "moment"};
    for (int c = 0; c < 3; ++c) {
      Axes& ax = fig.at(c, 0);
      ax.title = titles[c];
      ax.ylabel = c < 2 ? "force (N)" : "moment (N m)";
      if (c == 2) ax.xlabel = "time (s)";
      ax.xlim = std::pair(t[a], t[b]);
      shadeSupport(ax, t, kin.support, a, b);
      const double g = c < 2 ? kGuideForce : kGuideMoment;
      ax.hline(g, c < 2 ? "guidance, 20 N" : "guidance, 75 N m");
      ax.hline(-g, "");
      ax.line("wearer", ts, column(a, b, [&](size_t k) { return r.samples[k].residual_h[c]; }), colors::human);
      ax.line("exo", ts, column(a, b, [&](size_t k) { return r.samples[k].residual_e[c]; }), colors::exo, Dash::Dashed);
    }
    out.push_back(save(dir, "residuals", fig));
  }
  for (Picture& p : rendered.get()) out.push_back(std::move(p));
  return out;
}

std::vector<Picture> verifyFigures(const std::filesystem::path& dir, const System& sys, const GaitKinematics& kin, const VerifyResult& r,
                                   double frame_time) {
  std::vector<Picture> out;
  const std::vector<double>& t = r.t;
  if (t.size() < 2) return out;
  const size_t n = t.size(), m = static_cast<size_t>(r.sim_q_h.rows());
  const size_t last = n - 1;
  // support states at the output times (the verifier's times are the kinematics' samples)
  std::vector<SupportState> support(n);
  for (size_t k = 0; k < n; ++k) support[k] = kin.support[std::min(k, kin.support.size() - 1)];
  const char* jt[4] = {"right hip (+ flexion)", "right knee (+ extension)", "left hip (+ flexion)", "left knee (+ extension)"};
  // the renders (the reference, the replay's pose dashed over it) on a thread of their own, as in idFigures
  auto rendered = std::async(std::launch::async, [&] {
    std::vector<Picture> v;
    std::vector<size_t> output_frame;
    for (size_t f = 0; f < r.reference.frames.size(); ++f)
      if (r.reference.frames[f].is_output) output_frame.push_back(f);
    if (output_frame.size() < n) return v;  // a failed reference: no poses to draw
    double strap_max = 0;
    for (size_t k = 0; k < n; ++k)
      for (const Vec2<double>& f : r.reference.frames[output_frame[k]].spring_force) strap_max = std::max(strap_max, f.norm());
    auto makePose = [&](size_t k) {
      render::Pose p;
      const auto i = static_cast<Eigen::Index>(k);
      p.q_h = r.ref_q_h.row(i).transpose();
      p.q_e = r.ref_q_e.row(i).transpose();
      const SimFrame& fr = r.reference.frames[output_frame[k]];
      p.straps = fr.spring_force;
      p.grf = frameReactions(sys, fr);
      for (size_t f = 0; f < 4; ++f) p.contact[f] = p.grf[f].loaded;
      if (k < m) p.ghost_h = r.sim_q_h.row(i).transpose(), p.ghost_e = r.sim_q_e.row(i).transpose();
      p.caption = supportPhrase(support[k]);
      return p;
    };
    const double T = kin.period > 0 ? kin.period : t.back() - t.front();
    renders(dir, sys, t, 0, last, T, frame_time, strap_max, "Verification (dashed: the replay)", makePose, v);
    return v;
  });
  // reference vs simulated angles (the paper's figs. 5 and 6)
  for (int s = 0; s < 2; ++s) {
    Figure fig(std::string(s == 0 ? "Wearer" : "Exo") + ": reference and replayed hip and knee angles", 2, 2, 960, 640);
    fig.note = r.given_torques ? "reference: the given motion placed on the contact model; replay: the given torques driving hips and knees, no feedback; shaded: double support"
                               : "reference: the motion-driven DAE; replay: the Newton-Euler torques driving the joints, no feedback; shaded: double support";
    const Eigen::MatrixXd& ref = s == 0 ? r.ref_q_h : r.ref_q_e;
    const Eigen::MatrixXd& sim = s == 0 ? r.sim_q_h : r.sim_q_e;
    for (int j = 0; j < 4; ++j) {
      Axes& ax = fig.at(j / 2, j % 2);
      ax.title = jt[j];
      ax.ylabel = "angle (deg)";
      if (j >= 2) ax.xlabel = "time (s)";
      ax.xlim = std::pair(t.front(), t.back());
      shadeSupport(ax, t, support, 0, last);
      const int c = kVerifiedCoords[static_cast<size_t>(j)];
      ax.line("reference", t, column(0, last, [&](size_t k) { return kRad2Deg * ref(static_cast<Eigen::Index>(k), c); }), colors::reference,
              Dash::Solid, 3.2);
      if (m > 0)
        ax.line("replay", slice(t, 0, m - 1), column(0, m - 1, [&](size_t k) { return kRad2Deg * sim(static_cast<Eigen::Index>(k), c); }),
                s == 0 ? colors::human : colors::exo, Dash::Dashed, 1.8);
    }
    out.push_back(save(dir, s == 0 ? "angles_human" : "angles_exo", fig));
  }
  // the errors with the paper's bands (fig. 7)
  if (m > 0) {
    Figure fig("Replay minus reference, with the paper's bands", 2, 2, 960, 640);
    fig.note = "green band: Zhang et al. 2019, fig. 7 (hip -0.5 to 1.5 deg, knee -2.5 to 2.5 deg); shaded: double support";
    for (int j = 0; j < 4; ++j) {
      Axes& ax = fig.at(j / 2, j % 2);
      ax.ylabel = "error (deg)";
      if (j >= 2) ax.xlabel = "time (s)";
      ax.xlim = std::pair(t.front(), t.back());
      shadeSupport(ax, t, support, 0, last);
      const double* band = j % 2 == 0 ? kPaperHipBand : kPaperKneeBand;
      ax.band(band[0], band[1], "paper's band");
      const int c = kVerifiedCoords[static_cast<size_t>(j)];
      // errors far inside the band are flat lines at this scale: the title gives their largest size
      double emax[2] = {0, 0};
      for (int s = 0; s < 2; ++s)
        for (size_t k = 0; k < m; ++k) {
          const auto i = static_cast<Eigen::Index>(k);
          emax[s] = std::max(emax[s], kRad2Deg * std::abs((s == 0 ? r.sim_q_h : r.sim_q_e)(i, c) - (s == 0 ? r.ref_q_h : r.ref_q_e)(i, c)));
        }
      char buf[160];
      std::snprintf(buf, sizeof buf, "%s: max |error| %.3g deg wearer, %.3g deg exo", jt[j], emax[0], emax[1]);
      ax.title = buf;
      for (int s = 0; s < 2; ++s) {
        const Eigen::MatrixXd& ref = s == 0 ? r.ref_q_h : r.ref_q_e;
        const Eigen::MatrixXd& sim = s == 0 ? r.sim_q_h : r.sim_q_e;
        ax.line(s == 0 ? "wearer" : "exo", slice(t, 0, m - 1), column(0, m - 1, [&](size_t k) {
                  const auto i = static_cast<Eigen::Index>(k);
                  return kRad2Deg * (sim(i, c) - ref(i, c));
                }),
                s == 0 ? colors::human : colors::exo, s == 0 ? Dash::Solid : Dash::Dashed);
      }
    }
    out.push_back(save(dir, "angle_errors", fig));
  }
  // residual support against OpenSim's guidance for residuals: in the reference (the verifier's own
  // torques), in the replay (given torques: what held the replayed body)
  {
    const bool replay = r.given_torques;
    const size_t ns = replay ? std::min(r.replay.frames.size(), n) : n;
    Figure fig(replay ? "Residual support in the replay" : "Residual support in the reference", 2, 1, 960, 620);
    fig.note = replay ? "the pitch moments and base forces that held the replay's upper bodies to the motion; red: OpenSim's residual guidance"
                      : "the pitch moments and base forces that held the motion-driven reference on its path; red: OpenSim's residual guidance";
    Axes& mo = fig.at(0, 0);
    Axes& fo = fig.at(1, 0);
    mo.title = "upper-body pitch moment", mo.ylabel = "moment (N m)";
    fo.title = "base force magnitude", fo.ylabel = "force (N)", fo.xlabel = "time (s)";
    for (Axes* ax : {&mo, &fo}) ax->xlim = std::pair(t.front(), t.back()), shadeSupport(*ax, t, support, 0, last);
    mo.hline(kGuideMoment, "guidance, 75 N m"), mo.hline(-kGuideMoment, "");
    fo.hline(kGuideForce, "guidance, 20 N");
    for (int s = 0; s < 2 && ns > 1; ++s) {
      const plot::Color c = s == 0 ? colors::human : colors::exo;
      const Dash d = s == 0 ? Dash::Solid : Dash::Dashed;
      const auto su = static_cast<size_t>(s);
      mo.line(s == 0 ? "wearer" : "exo", slice(t, 0, ns - 1), column(0, ns - 1, [&](size_t k) {
                return replay ? r.replay.frames[k].angle_moment[su] : r.support_moment(static_cast<Eigen::Index>(k), s);
              }),
              c, d);
      fo.line(s == 0 ? "wearer" : "exo", slice(t, 0, ns - 1), column(0, ns - 1, [&](size_t k) {
                const auto i = static_cast<Eigen::Index>(k);
                return replay ? r.replay.frames[k].support_force[su].norm() : std::hypot(r.support_force(i, 2 * s), r.support_force(i, 2 * s + 1));
              }),
              c, d);
    }
    out.push_back(save(dir, "support", fig));
  }
  // the replayed torques (Newton-Euler on the reference), the DAE's constraint torques dotted over them
  {
    Figure fig("Replayed hip and knee torques", 2, 2, 960, 640);
    fig.note = r.given_torques ? "solid/dashed: the given torques (what the replay applies); dotted: the torques the DAE needs along the placed motion"
                               : "solid/dashed: Newton-Euler torques on the reference motion (what the replay applies); dotted: the torques the DAE's motion constraints needed";
    const int jcol[4] = {0, 1, 3, 4};  // hip_r, knee_r, hip_l, knee_l among the six joints
    for (int j = 0; j < 4; ++j) {
      Axes& ax = fig.at(j / 2, j % 2);
      ax.title = jt[j];
      ax.ylabel = "torque (N m)";
      if (j >= 2) ax.xlabel = "time (s)";
      ax.xlim = std::pair(t.front(), t.back());
      shadeSupport(ax, t, support, 0, last);
      for (int s = 0; s < 2; ++s) {
        const Eigen::MatrixXd& ne = s == 0 ? r.tau_ne_h : r.tau_ne_e;
        ax.line(s == 0 ? "wearer" : "exo", t, column(0, last, [&](size_t k) { return ne(static_cast<Eigen::Index>(k), jcol[j]); }),
                s == 0 ? colors::human : colors::exo, s == 0 ? Dash::Solid : Dash::Dashed, 2.2);
      }
      for (int s = 0; s < 2; ++s) {
        const Eigen::MatrixXd& dae = s == 0 ? r.tau_dae_h : r.tau_dae_e;
        ax.line("DAE constraints", t, column(0, last, [&](size_t k) { return dae(static_cast<Eigen::Index>(k), jcol[j]); }),
                plot::Color{0.1, 0.1, 0.1}, Dash::Dotted, 1.4);
      }
    }
    out.push_back(save(dir, "torques_replayed", fig));
  }
  for (Picture& p : rendered.get()) out.push_back(std::move(p));
  return out;
}

namespace {
std::string escape(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '<') o += "&lt;";
    else if (c == '>') o += "&gt;";
    else if (c == '&') o += "&amp;";
    else if (c == '"') o += "&quot;";
    else o += c;
  }
  return o;
}
std::string value(const nlohmann::json& v) {
  if (v.is_number_float()) {
    char b[64];
    std::snprintf(b, sizeof b, "%.6g", v.get<double>());
    return b;
  }
  if (v.is_string()) return v.get<std::string>();
  if (v.is_array() && std::all_of(v.begin(), v.end(), [](const nlohmann::json& e) { return e.is_primitive(); })) {
    std::string s;
    for (const auto& e : v) s += (s.empty() ? "" : ", ") + value(e);
    return "[" + s + "]";
  }
  return v.dump();
}
/// One table row per scalar, nested keys joined by " / ".
void rows(const nlohmann::json& j, const std::string& prefix, std::ostringstream& os) {
  for (auto it = j.begin(); it != j.end(); ++it) {
    const std::string key = prefix.empty() ? it.key() : prefix + " / " + it.key();
    if (it->is_object()) rows(*it, key, os);
    else if (it->is_array() && !it->empty() && it->front().is_object()) {
      for (size_t i = 0; i < it->size(); ++i) rows((*it)[i], key + " " + std::to_string(i + 1), os);
    } else
      os << "<tr><th>" << escape(key) << "</th><td>" << escape(value(*it)) << "</td></tr>\n";
  }
}
}  // namespace

void writeIndexHtml(const std::filesystem::path& dir, const std::string& heading, const nlohmann::json& summary,
                    const std::vector<std::string>& warnings, const std::vector<Picture>& pictures,
                    const std::vector<std::string>& data_files) {
  std::ostringstream os;
  os << "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>" << escape(heading) << "</title>\n"
     << "<style>\nbody{font-family:'DejaVu Sans',Arial,sans-serif;margin:2em auto;max-width:1000px;color:#222}\n"
        "table{border-collapse:collapse;font-size:13px;margin:1em 0}th,td{border:1px solid #ccc;padding:3px 8px;text-align:left;vertical-align:top}\n"
        "th{background:#f3f3f3;font-weight:normal}figure{margin:1.5em 0}img{max-width:100%;border:1px solid #ddd}\n"
        ".warn{background:#fff3cd;border:1px solid #e0c36a;padding:.6em 1em}figcaption{font-size:14px;margin:.3em 0}\n</style>\n"
     << "</head>\n<body>\n<h1>" << escape(heading) << "</h1>\n";
  if (!warnings.empty()) {
    os << "<div class=\"warn\"><b>Warnings</b><ul>\n";
    for (const std::string& w : warnings) os << "<li>" << escape(w) << "</li>\n";
    os << "</ul></div>\n";
  }
  nlohmann::json results = summary;
  nlohmann::json params = results.contains("parameters") ? results["parameters"] : nlohmann::json::object();
  results.erase("parameters");
  os << "<h2>Summary</h2>\n";
  // the results a reader looks for first: one table per kind, then every top-level number
  // a number with `d` decimals, or empty when the summary lacks it
  auto fixed = [](const nlohmann::json& j, const char* key, int d) {
    if (!j.contains(key) || !j[key].is_number()) return std::string();
    return fmtFixed(j[key].get<double>(), d);
  };
  if (results.contains("torque_range")) {
    const auto& tr = results["torque_range"];
    os << "<table>\n<tr><th>joint moment</th><th>wearer min (N m)</th><th>wearer max (N m)</th><th>wearer min (N m/kg)</th>"
          "<th>wearer max (N m/kg)</th><th>exo min (N m)</th><th>exo max (N m)</th></tr>\n";
    for (const char* j : kJointNames)
      if (tr.contains("human") && tr["human"].contains(j) && tr.contains("exo") && tr["exo"].contains(j)) {
        const auto &h = tr["human"][j], &e = tr["exo"][j];
        os << "<tr><th>" << j << "</th><td>" << fixed(h, "min_Nm", 1) << "</td><td>" << fixed(h, "max_Nm", 1) << "</td><td>"
           << fixed(h, "min_Nm_per_kg", 2) << "</td><td>" << fixed(h, "max_Nm_per_kg", 2) << "</td><td>" << fixed(e, "min_Nm", 1)
           << "</td><td>" << fixed(e, "max_Nm", 1) << "</td></tr>\n";
      }
    os << "</table>\n";
  }
  if (results.contains("physical_checks")) {
    const auto& pc = results["physical_checks"];
    os << "<table>\n<tr><th>base residual</th><th>force peak (N)</th><th>force rms (N)</th><th>moment peak (N m)</th>"
          "<th>moment rms (N m)</th><th>within OpenSim's guidance (20 N, 75 N m)</th></tr>\n";
    for (const char* who : {"human", "exo"})
      if (pc.contains(who) && pc[who].contains("residual_force_N") && pc[who].contains("residual_moment_Nm")) {
        const auto& w = pc[who];
        os << "<tr><th>" << (std::string(who) == "human" ? "wearer" : "exo") << "</th><td>" << fixed(w["residual_force_N"], "max", 1)
           << "</td><td>" << fixed(w["residual_force_N"], "rms", 1) << "</td><td>" << fixed(w["residual_moment_Nm"], "max", 1) << "</td><td>"
           << fixed(w["residual_moment_Nm"], "rms", 1) << "</td><td>" << (w.value("within_guidance", false) ? "yes" : "no") << "</td></tr>\n";
      }
    os << "</table>\n";
  }
  if (results.contains("angle_error_deg")) {
    const auto& ae = results["angle_error_deg"];
    os << "<table>\n<tr><th>replay - reference (deg)</th><th>wearer min</th><th>wearer max</th><th>wearer rms</th><th>exo min</th>"
          "<th>exo max</th><th>exo rms</th><th>paper's band</th></tr>\n";
    for (const char* j : kVerifiedJoints) {
      if (!ae.contains("human") || !ae["human"].contains(j) || !ae.contains("exo") || !ae["exo"].contains(j)) continue;
      const double* band = std::string(j).rfind("hip", 0) == 0 ? kPaperHipBand : kPaperKneeBand;
      os << "<tr><th>" << j << "</th>";
      for (const char* who : {"human", "exo"})
        for (const char* k : {"min", "max", "rms"}) os << "<td>" << value(ae[who][j][k]) << "</td>";
      os << "<td>" << band[0] << " to " << band[1] << "</td></tr>\n";
    }
    os << "</table>\n";
  }
  if (results.contains("residual_support")) {
    const auto& rs = results["residual_support"];
    os << "<table>\n<tr><th>residual support in the reference</th><th>pitch moment peak (N m)</th><th>pitch moment rms (N m)</th>"
          "<th>base force peak (N)</th></tr>\n";
    for (const char* who : {"human", "exo"})
      if (rs.contains(who))
        os << "<tr><th>" << (std::string(who) == "human" ? "wearer" : "exo") << "</th><td>" << fixed(rs[who], "pitch_moment_max_abs_Nm", 1)
           << "</td><td>" << fixed(rs[who], "pitch_moment_rms_Nm", 1) << "</td><td>" << fixed(rs[who], "base_force_max_N", 1) << "</td></tr>\n";
    os << "</table>\n";
  }
  os << "<table>\n";
  for (auto it = results.begin(); it != results.end(); ++it)
    if (it->is_primitive() || (it->is_array() && !it->empty() && it->front().is_number()))
      os << "<tr><th>" << escape(it.key()) << "</th><td>" << escape(value(*it)) << "</td></tr>\n";
  os << "</table>\n<details><summary>Every value of summary.json</summary>\n<table>\n";
  rows(results, "", os);
  os << "</table>\n</details>\n<details><summary>Parameters</summary>\n<table>\n";
  rows(params, "", os);
  os << "</table>\n</details>\n<p>Data: ";
  for (size_t i = 0; i < data_files.size(); ++i) os << (i ? ", " : "") << "<a href=\"" << escape(data_files[i]) << "\">" << escape(data_files[i]) << "</a>";
  os << "</p>\n<h2>Pictures</h2>\n";
  for (const Picture& p : pictures) {
    os << "<figure>\n<figcaption>" << escape(p.title);
    if (!p.vector.empty()) os << " (<a href=\"" << escape(p.vector) << "\">SVG</a>)";
    os << "</figcaption>\n<img src=\"" << escape(p.file) << "\" alt=\"" << escape(p.title) << "\">\n</figure>\n";
  }
  os << "</body>\n</html>\n";
  writeFileAtomic(dir / "index.html", os.str());
}

}  // namespace hexo::figures
