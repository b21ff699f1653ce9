// hexo id's per-link exo masses, per-strap attachment points and assist torque profile
// (docs/design_studies.md): their option values parsed, checked and applied to the system or the gait.
#pragma once

#include "cli.hpp"

#include <hexo/assist_profile.hpp>

#include <hexo/gait.hpp>
#include <hexo/system.hpp>

#include <array>
#include <string>
#include <utility>
#include <vector>

namespace hexo::cli {

/// `KEY=NUMBER,KEY=NUMBER,...` of option `option` (each key once). Throws InputError naming the option and the item.
std::vector<std::pair<std::string, double>> parseKeyedNumbers(const std::string& option, const std::string& spec);

/// --exo-link-mass KEY=KG,...: KEY upper_body, thigh, shank or foot (both sides) or thigh_r, shank_l, ... (one side).
/// Throws InputError naming the option, the item and the value (bounds: System::withExoLinkMass).
System withExoLinkMasses(const System& sys, const std::string& spec);

/// --strap-position NAME=MM,...: NAME a strap of the model (strap_thigh_r, or thigh_r), MM its distance along the
/// segment from the proximal joint. Throws InputError naming the option, the item and the value.
System withStrapPositions(const System& sys, const std::string& spec);

/// The exo's hip_r, knee_r, hip_l, knee_l torques of --assist-profile `prof` (read by readAssistProfile, times
/// --assist-scale) at the samples of `kin`. A cycle_percent profile needs a cycle: the periodic default gait's, or
/// --cycle right|left. Throws InputError.
std::vector<std::array<double, 4>> assistProfileTorques(const CommonOptions& o, const AssistProfile& prof, const System& sys,
                                                        const GaitKinematics& kin);

}  // namespace hexo::cli
