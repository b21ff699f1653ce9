// Motion fitted to the model (include/hexo/motion_fit.hpp, docs/motion_fit.md).
#include <hexo/motion_fit.hpp>
#include <hexo/gait.hpp>
#include <hexo/errors.hpp>
#include <hexo/io.hpp>
#include <hexo/rnea.hpp>
#include <hexo/pack.hpp>

#include "rnea_batch_clones.hpp"
#include "kept_allocator.hpp"
#include "side_worker.hpp"

#include <Eigen/Cholesky>
#include <Eigen/SparseCholesky>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstring>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <thread>
#include <utility>

namespace hexo {

static_assert(std::tuple_size_v<decltype(MotionFitReport::rms_change)> == kNumAngles);

namespace {

/// Uniform quintic B-splines: C4, so the fitted motion's third derivative is continuous (a cubic's
/// jumps at every knot, which the forward model's multistep integrator and finite differences of
/// the motion both feel). On segment s, with f in [0, 1) the position in it,
///   y = sum_{r=0..5} c_{s+r} N5(f + 5 - r),
/// N_p the cardinal B-spline of degree p on [0, p+1]: N_0 = 1 on [0, 1),
///   N_p(x) = (x N_{p-1}(x) + (p + 1 - x) N_{p-1}(x - 1)) / p.
/// Each N5(f + 5 - r) is one polynomial piece in f, the recursion expanded (with exact fractions):
///   N5(f + 5 - r) = sum_{j=0..5} kQuintic[r][j] f^j / 120,
/// the uniform quintic's basis matrix (Cohen and Riesenfeld 1982; Qin 2000, "General matrix
/// representations for B-splines", The Visual Computer 16). tests/test_motion_fit.cpp checks it
/// against the recursion. Horner in f: about 150 operations, against about 1600 instructions for the
/// recursion's table, which the fit evaluated 170 000 times (docs/performance.md).
constexpr int kDeg = 5;
constexpr int kTerms = kDeg + 1;
constexpr double kQuintic[kTerms][kTerms] = {{1, -5, 10, -10, 5, -1},   {26, -50, 20, 20, -20, 5}, {66, 0, -60, 0, 30, -10},
                                             {26, 50, 20, -20, -20, 10}, {1, 5, 10, 10, 5, -5},    {0, 0, 0, 0, 0, 1}};

struct Blend {
  int idx[kTerms];
  double b[kTerms], d1[kTerms], d2[kTerms];  // d/dt and d^2/dt^2 (already divided by h, h^2)
};

Blend blend(double t0, double h, int segments, bool periodic, double t) {
  double u = (t - t0) / h;
  int s;
  if (periodic) {
    u -= segments * std::floor(u / segments);
    s = std::min(static_cast<int>(std::floor(u)), segments - 1);
  } else {
    s = std::clamp(static_cast<int>(std::floor(u)), 0, segments - 1);
  }
  const double f = u - s;
  const double k0 = 1.0 / 120, k1 = k0 / h, k2 = k1 / h;
  Blend B;
  for (int r = 0; r < kTerms; ++r) {
    const double* a = kQuintic[r];
    B.b[r] = k0 * (a[0] + f * (a[1] + f * (a[2] + f * (a[3] + f * (a[4] + f * a[5])))));
    B.d1[r] = k1 * (a[1] + f * (2 * a[2] + f * (3 * a[3] + f * (4 * a[4] + f * 5 * a[5]))));
    B.d2[r] = k2 * (2 * a[2] + f * (6 * a[3] + f * (12 * a[4] + f * 20 * a[5])));
    B.idx[r] = periodic ? (s + r) % segments : s + r;
  }
  return B;
}

/// A stance: the samples (with the time shift that unrolls a periodic gait's cycle) over which a foot
/// is loaded without a break, and where its anchors sit among the unknowns.
struct Stance {
  int side = 0;
  std::vector<std::pair<int, double>> samples;  // (sample, shift s): the foot is loaded at time t_k + s
  double t_start = 0;
  int anchor = -1;  // first anchor unknown (one per contact point of the foot)
};

std::vector<Stance> stances(const std::vector<double>& t, const std::vector<std::array<bool, 2>>& contact, double period) {
  const int n = static_cast<int>(t.size());
  std::vector<Stance> out;
  for (int side = 0; side < 2; ++side) {
    auto loaded = [&](int k) { return contact[static_cast<size_t>(k)][static_cast<size_t>(side)]; };
    int k = 0;
    std::vector<Stance> runs;
    while (k < n) {
      if (!loaded(k)) {
        ++k;
        continue;
      }
      Stance s;
      s.side = side;
      while (k < n && loaded(k)) s.samples.push_back({k, 0.0}), ++k;
      runs.push_back(std::move(s));
    }
    // a periodic gait: a stance over the cycle's end continues at its start, one period later
    if (period > 0 && runs.size() >= 2 && runs.front().samples.front().first == 0 && runs.back().samples.back().first == n - 1) {
      for (const auto& [kk, sh] : runs.front().samples) runs.back().samples.push_back({kk, sh + period});
      runs.erase(runs.begin());
    } else if (period > 0 && runs.size() == 1 && runs.front().samples.size() == static_cast<size_t>(n)) {
      throw InputError("motion fit: the " + std::string(side ? "left" : "right") + " foot is loaded over the whole cycle");
    }
    for (Stance& s : runs) {
      s.t_start = t[static_cast<size_t>(s.samples.front().first)] + s.samples.front().second;
      out.push_back(std::move(s));
    }
  }
  return out;
}

/// Each foot's fraction u in (0, 1) of its swing at every sample, [2 k + side]: 0 at its last
/// loaded sample, 1 at its next first one. -1 where the foot is loaded or its swing is cut by the
/// recording's start or end (a periodic gait's swing over the cycle's end continues at its start).
std::vector<double> swingPhases(const std::vector<double>& t, const std::vector<std::array<bool, 2>>& contact, double period,
                                const std::vector<Stance>& runs) {
  const int n = static_cast<int>(t.size());
  std::vector<double> u(static_cast<size_t>(2 * n), -1.0);
  for (int side = 0; side < 2; ++side) {
    std::vector<std::pair<double, double>> st;  // this foot's stances: the times of their first and last loaded samples
    for (const Stance& r : runs)
      if (r.side == side) st.push_back({r.t_start, t[static_cast<size_t>(r.samples.back().first)] + r.samples.back().second});
    std::sort(st.begin(), st.end());
    if (period > 0 && !st.empty()) st.push_back({st.front().first + period, st.front().second + period});
    for (size_t i = 0; i + 1 < st.size(); ++i) {
      const double off = st[i].second, on = st[i + 1].first;
      for (int k = 0; k < n; ++k) {
        if (contact[static_cast<size_t>(k)][static_cast<size_t>(side)]) continue;
        // a periodic gait's stances are unrolled forward: its swing samples sit at t_k or t_k + period
        for (const double shift : {0.0, period > 0 ? period : 0.0}) {
          const double tk = t[static_cast<size_t>(k)] + shift;
          if (tk > off && tk < on) u[static_cast<size_t>(2 * k + side)] = (tk - off) / (on - off);
        }
      }
    }
  }
  return u;
}

/// The height a swinging foot's points keep above the ground at its swing's fraction u (swingPhases):
/// c sin^2(pi u), nothing at toe-off and heel strike, c at mid-swing; 0 where u is not known (-1).
double swingClearance(double c, double u) {
  if (!(u >= 0)) return 0.0;
  const double s = std::sin(std::numbers::pi * u);
  return c * s * s;
}

/// measureContact on the poses pose(k, q) gives (q of the 9 coordinates at sample k), with the
/// recording's stances (stances()) and swing fractions (swingPhases()).
template <class Pose>
void measureContactOf(const System& sys, const std::vector<double>& t, Pose&& pose, const std::vector<std::array<bool, 2>>& contact,
                      const std::vector<Stance>& runs, const std::vector<double>& swing, double speed, double belt_speed,
                      MotionFitReport& rep) {
  const Model& m = sys.human;
  Workspace<double> ws(m);
  VecX<double> qk(kNumCoords);
  rep.max_stance_height = rep.max_penetration = rep.max_slide = 0;
  rep.min_swing_clearance = std::numeric_limits<double>::quiet_NaN();
  const int n = static_cast<int>(t.size());
  // slide: how far each contact point travels forward (with the belt's motion taken out) over the
  // samples of a stance where it is within 1 mm of the ground; a sample of a periodic gait's stance
  // taken a period on (shift) is its pose moved forward by speed * shift. Each point's lowest and
  // highest x while on the ground, range[r * np + j] for stance r, is summed as the samples are
  // posed (one pose a sample): a stance's samples are one or two runs of consecutive samples (two
  // when a periodic gait's stance continues over the cycle's end), each with its shift, walked in
  // the order of their first sample with a cursor a foot.
  size_t np = 0;  // the most contact points a foot has
  for (int side = 0; side < 2; ++side) np = std::max(np, m.body(sys.human_seg.foot(side)).contacts.size());
  struct Run {
    int side, first, last;
    size_t stance;
    double shift;
  };
  std::vector<Run> consecutive;
  for (size_t r = 0; r < runs.size(); ++r) {
    const auto& smp = runs[r].samples;
    for (size_t i = 0; i < smp.size();) {
      size_t j = i;
      while (j + 1 < smp.size() && smp[j + 1].first == smp[j].first + 1 && smp[j + 1].second == smp[i].second) ++j;
      consecutive.push_back({runs[r].side, smp[i].first, smp[j].first, r, smp[i].second});
      i = j + 1;
    }
  }
  std::sort(consecutive.begin(), consecutive.end(), [](const Run& a, const Run& b) { return a.side != b.side ? a.side < b.side : a.first < b.first; });
  std::array<size_t, 2> cursor{0, 0};
  cursor[1] = static_cast<size_t>(std::find_if(consecutive.begin(), consecutive.end(), [](const Run& a) { return a.side == 1; }) - consecutive.begin());
  std::vector<std::pair<double, double>> range(runs.size() * np, {1e300, -1e300});
  for (int k = 0; k < n; ++k) {
    pose(k, qk);
    bodyPoses<double>(m, ws, qk);
    for (int side = 0; side < 2; ++side) {
      const int foot = sys.human_seg.foot(side);
      size_t& c = cursor[static_cast<size_t>(side)];
      while (c < consecutive.size() && consecutive[c].side == side && consecutive[c].last < k) ++c;
      const Run* run = c < consecutive.size() && consecutive[c].side == side && consecutive[c].first <= k ? &consecutive[c] : nullptr;
      double hmin = 1e300;
      const auto& contacts = m.body(foot).contacts;
      for (size_t j = 0; j < contacts.size(); ++j) {
        const Vec2<double> p = pointPosition(ws, foot, contacts[j].p_B);
        hmin = std::min(hmin, p.y() - contacts[j].radius);
        if (run && p.y() - contacts[j].radius <= 1e-3) {
          const double x = p.x() + speed * run->shift + belt_speed * (t[static_cast<size_t>(k)] + run->shift - runs[run->stance].t_start);
          auto& [lo, hi] = range[run->stance * np + j];
          lo = std::min(lo, x), hi = std::max(hi, x);
        }
      }
      rep.max_penetration = std::max(rep.max_penetration, -hmin);
      if (contact[static_cast<size_t>(k)][static_cast<size_t>(side)]) rep.max_stance_height = std::max(rep.max_stance_height, std::abs(hmin));
      // mid-swing: the middle half of a swing, where the minimum toe clearance of walking falls
      const double u = swing[static_cast<size_t>(2 * k + side)];
      if (u >= 0.25 && u <= 0.75 && !(hmin >= rep.min_swing_clearance)) rep.min_swing_clearance = hmin;
    }
  }
  for (const auto& [lo, hi] : range)
    if (hi >= lo) rep.max_slide = std::max(rep.max_slide, hi - lo);
}

/// Bottom of a contact sphere of a foot (world) and its Jacobian with respect to the 9 coordinates of
/// the wearer's planar tree:  d p / d q_i = axis_i z x (p - o_i) for every revolute joint i from the
/// foot to the root, the root's [x, y] the identity and its pitch z x (p - o_root).
void pointJacobian(const Model& m, const Workspace<double>& ws, int body, const Vec2<double>& p, Eigen::Matrix<double, 2, 9>& J) {
  J.setZero();
  for (int b = body; b >= 0; b = m.body(b).parent) {
    const Body& B = m.body(b);
    const Vec2<double> r = p - ws.X_W[static_cast<size_t>(b)].p;
    if (B.joint == JointType::Planar) {
      J(0, B.idx_v) = 1, J(1, B.idx_v + 1) = 1;
      J(0, B.idx_v + 2) = -r.y(), J(1, B.idx_v + 2) = r.x();
    } else if (B.joint == JointType::Revolute) {
      J(0, B.idx_v) = -B.axis * r.y(), J(1, B.idx_v) = B.axis * r.x();
    }
  }
}

constexpr int kC = kNumCoords;  // 9 coordinates

/// The dynamic rows' Jacobian by forward differences: in (o =) 0 q, 1 qd, 2 qdd, coordinate c, step
/// h. The rows are linear in qdd (its differences exact), quadratic in qd and smooth in q: a forward
/// difference's error there, about h/2 of the second derivative (1e-6 of the first, relative), is
/// far below what a Gauss-Newton step needs, and central ones cost twice the evaluations (measured
/// on the default gait: central differences took 12 packs a sample and 36 % more instructions in
/// these rows, for fitted angles within 6e-7 deg of these and the same number of iterations). The
/// rates' come first and each kind fills whole packs of kLanes evaluations, spare lanes (sign 0)
/// at the unperturbed state: the rates' 18 and two spares in 5 packs of 4, q's 9 and three in 3.
constexpr int kLanes = 4;
using P = Pack<kLanes>;
struct Diff {
  int o, c, sign;
};
constexpr double diffStep(int o) { return o == 0 ? 1e-6 : o == 1 ? 1e-5 : 1.0; }
constexpr std::array<Diff, 32> makeDiffs() {
  std::array<Diff, 32> d{};
  size_t i = 0;
  for (int c = 0; c < kC; ++c) d[i++] = {1, c, +1};  // qd: 9
  for (int c = 0; c < kC; ++c) d[i++] = {2, c, +1};  // qdd: 9, and two spare lanes to fill the pack
  d[i++] = {2, 0, 0}, d[i++] = {2, 0, 0};
  for (int c = 0; c < kC; ++c) d[i++] = {0, c, +1};  // q: 9, and three spare lanes
  d[i++] = {0, 0, 0}, d[i++] = {0, 0, 0}, d[i++] = {0, 0, 0};
  return d;
}
constexpr std::array<Diff, 32> kDiffs = makeDiffs();
constexpr int kBand = 2 * kDeg + 1;  // the control points a control point shares a sample with, itself included
// What a dynamic sample's recursion gives the fit: its two rows (centre of pressure, horizontal
// force) and the vertical ground force over body weight, F_y / m g, that the rate rows difference
constexpr int kDynValues = 3;
using Mat9 = Eigen::Matrix<double, kC, kC>;

/// The fit's normal equations H z = g, stored as their structure has them. The unknowns are the
/// control points' 9 coordinates (unknown 9 i + c), then a few others (speed, belt, anchors). A
/// sample's rows touch kTerms consecutive control points (cyclically for a periodic gait), so two
/// control points meet in H only within kDeg of each other: H's control-point part is 9 x 9 blocks
/// H_(i, i + o), o in [-kDeg, kDeg], kBand per control point (both triangles), 7 KB per knot
/// against 9 nctrl doubles per row of a dense H. Each other unknown e couples to the control points
/// its rows touch, a run of reach[e] = {first, count} of them (an anchor: its stance's; the speed
/// and a belt: all): its row E_e holds 9 count numbers. Among themselves they are dense (X). All of
/// it lives in one array, h.
struct Normal {
  int nctrl = 0, ne = 0;
  bool periodic = false;
  std::vector<std::pair<int, int>> reach;  // (ne) the control points each other unknown touches: first, count (cyclic when periodic)
  std::vector<size_t> e_at;                // (ne + 1) where each E_e starts in h
  // kept by the thread between fits (detail::KeptAllocator: the same sizes come again)
  std::vector<double, detail::KeptAllocator<double>> h;  // [blocks (nctrl kBand x 81, column-major 9 x 9) | E_0 | E_1 | ... (9 count each) | X (ne x ne)]
  Eigen::VectorXd g;      // (9 nctrl + ne)
  Normal() = default;
  Normal(int nc, std::vector<std::pair<int, int>> r, bool per)
      : nctrl(nc), ne(static_cast<int>(r.size())), periodic(per), reach(std::move(r)), g(Eigen::VectorXd::Zero(kC * nc + ne)) {
    e_at.push_back(static_cast<size_t>(nctrl * kBand * kC * kC));
    for (const auto& [first, count] : reach) e_at.push_back(e_at.back() + static_cast<size_t>(kC * count));
    h.assign(e_at.back() + static_cast<size_t>(ne * ne), 0.0);
  }
  /// o with b = a + o (mod nctrl for a periodic gait), o in [-kDeg, kDeg]: the slot of block (a, b).
  /// With few control points (periodic, nctrl <= 2 kDeg) two offsets reach the same b: the one
  /// in [0, kDeg] is taken, and the other slot stays zero.
  int offset(int a, int b) const {
    int o = b - a;
    if (periodic) {
      o = ((o % nctrl) + nctrl) % nctrl;
      if (o > kDeg) o -= nctrl;
    }
    return o;
  }
  size_t blockAt(int a, int o) const { return static_cast<size_t>((a * kBand + o + kDeg) * kC * kC); }
  /// Where the blocks (B.idx[b], B.idx[b2]), b2 <= b, of one sample's control points are (one
  /// triangle, at b (b + 1) / 2 + b2): found once for all of the sample's rows (offset's modulo, a
  /// division, had been made for every block of every row).
  using Triangle = std::array<double*, kTerms * (kTerms + 1) / 2>;
  void triangle(const Blend& B, Triangle& out) {
    for (int b = 0; b < kTerms; ++b)
      for (int b2 = 0; b2 <= b; ++b2) out[static_cast<size_t>(b * (b + 1) / 2 + b2)] = h.data() + blockAt(B.idx[b], offset(B.idx[b], B.idx[b2]));
  }
  Eigen::Map<Mat9> block(int a, int b) { return Eigen::Map<Mat9>(h.data() + blockAt(a, offset(a, b))); }
  Eigen::Map<const Mat9> block(int a, int b) const { return Eigen::Map<const Mat9>(h.data() + blockAt(a, offset(a, b))); }
  /// The place of H(extra e, unknown col of a control point) in h; the point must be within e's reach.
  size_t eAt(int e, int col) const {
    const auto& [first, count] = reach[static_cast<size_t>(e)];
    int i = col / kC - first;
    if (periodic) i = ((i % nctrl) + nctrl) % nctrl;
    HEXO_ASSERT(i >= 0 && i < count, "motion fit: a row reaches beyond its extra unknown's control points");
    return e_at[static_cast<size_t>(e)] + static_cast<size_t>(kC * i + col % kC);
  }
  /// The control point of E_e's j-th 9 numbers.
  int reached(int e, int j) const {
    const int p = reach[static_cast<size_t>(e)].first + j;
    return periodic ? p % nctrl : p;
  }
  size_t xAt(int e, int e2) const { return e_at.back() + static_cast<size_t>(e + ne * e2); }
  double& E(int e, int col) { return h[eAt(e, col)]; }
  double& X(int e, int e2) { return h[xAt(e, e2)]; }
  /// The control point b = a + o, or -1 outside a recording's control points.
  int neighbour(int a, int o) const {
    const int b = a + o;
    if (periodic) return ((b % nctrl) + nctrl) % nctrl;
    return b >= 0 && b < nctrl ? b : -1;
  }
  /// Completes H when the rows' blocks were added in one triangle only: a pair of control points
  /// (a, b) may have had its terms put into block (a, b) or into (b, a) (as its transpose), so
  /// both become their sum, H_ab = S_ab + S_ba^T and H_ba = H_ab^T; then adds `full` (both triangles
  /// already, as lin_).
  void finish(const Normal& full) {
    for (int a = 0; a < nctrl; ++a)
      for (int o = -kDeg; o <= kDeg; ++o) {
        const int b = neighbour(a, o);
        if (b < 0 || b <= a || offset(a, b) != o) continue;
        Eigen::Map<Mat9> ab(h.data() + blockAt(a, o)), ba(h.data() + blockAt(b, offset(b, a)));
        const Mat9 t = ab + ba.transpose();
        ab = t, ba = t.transpose();
      }
    for (size_t i = 0; i < h.size(); ++i) h[i] += full.h[i];
  }
  /// H z.
  Eigen::VectorXd multiply(const Eigen::VectorXd& z) const {
    const int nc9 = kC * nctrl;
    Eigen::VectorXd y = Eigen::VectorXd::Zero(nc9 + ne);
    for (int a = 0; a < nctrl; ++a)
      for (int o = -kDeg; o <= kDeg; ++o) {
        const int b = neighbour(a, o);
        if (b < 0 || offset(a, b) != o) continue;
        y.segment<kC>(kC * a).noalias() += Eigen::Map<const Mat9>(h.data() + blockAt(a, o)) * z.segment<kC>(kC * b);
      }
    for (int e = 0; e < ne; ++e)
      for (int j = 0; j < reach[static_cast<size_t>(e)].second; ++j) {
        const int p = reached(e, j);
        const Eigen::Map<const Eigen::Matrix<double, kC, 1>> Ej(h.data() + e_at[static_cast<size_t>(e)] + static_cast<size_t>(kC * j));
        y.segment<kC>(kC * p) += Ej * z[nc9 + e];
        y[nc9 + e] += Ej.dot(z.segment<kC>(kC * p));
      }
    if (ne > 0) y.tail(ne).noalias() += Eigen::Map<const Eigen::MatrixXd>(h.data() + xAt(0, 0), ne, ne) * z.tail(ne);
    return y;
  }
};

/// A diagonal entry of H with the solves' regularisation, H_ii + 1e-9 (|H_ii| + 1) (both routes'
/// solves, NormalSolver and BandedSolver, add it; it fixes the directions no row sees, such as the
/// whole motion's forward shift).
inline double regularised(double d) { return d + 1e-9 * (std::abs(d) + 1.0); }

/// Solves (H + diag(1e-9 (|H_ii| + 1))) dz = g for the fit's Normal by its structure
/// (docs/motion_fit.md, "The banded solve"): the control points 0 .. p-1 (p = nctrl - kDeg) couple
/// only within kDeg of each other, a band, and the last kDeg control points (which the cycle's wrap
/// couples to the first ones) and the extra unknowns form a border B of m = 9 kDeg + ne unknowns:
///   H = [A  C^T; C  D],  A = L L^T block by block (9 x 9 blocks, block bandwidth kDeg),
///   W = C L^-T,  S = D - W W^T = L_S L_S^T (dense, m x m),
/// then L y = g and L^T x = y with L = [L 0; W L_S]. The same arithmetic as a dense Cholesky of H
/// in this order, without the products of the band's zeros (one cycle's H: 275 unknowns, a border
/// of 50; the dense factorisation was a fifth of the fit's time). A recording that is not periodic
/// has no wrap: every control point is in the band (p = nctrl) and the border is the extra unknowns
/// alone (m = ne), when they are few (kMaxPlainBorder; each anchor's row of W fills from its
/// stance on, and a long recording's many anchors are the sparse LDL^T's).
class BandedSolver {
 public:
  static constexpr int kMaxPlainBorder = 64;
  /// Whether N has the structure: periodic, with enough control points for a band between borders;
  /// or not periodic with a band of at least kDeg + 1 control points and few extra unknowns.
  static bool fits(const Normal& N) {
    return N.periodic ? N.nctrl >= 2 * kDeg + 2 : N.nctrl >= kDeg + 1 && N.ne <= kMaxPlainBorder;
  }
  explicit BandedSolver(const Normal& N)
      : nb_(N.periodic ? kDeg : 0), p_(N.nctrl - nb_), m_(kC * nb_ + N.ne), mp_((m_ + kRows - 1) / kRows * kRows),
        L_(static_cast<size_t>(p_ * (kDeg + 1))), W_(mp_, kC * p_), D_(mp_, mp_) {}

