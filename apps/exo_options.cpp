#include "exo_options.hpp"

#include <hexo/assist_profile.hpp>
#include <hexo/errors.hpp>
#include <hexo/io.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <sstream>

namespace hexo::cli {

std::vector<std::pair<std::string, double>> parseKeyedNumbers(const std::string& option, const std::string& spec) {
  std::vector<std::pair<std::string, double>> out;
  std::istringstream in(spec);
  std::string item;
  while (std::getline(in, item, ',')) {
    const auto eq = item.find('=');
    if (eq == std::string::npos || eq == 0) throw InputError(option + " '" + spec + "': '" + item + "'; expected KEY=NUMBER");
    const std::string key = item.substr(0, eq), val = item.substr(eq + 1);
    char* end = nullptr;
    const double v = std::strtod(val.c_str(), &end);
    if (val.empty() || end != val.c_str() + val.size() || !std::isfinite(v))
      throw InputError(option + " '" + spec + "': " + key + " = '" + val + "' is not a finite number");
    for (const auto& [k, x] : out)
      if (k == key) throw InputError(option + " '" + spec + "': " + key + " given twice");
    out.emplace_back(key, v);
  }
  if (out.empty()) throw InputError(option + " '" + spec + "': expected KEY=NUMBER[,KEY=NUMBER...]");
  return out;
}

System withExoLinkMasses(const System& sys, const std::string& spec) {
  const std::string opt = "--exo-link-mass";
  System s = sys;
  const Segments& g = sys.exo_seg;
  const auto items = parseKeyedNumbers(opt, spec);
  // a side named twice (thigh and thigh_r) would leave the order to decide: refused
  for (const auto& [a, x] : items)
    for (const auto& [b, y] : items)
      if (b.size() == a.size() + 2 && b.rfind(a + "_", 0) == 0)
        throw InputError(opt + " '" + spec + "': " + a + " and " + b + " both set the " + b + " link's mass; give one");
  for (const auto& [key, kg] : items) {
    std::vector<int> bodies;
    if (key == "upper_body") bodies = {g.upper_body};
    else if (key == "thigh") bodies = {g.thigh_r, g.thigh_l};
    else if (key == "shank") bodies = {g.shank_r, g.shank_l};
    else if (key == "foot") bodies = {g.foot_r, g.foot_l};
    else if (key == "thigh_r") bodies = {g.thigh_r};
    else if (key == "thigh_l") bodies = {g.thigh_l};
    else if (key == "shank_r") bodies = {g.shank_r};
    else if (key == "shank_l") bodies = {g.shank_l};
    else if (key == "foot_r") bodies = {g.foot_r};
    else if (key == "foot_l") bodies = {g.foot_l};
    else
      throw InputError(opt + " '" + spec + "': unknown link '" + key +
                       "'; expected upper_body, thigh, shank, foot (both sides) or thigh_r, thigh_l, shank_r, shank_l, foot_r, foot_l");
    if (!(kg >= kMinExoLinkMass && kg <= kMaxExoLinkMass))
      throw InputError(opt + " '" + spec + "': " + key + " = " + fmt(kg) + " kg; expected " + fmt(kMinExoLinkMass) + " to " + fmt(kMaxExoLinkMass) +
                       " kg (an exo link's mass)");
    for (int b : bodies) s = s.withExoLinkMass(b, kg);
  }
  return s;
}

System withStrapPositions(const System& sys, const std::string& spec) {
  const std::string opt = "--strap-position";
  System s = sys;
  for (const auto& [key, mm] : parseKeyedNumbers(opt, spec)) {
    size_t found = sys.straps.size();
    for (size_t i = 0; i < sys.straps.size(); ++i)
      if (sys.straps[i].name == key || sys.straps[i].name == "strap_" + key) found = i;
    if (found == sys.straps.size()) {
      std::string names;
      for (const Strap& st : sys.straps) names += (names.empty() ? "" : ", ") + st.name;
      throw InputError(opt + " '" + spec + "': the model has no strap '" + key + "'; its straps: " + names);
    }
    const Strap& st = sys.straps[found];
    const double L = std::min(System::segmentLength(sys.human, st.human_body), System::segmentLength(sys.exo, st.exo_body));
    const double lo = 1000 * kStrapJointClearance, hi = std::round(1e4 * (L - kStrapJointClearance)) / 10;
    if (!(mm >= lo && mm <= hi))
      throw InputError(opt + " '" + spec + "': " + key + " = " + fmt(mm) + " mm; expected " + fmt(lo) + " to " + fmt(hi) +
                       " mm along the segment from its proximal joint (a cuff at least " + fmt(lo) + " mm from either joint of " +
                       sys.human.body(st.human_body).name + " and " + sys.exo.body(st.exo_body).name + ")");
    s = s.withStrapPosition(found, mm / 1000);
  }
  return s;
}

std::vector<std::array<double, 4>> assistProfileTorques(const CommonOptions& o, const AssistProfile& prof, const System& sys,
                                                        const GaitKinematics& kin) {
  double start = 0, length = 0;
  if (prof.cycle_percent) {
    if (kin.period > 0) {
      start = kin.t.front(), length = kin.period;
    } else if (o.cycle == "right" || o.cycle == "left") {
      SampleRange c;
      try {
        c = gaitCycle(kin, o.cycle == "left" ? 1 : 0);
      } catch (const InputError& e) {
        throw InputError("--assist-profile " + o.assist_profile + ": cycle_percent over the --cycle " + o.cycle + ": " + e.what());
      }
      start = kin.t[c.first], length = kin.t[c.last] - kin.t[c.first];
    } else {
      throw InputError("--assist-profile " + o.assist_profile + ": cycle_percent needs one gait cycle to place it in: the periodic default "
                       "gait, or --cycle right or left of a recording (or give the profile's first column as time_s)");
    }
  }
  return assistTorques(prof, kin.t, start, length, sys.human.totalMass(), o.assist_scale);
}

}  // namespace hexo::cli