  /// dz, or an empty vector when H is not positive definite. With `two_threads`, the border's rows
  /// W_j are offered to the side thread, to be made there while this one factors the band, each as
  /// soon as the band's column j is done; when the side thread has not begun them by then, they
  /// are made here after the band (the same arithmetic in the same order either way: the same bits).
  Eigen::VectorXd solve(const Normal& N, bool two_threads = false) {
    const int p9 = kC * p_;
    border(N);
    columns_.store(0, std::memory_order_relaxed);
    bool definite = false;
    {
      auto rows = [this] { borderRows(); };  // also S = D - W W^T, into D_'s lower triangle (which the LLT reads)
      detail::SideTask side(rows, two_threads);
      try {
        definite = band(N);
      } catch (...) {
        failed_.store(true, std::memory_order_release);  // rows begun on the side thread stop
        throw;
      }
      if (definite) side.finish();
      else failed_.store(true, std::memory_order_release);  // the rows taken back, or waited for as they stop
    }
    failed_.store(false, std::memory_order_relaxed);
    if (!definite) return {};
    llt_s_.compute(D_.topLeftCorner(m_, m_));
    if (llt_s_.info() != Eigen::Success) return {};
    // L y = g
    Eigen::VectorXd x = N.g;
    for (int j = 0; j < p_; ++j) {
      auto yj = x.segment<kC>(kC * j);
      for (int k = std::max(0, j - kDeg); k < j; ++k) yj.noalias() -= L(j, k) * x.segment<kC>(kC * k);
      L(j, j).triangularView<Eigen::Lower>().solveInPlace(yj);
    }
    auto xb = x.segment(p9, m_);
    xb.noalias() -= W_.topRows(m_) * x.head(p9);
    llt_s_.matrixL().solveInPlace(xb);
    // L^T x = y
    llt_s_.matrixU().solveInPlace(xb);
    for (int j = p_ - 1; j >= 0; --j) {
      auto xj = x.segment<kC>(kC * j);
      for (int i = j + 1; i <= std::min(p_ - 1, j + kDeg); ++i) xj.noalias() -= L(i, j).transpose() * x.segment<kC>(kC * i);
      xj.noalias() -= W_.middleCols<kC>(kC * j).topRows(m_).transpose() * xb;
      L(j, j).transpose().triangularView<Eigen::Upper>().solveInPlace(xj);
    }
    return x;
  }

 private:
  /// The border's rows C (the last kDeg control points of a periodic gait, then the extras) into W_
  /// and its own block D into D_, regularised.
  void border(const Normal& N) {
    auto H = [&](int a, int b) { return N.block(a, b); };
    W_.setZero(), D_.setZero();
    for (int q = p_; q < N.nctrl; ++q) {
      const int r = kC * (q - p_);
      for (int j = 0; j < N.nctrl; ++j) {
        const int o = N.offset(q, j);
        if (o < -kDeg || o > kDeg || N.neighbour(q, o) != j) continue;
        if (j < p_) W_.block<kC, kC>(r, kC * j) = H(q, j);
        else if (j == q) D_.block<kC, kC>(r, r) = H(q, q).selfadjointView<Eigen::Lower>();
        else D_.block<kC, kC>(r, kC * (j - p_)) = H(q, j);
      }
    }
    for (int e = 0; e < N.ne; ++e) {
      const int r = kC * nb_ + e;
      for (int jj = 0; jj < N.reach[static_cast<size_t>(e)].second; ++jj) {
        const int q = N.reached(e, jj);
        const Eigen::Map<const Eigen::Matrix<double, 1, kC>> Ej(N.h.data() + N.e_at[static_cast<size_t>(e)] + static_cast<size_t>(kC * jj));
        if (q < p_) W_.block<1, kC>(r, kC * q) = Ej;
        else D_.block<1, kC>(r, kC * (q - p_)) = Ej, D_.block<kC, 1>(kC * (q - p_), r) = Ej.transpose();
      }
      for (int e2 = 0; e2 <= e; ++e2) D_(r, kC * nb_ + e2) = D_(kC * nb_ + e2, r) = N.h[N.xAt(e, e2)];
    }
    for (int i = 0; i < m_; ++i) D_(i, i) = regularised(D_(i, i));
  }
  /// The band: L_jj = chol(A_jj - sum_k L_jk L_jk^T), L_ij = (A_ij - sum_k L_ik L_jk^T) L_jj^-T,
  /// column j after column j (columns_ counts the columns done: W_j needs the band's row j, which
  /// column j completes). False when H is not positive definite. In the AVX2 clone, the 9 x 9
  /// products and the triangular solves as loops over columns (Eigen's triangular solve with a
  /// matrix right-hand side took 2.2 M instructions of a default fit, its general kernel's).
  HEXO_BATCH_CLONES bool band(const Normal& N) {
    // A -= X Y^T for 9 x 9 column-major blocks: column c of A less sum_t X(:, t) Y(c, t)
    auto subProductT = [](double* __restrict A, const double* X, const double* Y) {
      for (int c = 0; c < kC; ++c)
        for (int t = 0; t < kC; ++t)
          for (int r = 0; r < kC; ++r) A[kC * c + r] -= X[kC * t + r] * Y[kC * t + c];
    };
    for (int j = 0; j < p_; ++j) {
      Mat9 Ajj = N.block(j, j).selfadjointView<Eigen::Lower>();
      for (int i = 0; i < kC; ++i) Ajj(i, i) = regularised(Ajj(i, i));
      for (int k = std::max(0, j - kDeg); k < j; ++k) subProductT(Ajj.data(), L(j, k).data(), L(j, k).data());
      const Eigen::LLT<Mat9> llt(Ajj);
      if (llt.info() != Eigen::Success) return false;
      Mat9& Ljj = L(j, j);
      Ljj = llt.matrixL();
      for (int i = j + 1; i <= std::min(p_ - 1, j + kDeg); ++i) {
        Mat9 A = N.block(i, j);
        for (int k = std::max(0, i - kDeg); k < j; ++k) subProductT(A.data(), L(i, k).data(), L(j, k).data());
        // L_ij L_jj^T = A: forward substitution over the columns (L_jj lower triangular)
        for (int c = 0; c < kC; ++c) {
          for (int t = 0; t < c; ++t)
            for (int r = 0; r < kC; ++r) A(r, c) -= A(r, t) * Ljj(c, t);
          for (int r = 0; r < kC; ++r) A(r, c) /= Ljj(c, c);
        }
        L(i, j) = A;
      }
      columns_.store(j + 1, std::memory_order_release);
    }
    return true;
  }
  /// W_j = (C_j - sum_k W_k L_jk^T) L_jj^-T, j in order, and with each W_j the border's Schur
  /// complement S = D - sum_j W_j W_j^T (D_'s lower triangle); each W_j when the band's column j
  /// is done (columns_: at once when the band is done, as on one thread), ending early when the
  /// band was found not positive definite (failed_). Four border rows at a time (kRows, one AVX2 register a column, the rows padded with
  /// zeros to mp_), in the AVX2 clone: Eigen's general products, triangular solve and rank update
  /// on these m x 9 blocks spent 17.4 M instructions of a default fit here, mostly packing and their
  /// SSE2 kernels.
  HEXO_BATCH_CLONES void borderRows() {
    const Eigen::Index mp = mp_;
    for (int j = 0; j < p_; ++j) {
      for (int i = 0; columns_.load(std::memory_order_acquire) <= j; ++i) {
        if (failed_.load(std::memory_order_acquire)) return;
        if (i % 64 == 63) std::this_thread::yield();
      }
      double* Wj = W_.data() + mp * kC * j;  // column c of W_j at Wj + mp c
      const Mat9& Ljj = L(j, j);
      for (Eigen::Index i = 0; i < mp; i += kRows) {
        double acc[kC][kRows];
        for (int c = 0; c < kC; ++c)
          for (int l = 0; l < kRows; ++l) acc[c][l] = Wj[mp * c + i + l];
        // C_j - sum_k W_k L_jk^T
        for (int k = std::max(0, j - kDeg); k < j; ++k) {
          const double* Wk = W_.data() + mp * kC * k + i;
          const Mat9& Ljk = L(j, k);
          for (int t = 0; t < kC; ++t) {
            double x[kRows];
            for (int l = 0; l < kRows; ++l) x[l] = Wk[mp * t + l];
            for (int c = 0; c < kC; ++c)
              for (int l = 0; l < kRows; ++l) acc[c][l] -= Ljk(c, t) * x[l];
          }
        }
        // W_j L_jj^T = that: forward substitution over the columns (L_jj lower triangular)
        for (int c = 0; c < kC; ++c) {
          for (int t = 0; t < c; ++t)
            for (int l = 0; l < kRows; ++l) acc[c][l] -= Ljj(c, t) * acc[t][l];
          for (int l = 0; l < kRows; ++l) acc[c][l] /= Ljj(c, c);
        }
        for (int c = 0; c < kC; ++c)
          for (int l = 0; l < kRows; ++l) Wj[mp * c + i + l] = acc[c][l];
      }
      // S -= W_j W_j^T, the lower triangle (by blocks of kRows x kRows on and below the diagonal)
      for (Eigen::Index cb = 0; cb < mp; cb += kRows)
        for (Eigen::Index rb = cb; rb < mp; rb += kRows) {
          double* Db = D_.data() + mp * cb + rb;
          double acc[kRows][kRows];  // [column][row]
          for (int cc = 0; cc < kRows; ++cc)
            for (int l = 0; l < kRows; ++l) acc[cc][l] = Db[mp * cc + l];
          for (int t = 0; t < kC; ++t) {
            const double* x = Wj + mp * t + rb;
            const double* y = Wj + mp * t + cb;
            for (int cc = 0; cc < kRows; ++cc)
              for (int l = 0; l < kRows; ++l) acc[cc][l] -= y[cc] * x[l];
          }
          for (int cc = 0; cc < kRows; ++cc)
            for (int l = 0; l < kRows; ++l) Db[mp * cc + l] = acc[cc][l];
        }
    }
  }

  /// L_ij of the band, i - j in [0, kDeg]
  Mat9& L(int i, int j) { return L_[static_cast<size_t>(j * (kDeg + 1) + (i - j))]; }
  int nb_;  // the border's control points: the last kDeg of a periodic gait, none otherwise
  static constexpr int kRows = 4;  // the border rows borderRows takes at a time
  int p_, m_;
  int mp_;  // m_ padded with zero rows to a multiple of kRows (W_'s rows, D_'s rows and columns)
  std::vector<Mat9, detail::KeptAllocator<Mat9>> L_;
  Eigen::MatrixXd W_, D_;
  Eigen::LLT<Eigen::MatrixXd> llt_s_;
  std::atomic<int> columns_{0};     // the band's columns done (solve, for the side thread's borderRows)
  std::atomic<bool> failed_{false};  // the band is not positive definite: borderRows stops
};

/// Solves (H + diag(1e-9 (|H_ii| + 1))) dz = g for the fit's Normal: by its band and border
/// (BandedSolver) where it fits (a periodic gait; a recording with at most 64 extra unknowns); another's as the lower triangle of H in a sparse matrix whose pattern (every slot of Normal, whatever its value) is analysed once, then
/// factorised (LDL^T, approximate minimum degree ordering) at every iteration. Up to kDenseMax
/// unknowns (one gait cycle: 270 for the control points and a few others) it is a dense matrix
/// instead (blocked Cholesky, LL^T), where the sparse factorisation's indirection costs more than
/// the dense one's extra arithmetic (measured on the default cycle: 11.2 M instructions a
/// factorisation sparse, with AMD or the natural ordering alike, 7.6 M dense).
class NormalSolver {
 public:
  explicit NormalSolver(const Normal& N, bool banded = true) {
    if (banded && BandedSolver::fits(N)) {  // by its band and border, no sparse pattern needed
      banded_.emplace(N);
      return;
    }
    const int nc9 = kC * N.nctrl, n = nc9 + N.ne;
    std::vector<Eigen::Triplet<double, int>> trip;
    std::vector<size_t> from;  // the entry's place in Normal::h, in the triplets' order
    auto put = [&](int r, int c, size_t at) { trip.emplace_back(r, c, static_cast<double>(trip.size())), from.push_back(at); };
    for (int a = 0; a < N.nctrl; ++a)
      for (int o = -kDeg; o <= kDeg; ++o) {
        const int b = N.neighbour(a, o);
        if (b < 0 || N.offset(a, b) != o) continue;
        for (int j = 0; j < kC; ++j)
          for (int i = 0; i < kC; ++i)
            if (kC * a + i >= kC * b + j) put(kC * a + i, kC * b + j, N.blockAt(a, o) + static_cast<size_t>(i + kC * j));
      }
    for (int e = 0; e < N.ne; ++e) {
      for (int j = 0; j < N.reach[static_cast<size_t>(e)].second; ++j)
        for (int c = 0; c < kC; ++c) put(nc9 + e, kC * N.reached(e, j) + c, N.eAt(e, kC * N.reached(e, j) + c));
      for (int e2 = 0; e2 <= e; ++e2) put(nc9 + e, nc9 + e2, N.xAt(e, e2));
    }
    A_.resize(n, n);
    A_.setFromTriplets(trip.begin(), trip.end());  // every (row, col) once: the values are the triplets' numbers
    from_.resize(static_cast<size_t>(A_.nonZeros()));
    for (Eigen::Index p = 0; p < A_.nonZeros(); ++p) from_[static_cast<size_t>(p)] = from[static_cast<size_t>(A_.valuePtr()[p])];
    for (int k = 0; k < n; ++k) {
      const int* first = A_.innerIndexPtr() + A_.outerIndexPtr()[k];
      const int* last = A_.innerIndexPtr() + A_.outerIndexPtr()[k + 1];
      diag_.push_back(static_cast<size_t>(std::lower_bound(first, last, k) - A_.innerIndexPtr()));
    }
    if (n <= kDenseMax) {
      D_.setZero(n, n);
    } else {
      ldlt_.analyzePattern(A_);
    }
  }
  /// dz, or an empty vector when the factorisation fails.
  Eigen::VectorXd solve(const Normal& N, bool two_threads = false) {
    if (banded_) return banded_->solve(N, two_threads);
    double* v = A_.valuePtr();
    for (size_t p = 0; p < from_.size(); ++p) v[p] = N.h[from_[p]];
    for (const size_t p : diag_) v[p] = regularised(v[p]);
    if (D_.size() > 0) {
      for (int c = 0; c < A_.outerSize(); ++c)
        for (Eigen::SparseMatrix<double, Eigen::ColMajor, int>::InnerIterator it(A_, c); it; ++it) D_(it.row(), it.col()) = it.value();
      llt_.compute(D_);  // reads the lower triangle
      if (llt_.info() != Eigen::Success) return {};
      return llt_.solve(N.g);
    }
    ldlt_.factorize(A_);
    if (ldlt_.info() != Eigen::Success) return {};
    return ldlt_.solve(N.g);
  }
  static constexpr int kDenseMax = 400;

 private:
  Eigen::SparseMatrix<double, Eigen::ColMajor, int> A_;
  std::vector<size_t> from_, diag_;
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double, Eigen::ColMajor, int>, Eigen::Lower, Eigen::AMDOrdering<int>> ldlt_;
  std::optional<BandedSolver> banded_;  // a periodic gait's route (the others' are the dense and the sparse)
  Eigen::MatrixXd D_;               // the dense route's H (lower triangle)
  Eigen::LLT<Eigen::MatrixXd> llt_;
};

/// The first multiple of `stride` at or after k (the first row sample of a range).
constexpr int firstOnStride(int k, int stride) { return (k + stride - 1) / stride * stride; }

/// What one thread of the fit's assembly writes while it makes rows: its workspaces and the caches of
/// the basis and the recording. The Fit itself is read-only while its two halves of the samples run
/// (Fit::rows), each with its own Scratch.
struct Scratch {
  explicit Scratch(const Model& m) : ws(m), wd(m), wp(m), qP(kC), qdP(kC), qddP(kC) {}
  Workspace<double> ws;                  // the contact rows' poses
  Workspace<double> wd;                  // the dynamic rows' recursion
  Workspace<P> wp;                       // the same on packs (their Jacobian's differences)
  VecX<P> qP, qdP, qddP;                 // its state
  VecX<double> pose = VecX<double>::Zero(kC);  // Fit::pose's buffer
  Blend blend[2]{};                      // Fit::blendAt's last two, of samples blend_k
  int blend_k[2] = {-1, -1}, blend_next = 0;
  std::array<std::array<double, kC>, 3> rec{};  // Fit::recordedAt's last, of sample rec_k
  int rec_k = -1;
  int k = 0;                             // dynamicRows: the sample
};

class Fit {
 public:
  Fit(const System& sys, const MotionFitInput& in, const MotionFitOptions& opt)
      : sys_(sys), in_(in), opt_(opt), n_(static_cast<int>(in.t.size())), periodic_(in.period > 0), scratch_{Scratch(sys.human), Scratch(sys.human)} {
    support_ = supportStates(in.t, in.contact, in.period);
    if (in.q.rows() == 0 && in.recorded && n_ <= kRecordedTableMax) {
      rec_table_.resize(static_cast<size_t>(n_));
      for (int k = 0; k < n_; ++k) {
        auto& r = rec_table_[static_cast<size_t>(k)];
        in.recorded(k, r[0].data(), r[1].data(), r[2].data());
      }
    }
    weight_ = sys.human.totalMass() * std::abs(sys.human.gravity().y());
    const double dt = (in.t.back() - in.t.front()) / (n_ - 1);
    // the contact rows every 5 ms at the default spacing, so that the fit is the same problem
    // whatever the output sampling (with contact rows every 1.25 ms
    // a 1000-sample gait's weighed four times a 250-sample one's and moved its hip moments' r against
    // OpenSim's by 0.03; docs/motion_fit.md, "The contact rows' scale"), and a densely sampled gait
    // (--samples 1e6) costs no more than a 200 Hz one
    contact_stride_ = std::max(1, static_cast<int>(std::floor(opt.knot_spacing / 8 / dt)));
    // the dynamic rows every 10 ms (a quarter of a knot interval; every sample of a coarser gait):
    // each costs a recursion and its 27 differences, and against rows every 5 ms the default gait's
    // moments moved by at most 0.001 in r while the fit took a fifth fewer instructions
    // (docs/motion_fit.md, "The dynamic rows' spacing")
    dyn_stride_ = std::max(1, static_cast<int>(std::floor(opt.knot_spacing / 4 / dt)));
    wn_dyn_ = 1.0 / std::sqrt(static_cast<double>((n_ + dyn_stride_ - 1) / dyn_stride_));
    t0_ = in.t.front();
    const double span = periodic_ ? in.period : in.t.back() - in.t.front();
    // a periodic gait gets an even number of knot intervals, so that the basis is the same half a
    // cycle later (a symmetric gait's left leg is its right one half a cycle on)
    segments_ = periodic_ ? std::max(kTerms + 1, 2 * static_cast<int>(std::lround(span / opt.knot_spacing / 2)))
                          : std::max(1, static_cast<int>(std::lround(span / opt.knot_spacing)));
    h_ = span / segments_;
    nctrl_ = periodic_ ? segments_ : segments_ + kDeg;
    // the basis at the contact rows' samples, where every iteration makes rows (several times over:
    // each stance, the swing feet, the dynamic rows, the line search's costs), once
    blend_table_.reserve(static_cast<size_t>(n_ / contact_stride_ + 1));
    for (int k = 0; k < n_; k += contact_stride_) blend_table_.push_back(blend(t0_, h_, segments_, periodic_, in.t[static_cast<size_t>(k)]));
    if (n_ < nctrl_ / 2)
      throw InputError("motion fit: " + std::to_string(n_) + " samples for " + std::to_string(nctrl_) +
                       " knots; the recording is too coarse for a knot spacing of " + fmt(opt.knot_spacing) +
                       " s (at least " + std::to_string(nctrl_ / 2) + " samples; gaitKinematics fits a coarser one on its splines between the samples, "
                       "GaitOptions::fit_grid_per_knot)");
    int next = nctrl_ * kC;
    if (periodic_ && !in.base_recorded) speed_ = next++;
    if (in.base_recorded) belt_ = next++;
    runs_ = stances(in.t, in.contact, in.period);
    in_stance_.assign(static_cast<size_t>(2 * n_), 0);
    for (const Stance& st : runs_)
      for (const auto& [k, shift] : st.samples) in_stance_[static_cast<size_t>(2 * k + st.side)] = 1;
    // the two halves of the samples (rows()): cut at the first dynamic sample from the middle on that
    // starts a knot interval, so that no row of the vertical force's rate spans the cut
    split_ = n_;
    for (int k = firstOnStride(n_ / 2, dyn_stride_); k < n_; k += dyn_stride_) {
      if (k < dyn_stride_) continue;
      const int here = blendAt(k, scratch_[0]).idx[0], before = blendAt(k - dyn_stride_, scratch_[0]).idx[0];
      if (here != before) {
        split_ = k;
        break;
      }
    }
    // each stance's time fraction; a stance cut by the recording's start or end takes the mean
    // length of the complete ones (it began before the first sample, or ends after the last)
    phase_.assign(static_cast<size_t>(2 * n_), -1.0);
    auto endOf = [&](const Stance& st) { return in.t[static_cast<size_t>(st.samples.back().first)] + st.samples.back().second; };
    auto cutAtStart = [&](const Stance& st) { return !periodic_ && st.samples.front().first == 0; };
    auto cutAtEnd = [&](const Stance& st) { return !periodic_ && st.samples.back().first == n_ - 1; };
    double full = 0;
    int nfull = 0;
    for (const Stance& st : runs_)
      if (!cutAtStart(st) && !cutAtEnd(st)) full += endOf(st) - st.t_start, ++nfull;
    for (const Stance& st : runs_) {
      double t0 = st.t_start, t1 = endOf(st);
      if (nfull > 0 && cutAtStart(st) && !cutAtEnd(st)) t0 = std::min(t0, t1 - full / nfull);
      if (nfull > 0 && cutAtEnd(st) && !cutAtStart(st)) t1 = std::max(t1, t0 + full / nfull);
      for (const auto& [k, shift] : st.samples)
        phase_[static_cast<size_t>(2 * k + st.side)] = t1 > t0 ? (in.t[static_cast<size_t>(k)] + shift - t0) / (t1 - t0) : 0.0;
    }
    swing_phase_ = swingPhases(in.t, in.contact, in.period, runs_);
    for (int side = 0; side < 2; ++side) {
      // the coordinates a point of this foot moves with: the base's three and its leg's three,
      // {0, 1, 2, a, a + 1, a + 2} (a = kHipR or kHipL), the only nonzero columns of its Jacobian
      std::vector<int> chain;
      for (int b = sys.human_seg.foot(side); b >= 0; b = sys.human.body(b).parent) {
        const Body& B = sys.human.body(b);
        if (B.joint == JointType::Planar) chain.insert(chain.end(), {B.idx_v, B.idx_v + 1, B.idx_v + 2});
        else if (B.joint == JointType::Revolute) chain.push_back(B.idx_v);
      }
      std::sort(chain.begin(), chain.end());
      const int a = side ? kHipL : kHipR;
      HEXO_ASSERT(chain == std::vector<int>({kBaseX, kBaseY, kPitch, a, a + 1, a + 2}), "motion fit: a foot's chain is not the base and its leg");
      leg_[static_cast<size_t>(side)] = a;
      const auto& pts = sys.human.body(sys.human_seg.foot(side)).contacts;
      if (pts.empty()) throw InputError("motion fit: the wearer's " + std::string(side ? "left" : "right") + " foot has no contact point");
      heel_[static_cast<size_t>(side)] = Vec2<double>(1e300, 0), toe_[static_cast<size_t>(side)] = Vec2<double>(-1e300, 0);
      for (const ContactPoint& c : pts) {
        const Vec2<double> bottom = c.p_B - Vec2<double>(0, c.radius);
        if (bottom.x() < heel_[static_cast<size_t>(side)].x()) heel_[static_cast<size_t>(side)] = bottom;
        if (bottom.x() > toe_[static_cast<size_t>(side)].x()) toe_[static_cast<size_t>(side)] = bottom;
      }
    }
    for (Stance& s : runs_) {
      s.anchor = next;
      next += static_cast<int>(sys.human.body(sys.human_seg.foot(s.side)).contacts.size());
    }
    nz_ = next;
    for (int k = 0; k < n_; ++k)
      if (!in.contact[static_cast<size_t>(k)][0] && !in.contact[static_cast<size_t>(k)][1])
        throw InputError("motion fit: no foot is loaded at t = " + fmtTime(in.t[static_cast<size_t>(k)]) + " s (walking has one on the ground)");
    // the control points each other unknown's rows touch (Normal::reach): the speed and a belt all
    // of them; an anchor its stance's samples' (all of them for a periodic gait, whose stances may
    // run over the cycle's end)
    if (speed_ >= 0) reach_.push_back({0, nctrl_});
    if (belt_ >= 0) reach_.push_back({0, nctrl_});
    for (const Stance& st : runs_) {
      int first = 0, last = nctrl_ - 1;
      if (!periodic_) {
        first = blendAt(st.samples.front().first, scratch_[0]).idx[0];
        last = blendAt(st.samples.back().first, scratch_[0]).idx[kTerms - 1];
      }
      const auto nc = sys.human.body(sys.human_seg.foot(st.side)).contacts.size();
      for (size_t j = 0; j < nc; ++j) reach_.push_back({first, last - first + 1});
    }
    HEXO_ASSERT(static_cast<int>(reach_.size()) == nz_ - kC * nctrl_, "motion fit: extra unknowns");
    buildLinear();
  }

  MotionFitResult run() {
    // a plain recording's fit runs in a continuation: the contact rows' scale tightens from 3 mm to
    // opt.tol, so that the first steps follow the priors' smooth landscape rather than the stiff
    // contact rows alone. The stages are geometric, at most a factor 3 apart, the last one at opt.tol
    // (3 and 1 mm by default; for 0.1 mm 3, 1.28, 0.55, 0.23 and 0.1, not 3, 1, 0.33, 0.11 and 0.1).
    // An intermediate stage only needs to bring the next one near its minimum: it ends when a full
    // step gains less than 1 % of the cost; the last one at opt.gain_tol. A periodic gait's fit starts
    // at opt.tol: measured, the continuation cost it iterations at every scale (the default gait at
    // 1 mm: 10 instead of 7, at 0.1 mm 20 instead of 9, the same minimum), where it saves a plain
    // recording's (the default cycle repeated 2-16 times: 12-19 instead of 14-31; docs/motion_fit.md,
    // "Convergence").
    tol_ = periodic_ ? opt_.tol : std::max(opt_.tol, 0.003);
    const double stages = std::ceil(std::log(tol_ / opt_.tol) / std::log(3.0) - 1e-9);
    const double stage_factor = stages > 0 ? std::pow(tol_ / opt_.tol, 1.0 / stages) : 1.0;
    // the second half of the samples' rows offered to the side thread (MotionFitOptions::threads); only
    // for a recording the fit holds as tables, or whose `recorded` (evaluated where it is used,
    // beyond kRecordedTableMax samples) may be called from two threads
    two_threads_ = opt_.threads > 1 && (in_.q.rows() > 0 || !rec_table_.empty() || in_.recorded_concurrent);
    Eigen::VectorXd z = initial();
    // the heel-toe weights w_j come from the recorded angles and stay: when the heel lifts is the
    // recording's to say (reweighting them with the fit drifts every stance toward a flat foot)
    freezeWeights(z);
    double f = cost(z);
    MotionFitResult res;
    int it = 0;
    bool converged = false;
    Normal& N = N_;
    NormalSolver solver(lin_, opt_.banded_solve);
    for (; it < opt_.max_iterations; ++it) {
      linearPart(z, N);
      rows(z, &N);
      N.finish(lin_);
      Eigen::VectorXd dz = solver.solve(N, two_threads_);
      if (dz.size() == 0) break;  // not positive definite: not converged
      dz = -dz;
      double step = 1, fn = f;
      Eigen::VectorXd zn = z;
      for (int ls = 0; ls < 20; ++ls, step *= 0.5) {
        zn = z + step * dz;
        fn = cost(zn);
        if (fn < f) break;
      }
      const double rel = fn < f ? (f - fn) / std::max(f, 1e-300) : 0.0;
      // a stage has settled when a full Gauss-Newton step gains less than its threshold (or no step
      // gains at all); a step the line search had to cut short says nothing about that: the next
      // iteration's linearisation often gains again (taking it for convergence left the default
      // fit 0.2 % of its cost above the minimum, docs/motion_fit.md)
      const bool settled = step == 1 || !(fn < f);
      if (fn < f) z = zn, f = fn;
      if (settled && rel < (tol_ > opt_.tol ? 1e-2 : opt_.gain_tol)) {
        if (tol_ > opt_.tol) {  // the next stage of the continuation
          tol_ = tol_ / stage_factor < opt_.tol * (1 + 1e-9) ? opt_.tol : tol_ / stage_factor;
          f = cost(z);
          continue;
        }
        converged = true;
        ++it;
        break;
      }
    }
    res.report.iterations = it;
    res.report.points = n_;
    res.report.threads = two_threads_ ? 2 : 1;
    res.report.converged = converged;
    res.report.cost = f;
    finish(z, res);
    return res;
  }

 private:
  int ctrl(int i, int c) const { return i * kC + c; }
  bool freeBase(int c) const { return c < kPitch && !in_.base_recorded; }

  /// The basis functions at sample k: tabulated at the contact rows' samples, elsewhere computed
  /// where they are used (the last two kept: the contact rows' sums of a sample are spread after
  /// the next sample's pose is made).
  const Blend& blendAt(int k, Scratch& S) const {
    if (k % contact_stride_ == 0 && !blend_table_.empty()) return blend_table_[static_cast<size_t>(k / contact_stride_)];
    for (int i = 0; i < 2; ++i)
      if (S.blend_k[i] == k) return S.blend[i];
    const int i = S.blend_next;
    S.blend_next = 1 - i;
    S.blend[i] = blend(t0_, h_, segments_, periodic_, in_.t[static_cast<size_t>(k)]), S.blend_k[i] = k;
    return S.blend[i];
  }
  /// The recorded coordinates of sample k: q, qd, qdd (9 each) from the input's tables or its
  /// `recorded` (the last sample's kept: a pose asks for its 9 coordinates in turn).
  const std::array<std::array<double, kC>, 3>& recordedAt(int k, Scratch& S) const {
    if (!rec_table_.empty()) return rec_table_[static_cast<size_t>(k)];
    if (k == S.rec_k) return S.rec;
    if (in_.q.rows() > 0) {
      for (int c = 0; c < kC; ++c) S.rec[0][c] = in_.q(k, c), S.rec[1][c] = in_.qd(k, c), S.rec[2][c] = in_.qdd(k, c);
    } else {
      in_.recorded(k, S.rec[0].data(), S.rec[1].data(), S.rec[2].data());
    }
    S.rec_k = k;
    return S.rec;
  }

  /// The coordinate c at sample k (time shift s), with its derivatives.
  void coord(Scratch& S, const Eigen::VectorXd& z, int k, int c, double shift, double& y, double& yd, double& ydd) const {
    const Blend& B = blendAt(k, S);
    double d = 0, dd = 0, ddd = 0;
    for (int r = 0; r < kTerms; ++r) {
      const double cz = z[ctrl(B.idx[r], c)];
      d += B.b[r] * cz, dd += B.d1[r] * cz, ddd += B.d2[r] * cz;
    }
    if (freeBase(c)) {
      y = d, yd = dd, ydd = ddd;
      if (c == kBaseX && speed_ >= 0) y += z[speed_] * (in_.t[static_cast<size_t>(k)] + shift - t0_), yd += z[speed_];
    } else {
      const auto& rec = recordedAt(k, S);
      y = rec[0][c] + d, yd = rec[1][c] + dd, ydd = rec[2][c] + ddd;
    }
  }

  const VecX<double>& pose(Scratch& S, const Eigen::VectorXd& z, int k, double shift) const {
    double yd, ydd;
    for (int c = 0; c < kC; ++c) coord(S, z, k, c, shift, S.pose[c], yd, ydd);
    return S.pose;
  }

  /// The linear rows (priors and smoothness): constant normal matrix and right-hand side, built once.
  ///   angle c:        delta_c(t_k) / sigma, delta_c''(t_k) / sigma''       (each over sqrt(n))
  ///   recorded base:  the same with the base's scales
  ///   free base:      base''(t_k) / sigma_base_acc (its value is the contact rows' to fix)
  void buildLinear() {
    lin_ = Normal(nctrl_, reach_, periodic_);
    // the priors' rows, per sample k and coordinate c:
    //   value         wn b_r(t_k) z_(r,c) / sigma_c       (not for a free base path)
    //   acceleration  wn b_r''(t_k) z_(r,c) / sigma''_c
    // with wn = 1 / sqrt(n). A row holds one coordinate, so it adds to the diagonals of the 9 x 9
    // blocks only: wn^2 (b_r b_s / sigma_c^2 + b_r'' b_s'' / sigma''_c^2) to block (r, s). Every sample
    // of a knot interval touches the same kTerms control points, so the basis products are summed
    // over the interval and spread once (spreading each row's 36 products into the blocks took 8 %
    // of a 1000-sample fit's time, and grew with the samples)
    double wv[kC], wa[kC];
    for (int c = 0; c < kC; ++c) {
      const bool base = c < kPitch;
      const double s0 = base ? opt_.sigma_base : opt_.sigma_angle, s2 = base ? opt_.sigma_base_acc : opt_.sigma_angle_acc;
      wv[c] = freeBase(c) ? 0.0 : 1.0 / (s0 * s0);
      wa[c] = 1.0 / (s2 * s2);
    }
    const double wn2 = 1.0 / static_cast<double>(n_);
    Eigen::Matrix<double, kTerms, kTerms> Pb, Pd;  // the interval's sums of b b^T and b'' b''^T
    int points[kTerms];
    bool open = false;
    auto spread = [&]() {
      for (int r = 0; r < kTerms; ++r)
        for (int r2 = 0; r2 < kTerms; ++r2) {
          auto blk = lin_.block(points[r], points[r2]);
          for (int c = 0; c < kC; ++c) blk(c, c) += wn2 * (wv[c] * Pb(r, r2) + wa[c] * Pd(r, r2));
        }
    };
    for (int k = 0; k < n_; ++k) {
      const Blend& B = blendAt(k, scratch_[0]);
      if (!open || !std::equal(points, points + kTerms, B.idx)) {
        if (open) spread();
        std::copy(B.idx, B.idx + kTerms, points);
        Pb.setZero(), Pd.setZero();
        open = true;
      }
      const Eigen::Map<const Eigen::Matrix<double, kTerms, 1>> b(B.b), d2(B.d2);
      Pb.noalias() += b * b.transpose();
      Pd.noalias() += d2 * d2.transpose();
    }
    if (open) spread();
  }
  /// N's start at z: H empty (the other rows' blocks come in one triangle; Normal::finish adds the
  /// linear rows' constant H, lin_'s, after them) and g the linear rows' gradient.
  void linearPart(const Eigen::VectorXd& z, Normal& N) {
    if (N.h.size() != lin_.h.size()) N = lin_;
    std::fill(N.h.begin(), N.h.end(), 0.0);
    N.g = linTimes(z);
  }

  /// Contact rows at z of the samples k_begin <= k < k_end; with N, their Gauss-Newton normal
  /// equations are added; returns their cost. In the AVX2 clone as `differences` is (with
  /// addDynamicRow's, 5.8 % of the fit's instructions; docs/performance.md, "A periodic gait's fit
  /// without the continuation"); its fused products move the rows by round-off.
  HEXO_BATCH_CLONES double contactPart(Scratch& S, const Eigen::VectorXd& z, Normal* N, int k_begin, int k_end) const {
    const Model& m = sys_.human;
    double cost = 0;
    Eigen::Matrix<double, 2, 9> J = Eigen::Matrix<double, 2, 9>::Zero();  // set where normal equations are made
    // The rows of one sample share its 9 coordinates' basis functions: their Gauss-Newton terms are
    // summed in a small local block over [the coordinates, the few other unknowns they touch]
    // and spread through the basis once (H_{(i,c),(i',c')} += b_i b_i' M_{c,c'}), not row by row.
    // A foot's rows move only the base and that foot's leg, 6 of the 9 coordinates (leg_): the
    // block is kept over those, [M6 Mx^T; Mx Mxx] (Mx and Mxx the extras', at most kMaxExtra of
    // them), gradient [g6; gx], and spread into the 9 x 9 blocks as its four 3 x 3 parts (the base's
    // rows and columns 0-2, the leg's a-a+2): 36 of the 81 numbers (measured on the default cycle:
    // the spreading took 370 M instructions a fit over all 9, 186 M over the 6).
    constexpr int kMaxExtra = 8;
    using Mat6 = Eigen::Matrix<double, 6, 6>;
    Mat6 M6;
    Eigen::Matrix<double, kMaxExtra, 6> Mx;
    Eigen::Matrix<double, kMaxExtra, kMaxExtra> Mxx;
    Eigen::Matrix<double, 6, 1> g6;
    double gx[kMaxExtra], jx[kMaxExtra];
    int ext[kMaxExtra], ne = 0, kl = -1, sl = 0;
    Normal::Triangle T{};  // the flushed sample's blocks in N
    auto flush = [&]() {
      if (!N || kl < 0) return;
      const Blend B = blendAt(kl, S);
      const int a = leg_[static_cast<size_t>(sl)];
      N->triangle(B, T);
      for (int i = 0; i < kTerms; ++i) {
        auto gi = N->g.segment<kC>(ctrl(B.idx[i], 0));
        gi.template head<3>() += B.b[i] * g6.template head<3>();
        gi.template segment<3>(a) += B.b[i] * g6.template tail<3>();
        for (int i2 = 0; i2 <= i; ++i2) {  // one triangle (Normal::finish)
          Eigen::Map<Mat9> H(T[static_cast<size_t>(i * (i + 1) / 2 + i2)]);
          const double bb = B.b[i] * B.b[i2];
          H.template block<3, 3>(0, 0) += bb * M6.template block<3, 3>(0, 0);
          H.template block<3, 3>(a, 0) += bb * M6.template block<3, 3>(3, 0);
          H.template block<3, 3>(0, a) += bb * M6.template block<3, 3>(0, 3);
          H.template block<3, 3>(a, a) += bb * M6.template block<3, 3>(3, 3);
        }
      }
      for (int e = 0; e < ne; ++e) {
        const int le = ext[e] - kC * nctrl_;  // the extras come after every control point
        N->g[ext[e]] += gx[e];
        for (int i = 0; i < kTerms; ++i) {
          double* Ei = &N->E(le, ctrl(B.idx[i], 0));  // the point's 9 numbers are contiguous
          for (int c = 0; c < 3; ++c) Ei[c] += B.b[i] * Mx(e, c), Ei[a + c] += B.b[i] * Mx(e, 3 + c);
        }
        for (int e2 = 0; e2 < ne; ++e2) N->X(le, ext[e2] - kC * nctrl_) += Mxx(e, e2);
      }
      kl = -1;
    };
    auto begin = [&](int k, int side) {
      flush();
      kl = k, sl = side, ne = 0;
      M6.setZero(), g6.setZero();
    };
    // one row of foot `side`: residual w r / tol, d/dq = w Jq / tol, plus other unknowns
    auto row = [&](int k, int side, const Eigen::Matrix<double, 1, 9>& Jq, double r, double w,
                   std::initializer_list<std::pair<int, double>> extra) {
      const double rr = w * r / tol_;
      cost += rr * rr;
      if (!N) return;
      if (k != kl || side != sl) begin(k, side);
      const int a = leg_[static_cast<size_t>(side)];
      [[maybe_unused]] const int other = a == kHipR ? kHipL : kHipR;
      HEXO_ASSERT(Jq[other] == 0 && Jq[other + 1] == 0 && Jq[other + 2] == 0, "motion fit: a foot's row moves the other leg");
      const double sw = w / tol_;
      Eigen::Matrix<double, 6, 1> jq;
      jq << sw * Jq[0], sw * Jq[1], sw * Jq[2], sw * Jq[a], sw * Jq[a + 1], sw * Jq[a + 2];
      M6.noalias() += jq * jq.transpose();
      g6 += rr * jq;
      for (int e = 0; e < ne; ++e) jx[e] = 0;
      for (const auto& [i, d] : extra) {
        if (d == 0) continue;
        int e = 0;
        while (e < ne && ext[e] != i) ++e;
        if (e == ne) {  // an extra new to this sample: its rows and columns start at zero
          HEXO_ASSERT(ne < kMaxExtra, "motion fit: too many extra unknowns in one sample's rows");
          ext[ne] = i, jx[ne] = 0, gx[ne] = 0, Mx.row(ne).setZero();
          Mxx.row(ne).setZero(), Mxx.col(ne).setZero();
          ++ne;
        }
        jx[e] += sw * d;
      }
      for (int e = 0; e < ne; ++e) {
        if (jx[e] == 0) continue;
        Mx.row(e) += jx[e] * jq.transpose();
        gx[e] += jx[e] * rr;
        for (int e2 = 0; e2 < ne; ++e2) Mxx(e, e2) += jx[e] * jx[e2];
      }
    };
    // the speed term of a periodic free base: d x / d speed = t_k + s - t0
    auto speedExtra = [&](int k, double shift, double Jx) -> std::pair<int, double> {
      if (speed_ < 0) return {0, 0.0};
      return {speed_, Jx * (in_.t[static_cast<size_t>(k)] + shift - t0_)};
    };
    // swing feet clear the ground: every point of a swinging foot above it, and at least c sin^2(pi u)
    // above it to the clearance rows' scale, u the fraction of its swing (MotionFitOptions::swing_clearance,
    // sigma_clearance; docs/motion_fit.md, "Swing clearance"). S.ws holds sample k's poses, the
    // base moved forward by any whole periods (which move no height and no height's derivative).
    auto swingRows = [&](int k, int side) {
      const int foot = sys_.human_seg.foot(side);
      for (const ContactPoint& c : m.body(foot).contacts) {
        const Vec2<double> p = pointPosition(S.ws, foot, c.p_B);
        const double hj = p.y() - c.radius;
        const double target = swingClearance(opt_.swing_clearance, swing_phase_[static_cast<size_t>(2 * k + side)]);
        if (hj >= target) continue;
        if (N) pointJacobian(m, S.ws, foot, p, J);  // a cost alone needs no derivatives
        // the ground, a constraint as in stance: no point below it
        if (hj < 0) row(k, side, J.row(1), hj, 1.0, {speedExtra(k, 0.0, 0.0)});
        // the clearance, a target walking varies about: (h_j - c sin^2(pi u)) / sigma_clearance
        if (target > 0) row(k, side, J.row(1), hj - target, tol_ / opt_.sigma_clearance, {speedExtra(k, 0.0, 0.0)});
      }
    };
    size_t wi = 0;
    for (const Stance& s : runs_) {
      const int foot = sys_.human_seg.foot(s.side);
      const auto& contacts = m.body(foot).contacts;
      for (const auto& [k, shift] : s.samples) {
        if (k % contact_stride_ != 0 || k < k_begin || k >= k_end) {
          wi += contacts.size();
          continue;
        }
        bodyPoses<double>(m, S.ws, pose(S, z, k, shift));
        for (size_t j = 0; j < contacts.size(); ++j) {
          const Vec2<double> p = pointPosition(S.ws, foot, contacts[j].p_B);
          const double hj = p.y() - contacts[j].radius;
          const double w = weights_[wi++];
          if (N) pointJacobian(m, S.ws, foot, p, J);  // a cost alone needs no derivatives
          const double tk = in_.t[static_cast<size_t>(k)] + shift;
          const int a = s.anchor + static_cast<int>(j);
          // height of a loaded point: on the ground
          row(k, s.side, J.row(1), hj, w, {speedExtra(k, shift, 0.0)});
          // no slip: x_j + b (t - t_A) - A_j = 0 (b: a treadmill belt's speed)
          const double b = belt_ >= 0 ? z[belt_] : 0.0;
          const double rx = p.x() + b * (tk - s.t_start) - z[a];
          if (belt_ >= 0) row(k, s.side, J.row(0), rx, w, {speedExtra(k, shift, 1.0), {a, -1.0}, {belt_, tk - s.t_start}});
          else row(k, s.side, J.row(0), rx, w, {speedExtra(k, shift, 1.0), {a, -1.0}});
          // no point sinks, however lightly it is loaded
          if (hj < 0) row(k, s.side, J.row(1), hj, 1.0, {speedExtra(k, shift, 0.0)});
        }
        // the other foot's swing rows on the same poses (one pose a sample; single support)
        if (!in_stance_[static_cast<size_t>(2 * k + 1 - s.side)]) swingRows(k, 1 - s.side);
      }
    }
    // samples with no foot in stance (a flight phase; a recording's edges): their swing rows here (the
    // others' come with their stance foot's rows, on that sample's poses)
    for (int k = firstOnStride(k_begin, contact_stride_); k < k_end; k += contact_stride_) {
      if (in_stance_[static_cast<size_t>(2 * k)] || in_stance_[static_cast<size_t>(2 * k + 1)]) continue;
      bodyPoses<double>(m, S.ws, pose(S, z, k, 0.0));
      for (int side = 0; side < 2; ++side) swingRows(k, side);
    }
    flush();
    return cost;
  }

  /// w_j = exp(-(h_j - h_min) / eps) of every stance sample's contact points, at the motion z.
  void freezeWeights(const Eigen::VectorXd& z) {
    Scratch& S = scratch_[0];
    weights_.clear();
    for (const Stance& s : runs_) {
      const int foot = sys_.human_seg.foot(s.side);
      const auto& contacts = sys_.human.body(foot).contacts;
      for (const auto& [k, shift] : s.samples) {
        if (k % contact_stride_ != 0) {  // no contact rows there (contactPart): no weights needed
          weights_.insert(weights_.end(), contacts.size(), 0.0);
          continue;
        }
        bodyPoses<double>(sys_.human, S.ws, pose(S, z, k, shift));
        double hmin = 1e300;
        for (const ContactPoint& c : contacts) hmin = std::min(hmin, pointPosition(S.ws, foot, c.p_B).y() - c.radius);
        for (const ContactPoint& c : contacts)
          weights_.push_back(std::exp(-(pointPosition(S.ws, foot, c.p_B).y() - c.radius - hmin) / opt_.blend));
      }
    }
  }

  /// The poses' part of the dynamic rows: the rolling point x_r, the centre of mass, the root's origin.
  template <class T> struct DynGeometry {
    T xr{0};
    Vec2<T> com, origin;
  };

  /// The ground reaction the motion implies, as one row per sample: the centre of pressure on the
  /// loaded feet's rolling point,
  ///   r = (M_O - x_r F_y) / (sigma_cop m g) / sqrt(n),
  /// with [F; M_O] the wrench the ground must supply (the first backward pass with no external
  /// force; M_O about the world origin) and x_r the stance foot's rolling point (its contact points
  /// blended by height, as InverseDynamics::rollingPointX), in double support moving from the
  /// trailing to the leading foot by a smoothstep. Jacobian by forward differences (kDiffs).
  /// Both dynamic rows of a sample, [centre of pressure, horizontal force], and F_y / m g (for the
  /// vertical force's rate rows, dynamicPart), from one recursion.
  /// T = Pack<W> runs W such evaluations at once (the Jacobian's differences), lane by lane the
  /// double evaluation's arithmetic.
  template <class T>
  std::array<T, kDynValues> dynamicRows(Workspace<T>& ws, const VecX<T>& q, const VecX<T>& qd, const VecX<T>& qdd, int k, const SupportState& st,
                                        DynGeometry<T>* geometry = nullptr) const {
    forwardKinematics<T>(sys_.human, ws, q, qd, qdd);  // the poses too: dynGeometry reads them
    clearExternalForces(ws);
    backwardPass(sys_.human, ws);
    const DynGeometry<T> g = dynGeometry(ws, k, st);
    if (geometry) *geometry = g;
    return rowsOf(ws, g);
  }
  /// The same at the poses of the last evaluation in ws (q unchanged, new rates): no joint
  /// transforms, and the poses' quantities (x_r, c, the root's origin) taken as they were.
  template <class T>
  std::array<T, kDynValues> dynamicRowsAtPose(Workspace<T>& ws, const VecX<T>& qd, const VecX<T>& qdd, const DynGeometry<T>& g) const {
    forwardMotion<T>(sys_.human, ws, qd, qdd);
    clearExternalForces(ws);
    backwardPass(sys_.human, ws);
    return rowsOf(ws, g);
  }
  /// What the rows take from the poses alone, after the recursion in ws at sample k.
  template <class T> DynGeometry<T> dynGeometry(const Workspace<T>& ws, int k, const SupportState& st) const {
    const Model& m = sys_.human;
    // the centre of pressure walks along the sole from heel to toe over the stance, at the stance's
    // fraction phi of its time: x_r = x(heel + phi (toe - heel)), heel and toe the foot's rearmost and
    // foremost contact points (a linear progression, as measured walking's is through most of stance)
    auto rolling = [&](int side) -> T {
      const int foot = sys_.human_seg.foot(side);
      const double phi = std::clamp(phase_[static_cast<size_t>(2 * k + side)], 0.0, 1.0);
      const Vec2<double>& heel = heel_[static_cast<size_t>(side)];
      const Vec2<double>& toe = toe_[static_cast<size_t>(side)];
      return pointPosition(ws, foot, Vec2<T>(Vec2<double>(heel + phi * (toe - heel)).template cast<T>())).x();
    };
    DynGeometry<T> g;
    if (st.doubleSupport()) {
      const double u = st.ds_fraction, lead = u * u * (3 - 2 * u);
      g.xr = (1 - lead) * rolling(st.trailing) + lead * rolling(1 - st.trailing);
    } else {
      g.xr = rolling(st.contact[0] ? 0 : 1);
    }
    g.com = centerOfMass(m, ws);
    g.origin = ws.X_W[static_cast<size_t>(sys_.human_seg.upper_body)].p;
    return g;
  }
  /// The rows from the recursion's base wrench in ws and the poses' quantities g.
  template <class T> std::array<T, kDynValues> rowsOf(const Workspace<T>& ws, const DynGeometry<T>& g) const {
    const VecX<T>& tau = ws.tau;
    const Vec2<T> F(tau[kBaseX], tau[kBaseY]);
    const T M_O = tau[kPitch] + cross2(g.origin, F);
    const T& xr = g.xr;
    const Vec2<T>& c = g.com;
    //   r_cop = (M_O - x_r F_y) / (sigma_cop m g) / sqrt(n)
    // and the horizontal force toward the virtual pivot point P = c + (0, h) above the centre of mass,
    //   r_F = (F_x - F_y (c_x - x_r) / (c_y + h)) / (sigma_force m g) / sqrt(n)
    return {opt_.sigma_cop > 0 ? T((M_O - xr * F.y()) / (opt_.sigma_cop * weight_) * wn_dyn_) : T(0.0),
            opt_.sigma_force > 0 ? T((F.x() - F.y() * (c.x() - xr) / (c.y() + opt_.pivot_height)) / (opt_.sigma_force * weight_) * wn_dyn_)
                                 : T(0.0),
            T(F.y() / weight_)};
  }

  /// The dynamic rows at the 27 differences' states (kDiffs), kLanes at a time: the rates' first, at
  /// the poses of q (dynamicRowsAtPose on the pack workspace placed at q), then q's. Compiled as the
  /// batch recursion's pass (src/rnea_batch_clones.hpp): an AVX2 clone beside the baseline, the one
  /// the CPU runs chosen at load time (BM_StageFit/1000 -7 %, docs/performance.md); the clone's fused
  /// products move the differences by round-off.
  HEXO_BATCH_CLONES void differences(Scratch& S, const VecX<double>& q, const VecX<double>& qd, const VecX<double>& qdd,
                                     const DynGeometry<double>& geom, const SupportState& st,
                                     std::array<std::array<double, kDynValues>, kDiffs.size()>& rd) const {
    const VecX<double>* v[3] = {&q, &qd, &qdd};
    VecX<P>& qP_ = S.qP; VecX<P>& qdP_ = S.qdP; VecX<P>& qddP_ = S.qddP;  // this thread's pack state
    Workspace<P>& wp_ = S.wp;
    for (int c = 0; c < kC; ++c) qP_[c] = q[c];
    forwardKinematics<P>(sys_.human, wp_, qP_, qP_, qP_);  // the poses of q in every lane (rates replaced below)
    DynGeometry<P> geomP;
    geomP.xr = geom.xr, geomP.com = geom.com.cast<P>(), geomP.origin = geom.origin.cast<P>();
    for (size_t first = 0; first < kDiffs.size(); first += kLanes) {
      const bool at_pose = kDiffs[first].o != 0;  // kDiffs: the rates' differences, then q's, each kind a whole number of packs
      for (int c = 0; c < kC; ++c) qP_[c] = q[c], qdP_[c] = qd[c], qddP_[c] = qdd[c];
      VecX<P>* vp[3] = {&qP_, &qdP_, &qddP_};
      for (int l = 0; l < kLanes && first + static_cast<size_t>(l) < kDiffs.size(); ++l) {
        const Diff& d = kDiffs[first + static_cast<size_t>(l)];
        if (d.sign == 0 || (d.o != 0) != at_pose) continue;  // a spare lane: the unperturbed state
        const double x0 = (*v[d.o])[d.c];
        (*vp[d.o])[d.c][l] = x0 + diffStep(d.o);
      }
      const std::array<P, kDynValues> rp = at_pose ? dynamicRowsAtPose<P>(wp_, qdP_, qddP_, geomP) : dynamicRows<P>(wp_, qP_, qdP_, qddP_, S.k, st);
      for (int l = 0; l < kLanes && first + static_cast<size_t>(l) < kDiffs.size(); ++l)
        rd[first + static_cast<size_t>(l)] = {rp[0][l], rp[1][l], rp[2][l]};
    }
  }

  double dynamicPart(Scratch& S, const Eigen::VectorXd& z, Normal* N, int k_begin, int k_end) const {
    if (!(opt_.sigma_cop > 0) && !(opt_.sigma_force > 0) && !(opt_.sigma_force_rate > 0)) return 0;
    double cost = 0;
    VecX<double> q(kC), qd(kC), qdd(kC);
    Eigen::Matrix<double, kDynValues, 27> dr;
    Eigen::Matrix<double, kC, kTerms> V;  // d r / d (control point b, coordinate c), one row at a time
    // the vertical force's rate rows: the last dynamic sample's F_y / m g, its derivatives (V_y:
    // by control point, v_y: by the speed) and its knot interval
    double fy_last = 0, vy_last = 0;
    int segment_last = -1;
    Eigen::Matrix<double, kC, kTerms> Vy, Vy_last;
    Normal::Triangle T{};  // the sample's blocks in N
    // every dyn_stride_-th sample: four rows per knot interval are plenty for corrections that smooth
    for (int k = firstOnStride(k_begin, dyn_stride_); k < k_end; k += dyn_stride_) {
      S.k = k;
      for (int c = 0; c < kC; ++c) coord(S, z, k, c, 0.0, q[c], qd[c], qdd[c]);
      const SupportState& st = support_[static_cast<size_t>(k)];
      DynGeometry<double> geom;
      const std::array<double, kDynValues> rv = dynamicRows<double>(S.wd, q, qd, qdd, k, st, &geom);
      const Eigen::Vector2d r(rv[0], rv[1]);
      cost += r.squaredNorm();
      // the vertical force's rate since the last dynamic sample, when both are in one knot interval
      // (the rows' control points are then the same):
      //   r_y = (F_y(t_k) - F_y(t_k')) / (m g) / (t_k - t_k') / sigma_force_rate / sqrt(n)
      const Blend B = blendAt(k, S);
      const bool rate = opt_.sigma_force_rate > 0 && B.idx[0] == segment_last;
      const double dt_rate = rate ? in_.t[static_cast<size_t>(k)] - in_.t[static_cast<size_t>(k - dyn_stride_)] : 1.0;
      const double s_rate = rate ? wn_dyn_ / (opt_.sigma_force_rate * dt_rate) : 0.0;
      const double r_rate = s_rate * (rv[2] - fy_last);
      cost += r_rate * r_rate;
      fy_last = rv[2], segment_last = B.idx[0];
      if (!N) continue;
      N->triangle(B, T);
      // forward differences (kDiffs): 27 evaluations, kLanes at a time; the rates' first, at the
      // poses of q (dynamicRowsAtPose on the pack workspace placed at q), then q's
      std::array<std::array<double, kDynValues>, kDiffs.size()> rd;  // values at each difference's state
      differences(S, q, qd, qdd, geom, st, rd);
      for (size_t i = 0; i < kDiffs.size(); ++i) {
        const Diff& d = kDiffs[i];
        if (d.sign <= 0) continue;
        for (int row = 0; row < kDynValues; ++row)
          dr(row, d.o * kC + d.c) = (rd[i][static_cast<size_t>(row)] - rv[static_cast<size_t>(row)]) / diffStep(d.o);
      }
      // a value's derivatives by the control points of B (through the basis) and by the speed term
      auto byPoints = [&](int row, Eigen::Matrix<double, kC, kTerms>& out) {
        for (int b = 0; b < kTerms; ++b)
          for (int c = 0; c < kC; ++c) out(c, b) = dr(row, c) * B.b[b] + dr(row, kC + c) * B.d1[b] + dr(row, 2 * kC + c) * B.d2[b];
      };
      auto bySpeed = [&](int row) { return dr(row, kBaseX) * (in_.t[static_cast<size_t>(k)] - t0_) + dr(row, kC + kBaseX); };
      // d(F_y / m g)
      byPoints(2, Vy);
      const double vy = bySpeed(2);
      if (rate) {
        V = s_rate * (Vy - Vy_last);
        addDynamicRow(*N, T, B, V, s_rate * (vy - vy_last), r_rate);
      }
      Vy_last = Vy, vy_last = vy;
      for (int row = 0; row < 2; ++row) {
        if (r[row] == 0 && dr.row(row).isZero()) continue;  // a row turned off
        byPoints(row, V);
        addDynamicRow(*N, T, B, V, bySpeed(row), r[row]);
      }
    }
    return cost;
  }
  /// One dynamic row's Gauss-Newton terms: residual r, derivatives V by the control points of B
  /// (9 x kTerms) and vs by the speed of a periodic free base. In the AVX2 clone (contactPart):
  /// 15.2 -> 10.5 M instructions a default fit.
  HEXO_BATCH_CLONES void addDynamicRow(Normal& N, const Normal::Triangle& T, const Blend& B, const Eigen::Matrix<double, kC, kTerms>& V,
                                       double vs, double r) const {
    for (int b = 0; b < kTerms; ++b) {
      N.g.segment<kC>(ctrl(B.idx[b], 0)) += V.col(b) * r;
      for (int b2 = 0; b2 <= b; ++b2)  // one triangle
        Eigen::Map<Mat9>(T[static_cast<size_t>(b * (b + 1) / 2 + b2)]).noalias() += V.col(b) * V.col(b2).transpose();
    }
    if (speed_ >= 0) {
      const int ls = speed_ - kC * nctrl_;
      N.g[speed_] += vs * r;
      for (int b = 0; b < kTerms; ++b) {
        double* Eb = &N.E(ls, ctrl(B.idx[b], 0));  // the point's 9 numbers are contiguous
        for (int c = 0; c < kC; ++c) Eb[c] += vs * V(c, b);
      }
      N.X(ls, ls) += vs * vs;
    }
  }

  double cost(const Eigen::VectorXd& z) {
    const double lin = z.dot(linTimes(z));
    return lin + rows(z, nullptr);
  }

  /// `first` on this thread and `second` offered to the side thread (with two threads), which
  /// makes it at once when it is free, else `second` after `first` here: the same work either way
  /// (each on its own scratch, writing its own part of what they share, so one and two threads
  /// give the same bits). Nothing moves on while the side thread runs `second`, also when `first`
  /// throws (`second` may use what the caller owns).
  template <class First, class Second> void bothHalves(First&& first, Second&& second) {
    detail::SideTask side(second, two_threads_);
    first();
    side.finish();
  }

  /// The contact and dynamic rows at z: their cost and, with N, their Gauss-Newton terms added to
  /// N. The samples are cut in two at split_: the first half's terms go into N, the second's into
  /// N2_, added to N after (on the side thread when there is one; on this one otherwise, in the
  /// same order, so that one and two threads give the same bits).
  double rows(const Eigen::VectorXd& z, Normal* N) {
    auto half = [&](int i, Normal* Ni) {
      const int k_begin = i == 0 ? 0 : split_, k_end = i == 0 ? split_ : n_;
      Scratch& S = scratch_[static_cast<size_t>(i)];
      return contactPart(S, z, Ni, k_begin, k_end) + dynamicPart(S, z, Ni, k_begin, k_end);
    };
    if (N) {
      if (N2_.h.size() != N->h.size()) N2_ = *N;
      std::fill(N2_.h.begin(), N2_.h.end(), 0.0);
      N2_.g.setZero();
    }
    Normal* N2 = N ? &N2_ : nullptr;
    double first = 0, second = 0;
    bothHalves([&] { first = half(0, N); }, [&] { second = half(1, N2); });
    if (N) {
      for (size_t i = 0; i < N->h.size(); ++i) N->h[i] += N2_.h[i];
      N->g += N2_.g;
    }
    return first + second;
  }

  /// A free base path starts from the estimate in in_.q (least squares of the spline to it); angles
  /// start uncorrected; anchors at the mean position of their points.
  Eigen::VectorXd initial() {
    Eigen::VectorXd z = Eigen::VectorXd::Zero(nz_);
    if (!in_.base_recorded) {
      double v = 0;
      if (speed_ >= 0) {
        // the estimate's mean speed (it covers one period plus the next cycle's start in the wrap)
        const double tn = in_.t.back() - t0_;
        const double x_last = recordedAt(n_ - 1, scratch_[0])[0][kBaseX], x_first = recordedAt(0, scratch_[0])[0][kBaseX];
        v = (x_last - x_first) / tn;
        z[speed_] = v;
      }
      // least squares of the base path's spline to the estimate: a banded system (sparse LDL^T)
      const Normal shape(nctrl_, {}, periodic_);  // its offsets: A's entries (i, i + o), o in [-kDeg, kDeg]
      std::vector<double> band(static_cast<size_t>(nctrl_ * kBand), 0.0);
      Eigen::MatrixXd b = Eigen::MatrixXd::Zero(nctrl_, 2);
      for (int k = 0; k < n_; ++k) {
        const Blend B = blendAt(k, scratch_[0]);
        const auto& rec = recordedAt(k, scratch_[0]);
        const double target[2] = {rec[0][kBaseX] - v * (in_.t[static_cast<size_t>(k)] - t0_), rec[0][kBaseY]};
        for (int r = 0; r < kTerms; ++r) {
          for (int c = 0; c < 2; ++c) b(B.idx[r], c) += B.b[r] * target[c];
          for (int s = 0; s < kTerms; ++s) band[static_cast<size_t>(B.idx[r] * kBand + shape.offset(B.idx[r], B.idx[s]) + kDeg)] += B.b[r] * B.b[s];
        }
      }
      std::vector<Eigen::Triplet<double, int>> trip;
      for (int i = 0; i < nctrl_; ++i)
        for (int o = -kDeg; o <= kDeg; ++o) {
          const int j = shape.neighbour(i, o);
          if (j >= 0 && shape.offset(i, j) == o) trip.emplace_back(i, j, band[static_cast<size_t>(i * kBand + o + kDeg)] + (o == 0 ? 1e-9 : 0.0));
        }
      Eigen::SparseMatrix<double, Eigen::ColMajor, int> A(nctrl_, nctrl_);
      A.setFromTriplets(trip.begin(), trip.end());
      const Eigen::SimplicialLDLT<Eigen::SparseMatrix<double, Eigen::ColMajor, int>> ldlt(A);
      const Eigen::MatrixXd sol = ldlt.solve(b);
      for (int i = 0; i < nctrl_; ++i) z[ctrl(i, kBaseX)] = sol(i, 0), z[ctrl(i, kBaseY)] = sol(i, 1);
    }
    // the anchors: each stance's on scratch i (the second half of the stances on the side thread when
    // there is one; each writes its own anchors, and reads only the base's, set above)
    auto anchors = [&](int i, size_t first, size_t last) {
      Scratch& S = scratch_[static_cast<size_t>(i)];
      for (size_t r = first; r < last; ++r) {
        const Stance& s = runs_[r];
        const int foot = sys_.human_seg.foot(s.side);
        const auto& contacts = sys_.human.body(foot).contacts;
        // the mean of each point's place over the stance's samples with contact rows (over all of
        // its samples when a short stance has none): where the rows will hold it
        auto mean = [&](bool rows_only) {
          int used = 0;
          for (size_t j = 0; j < contacts.size(); ++j) z[s.anchor + static_cast<int>(j)] = 0;
          for (const auto& [k, shift] : s.samples) {  // each sample's pose once, for all of the foot's points
            if (rows_only && k % contact_stride_ != 0) continue;
            bodyPoses<double>(sys_.human, S.ws, pose(S, z, k, shift));
            for (size_t j = 0; j < contacts.size(); ++j) z[s.anchor + static_cast<int>(j)] += pointPosition(S.ws, foot, contacts[j].p_B).x();
            ++used;
          }
          for (size_t j = 0; used > 0 && j < contacts.size(); ++j) z[s.anchor + static_cast<int>(j)] /= static_cast<double>(used);
          return used > 0;
        };
        if (!mean(true)) mean(false);
      }
    };
    const size_t half = runs_.size() / 2;
    bothHalves([&] { anchors(0, 0, half); }, [&] { anchors(1, half, runs_.size()); });
    return z;
  }

  void finish(const Eigen::VectorXd& z, MotionFitResult& res) {
    res.speed = speed_ >= 0 ? z[speed_] : 0.0;
    MotionFitReport& rep = res.report;
    rep.applied = true;
    rep.belt_speed = belt_ >= 0 ? z[belt_] : 0.0;
    // the fitted pose of sample k (res.q's row), on thread i's scratch
    auto fitted = [&](int i, int k, VecX<double>& q) {
      double yd, ydd;
      for (int c = 0; c < kC; ++c) coord(scratch_[static_cast<size_t>(i)], z, k, c, 0.0, q[c], yd, ydd);
    };
    // where the fitted motion puts the feet (the report's heights and slide): on the side thread
    // when there is one, while this one makes the tables and the angles' changes (they write
    // different fields of the report)
    auto contactMeasure = [&](int i) {
      measureContactOf(sys_, in_.t, [&](int k, VecX<double>& q) { fitted(i, k, q); }, in_.contact, runs_, swing_phase_, res.speed,
                       rep.belt_speed, rep);
    };
    bothHalves([&] {
      // the fitted motion as a table only when it came as one (a `recorded` one is corrected where it is used)
      if (in_.q.rows() > 0) {
        res.q.resize(n_, kC), res.qd.resize(n_, kC), res.qdd.resize(n_, kC);
        for (int k = 0; k < n_; ++k)
          for (int c = 0; c < kC; ++c) coord(scratch_[0], z, k, c, 0.0, res.q(k, c), res.qd(k, c), res.qdd(k, c));
      }
      Eigen::MatrixXd ctrl_m(nctrl_, kC);
      for (int i = 0; i < nctrl_; ++i)
        for (int c = 0; c < kC; ++c) ctrl_m(i, c) = z[ctrl(i, c)];
      res.correction = MotionCorrection(t0_, periodic_ ? in_.period : in_.t.back() - t0_, segments_, periodic_, std::move(ctrl_m),
                                        !in_.base_recorded, speed_ >= 0, res.speed);
      std::array<double, kNumAngles> s2{}, mx{};
      double sb2 = 0, mxb = 0;
      VecX<double> q(kC);
      for (int k = 0; k < n_; ++k) {
        fitted(0, k, q);
        const auto& rec = recordedAt(k, scratch_[0])[0];
        for (size_t c = 0; c < kNumAngles; ++c) {
          const double d = q[kPitch + static_cast<int>(c)] - rec[kPitch + c];
          s2[c] += d * d, mx[c] = std::max(mx[c], std::abs(d));
        }
        if (in_.base_recorded) {
          const double d = std::hypot(q[kBaseX] - rec[kBaseX], q[kBaseY] - rec[kBaseY]);
          sb2 += d * d, mxb = std::max(mxb, d);
        }
      }
      for (size_t c = 0; c < kNumAngles; ++c) rep.rms_change[c] = std::sqrt(s2[c] / n_), rep.max_change[c] = mx[c];
      if (in_.base_recorded) rep.rms_base_change = std::sqrt(sb2 / n_), rep.max_base_change = mxb;
    }, [&] { contactMeasure(1); });
  }

  const System& sys_;
  const MotionFitInput& in_;
  MotionFitOptions opt_;
  int n_;
  bool periodic_;
  std::array<Scratch, 2> scratch_;  // what each half of the samples' rows writes (rows(); the first also serves the rest)
  bool two_threads_ = false;  // the second halves offered to the side thread (detail::SideTask)
  int split_ = 0;                   // the first sample of the second half
  double t0_ = 0, h_ = 1;
  int segments_ = 0, nctrl_ = 0, nz_ = 0;
  int speed_ = -1, belt_ = -1;
  std::vector<Stance> runs_;
  std::vector<Blend> blend_table_;  // the basis at every contact_stride_-th sample
  // A recording that comes through `recorded` (evaluated where it is used, so that a long one
  // is not stored: docs/performance.md, "Memory"), up to kRecordedTableMax samples, is evaluated
  // once into this table (216 bytes a sample, 1.1 MB at most): the fit asks for each sample about
  // 200 times, and on the default cycle those evaluations were 11 % of the cycle's instructions.
  // The cap is below the 10 000 samples where the memory test's slope starts, so that the slope
  // is still that of a recording evaluated where it is used.
  static constexpr int kRecordedTableMax = 5000;
  std::vector<std::array<std::array<double, kC>, 3>, detail::KeptAllocator<std::array<std::array<double, kC>, 3>>> rec_table_;
  std::vector<double> weights_;  // w_j per stance sample and contact point (freezeWeights; 0 where there are no contact rows)
  std::vector<SupportState> support_;
  double weight_ = 1;             // m g, N
  int contact_stride_ = 1;        // the contact rows' sample stride
  int dyn_stride_ = 1;            // the dynamic rows' sample stride
  double wn_dyn_ = 1;             // 1 / sqrt(number of dynamic rows of a kind)
  std::vector<char> in_stance_;   // (2 n) whether foot [k, side] is loaded
  std::vector<double> phase_;     // (2 n) the fraction of its stance that foot [k, side] is at; -1 in swing
  std::vector<double> swing_phase_;  // (2 n) the fraction of its swing that foot [k, side] is at; -1 in stance or a cut swing
  std::array<Vec2<double>, 2> heel_, toe_;  // each foot's rearmost and foremost contact point (sphere bottom), foot frame
  std::array<int, 2> leg_{};                // each foot's leg's first coordinate (kHipR, kHipL)
  std::vector<std::pair<int, int>> reach_;  // Normal::reach of the unknowns after the control points
  Normal lin_;  // the linear rows' normal equations (constant)
  Eigen::VectorXd lin_at_, lin_times_;  // the last z linTimes was asked for, and H_lin z there
  /// H_lin z (the linear rows' gradient at z), kept for the last z: an accepted step's cost and the
  /// next iteration's normal equations ask for it at the same z.
  const Eigen::VectorXd& linTimes(const Eigen::VectorXd& z) {
    if (lin_at_.size() != z.size() || lin_at_ != z) lin_times_ = lin_.multiply(z), lin_at_ = z;
    return lin_times_;
  }
  Normal N_;    // the iteration's
  Normal N2_;   // the second half of the samples' terms (rows())
  double tol_ = 1e-4;  // the contact rows' scale of the current continuation stage
};

}  // namespace

MotionCorrection::MotionCorrection(double t0, double span, int segments, bool periodic, Eigen::MatrixXd ctrl, bool free_base,
                                   bool has_speed, double speed)
    : t0_(t0), h_(span / segments), segments_(segments), periodic_(periodic), free_base_(free_base), has_speed_(has_speed), speed_(speed),
      ctrl_(std::move(ctrl)) {}

void MotionCorrection::eval3(double t, double* y, double* yd, double* ydd) const {
  for (int c = 0; c < kC; ++c) y[c] = yd[c] = ydd[c] = 0;
  if (empty()) return;
  const Blend B = blend(t0_, h_, segments_, periodic_, t);
  for (int c = 0; c < kC; ++c)
    for (int r = 0; r < kTerms; ++r) {
      const double cz = ctrl_(B.idx[r], c);
      y[c] += B.b[r] * cz, yd[c] += B.d1[r] * cz, ydd[c] += B.d2[r] * cz;
    }
}

// Fit::coord's arithmetic, in its order: the same numbers as the fit's result at its samples
void MotionCorrection::apply(double t, double* q, double* qd, double* qdd) const {
  if (empty()) return;
  const Blend B = blend(t0_, h_, segments_, periodic_, t);
  for (int c = 0; c < kC; ++c) {
    double d = 0, dd = 0, ddd = 0;
    for (int r = 0; r < kTerms; ++r) {
      const double cz = ctrl_(B.idx[r], c);
      d += B.b[r] * cz, dd += B.d1[r] * cz, ddd += B.d2[r] * cz;
    }
    if (free_base_ && c < kPitch) {
      q[c] = d, qd[c] = dd, qdd[c] = ddd;
      if (c == kBaseX && has_speed_) q[c] += speed_ * (t - t0_), qd[c] += speed_;
    } else {
      q[c] += d, qd[c] += dd, qdd[c] += ddd;
    }
  }
}

void MotionCorrection::eval3(int c, double t, double& y, double& yd, double& ydd) const {
  y = yd = ydd = 0;
  if (empty()) return;
  const Blend B = blend(t0_, h_, segments_, periodic_, t);
  for (int r = 0; r < kTerms; ++r) {
    const double cz = ctrl_(B.idx[r], c);
    y += B.b[r] * cz, yd += B.d1[r] * cz, ydd += B.d2[r] * cz;
  }
}

MotionFitResult fitMotion(const System& sys, const MotionFitInput& in, const MotionFitOptions& opt) {
  const int n = static_cast<int>(in.t.size());
  const bool tables = in.q.rows() > 0 || !in.recorded;
  if (n < 4 || (tables && (in.q.rows() != n || in.q.cols() != kNumCoords || in.qd.rows() != n || in.qdd.rows() != n ||
                           in.qd.cols() != kNumCoords || in.qdd.cols() != kNumCoords)) ||
      static_cast<int>(in.contact.size()) != n)
    throw InputError("motion fit: the motion's tables do not match its " + std::to_string(n) + " samples");
  if (!(opt.knot_spacing > 0 && opt.sigma_angle > 0 && opt.sigma_angle_acc > 0 && opt.sigma_base > 0 && opt.sigma_base_acc > 0 &&
        opt.tol > 0 && opt.blend > 0 && opt.max_iterations >= 0 && opt.gain_tol > 0 && opt.swing_clearance >= 0 && opt.sigma_clearance > 0))
    throw InputError("motion fit: every scale must be > 0");
  Fit fit(sys, in, opt);
  return fit.run();
}

void measureContact(const System& sys, const std::vector<double>& t, const Eigen::MatrixXd& q,
                    const std::vector<std::array<bool, 2>>& contact, double period, double speed, double belt_speed,
                    MotionFitReport& rep) {
  const std::vector<Stance> runs = stances(t, contact, period);
  measureContactOf(sys, t, [&](int k, VecX<double>& qk) { qk = q.row(k).transpose(); }, contact, runs, swingPhases(t, contact, period, runs), speed,
                   belt_speed, rep);
}

std::vector<double> fitInputKey(const System& sys, const MotionFitInput& in, const MotionFitOptions& o) {
  std::vector<double> key;
  auto put = [&key](double x) { key.push_back(x); };
  // the options, every field but `threads` (one and two threads give the same bits: "Two threads")
  // (the layout: mode and its padding, 13 doubles, max_iterations and padding, gain_tol, banded_solve with threads)
  static_assert(sizeof(MotionFitOptions) == 8 + 13 * 8 + 8 + 8 + 8,
                "a field added to MotionFitOptions: put it into fitInputKey too (or say here why it cannot change the fit)");
  for (double x : {static_cast<double>(o.mode), o.knot_spacing, o.sigma_angle, o.sigma_angle_acc, o.sigma_base, o.sigma_base_acc, o.tol,
                   o.swing_clearance, o.sigma_clearance, o.blend, o.sigma_cop, o.sigma_force, o.sigma_force_rate, o.pivot_height,
                   static_cast<double>(o.max_iterations), o.gain_tol, static_cast<double>(o.banded_solve)})
    put(x);
  // the wearer's model
  const Model& m = sys.human;
  put(m.gravity().x()), put(m.gravity().y());
  for (int b = 0; b < m.nb(); ++b) {
    const BodyDynamics& d = m.dyn(b);
    for (double x : {static_cast<double>(d.parent), static_cast<double>(d.idx_v), static_cast<double>(d.joint), d.axis, d.c, d.s, d.px, d.py,
                     d.m, d.cx, d.cy, d.I_O})
      put(x);
    put(static_cast<double>(m.body(b).contacts.size()));
    for (const ContactPoint& c : m.body(b).contacts) put(c.p_B.x()), put(c.p_B.y()), put(c.radius);
  }
  const Segments& g = sys.human_seg;
  for (int b : {g.upper_body, g.thigh_r, g.shank_r, g.foot_r, g.thigh_l, g.shank_l, g.foot_l}) put(b);
  // the input
  const auto n = static_cast<int>(in.t.size());
  put(n), put(in.period), put(in.base_recorded);
  double q[kNumCoords], qd[kNumCoords], qdd[kNumCoords];
  for (int k = 0; k < n; ++k) {
    put(in.t[static_cast<size_t>(k)]);
    const std::array<bool, 2> c = static_cast<size_t>(k) < in.contact.size() ? in.contact[static_cast<size_t>(k)] : std::array<bool, 2>{};
    put(c[0] + 2 * c[1]);
    if (in.q.rows() == n) {
      for (int j = 0; j < kNumCoords; ++j) put(in.q(k, j)), put(in.qd(k, j)), put(in.qdd(k, j));
    } else if (in.recorded) {
      in.recorded(k, q, qd, qdd);
      for (int j = 0; j < kNumCoords; ++j) put(q[j]), put(qd[j]), put(qdd[j]);
    }
  }
  return key;
}

MotionFitResult SharedFit::get(const std::vector<double>& key, const std::function<MotionFitResult()>& fit) {
  std::call_once(once_, [&] {
    key_ = key;
    try {
      result_ = fit();
    } catch (...) {
      error_ = std::current_exception();  // kept: every caller with this key gets the one fit's error, none fits again
    }
  });
  // the same bits, not ==: a NaN in both is the same input, and -0 against 0 is not taken on trust
  const bool same = key.size() == key_.size() && (key.empty() || std::memcmp(key.data(), key_.data(), key.size() * sizeof(double)) == 0);
  if (!same) {
    ++misses_;
    return fit();
  }
  if (error_) std::rethrow_exception(error_);
  return result_;
}

}  // namespace hexo
