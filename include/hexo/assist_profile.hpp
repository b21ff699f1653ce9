// An assist torque profile: the exo's hip and knee motor torques over the gait cycle, from a file
// (hexo id --exo-mode assist --assist-profile FILE; docs/design_studies.md, "Assist profile").
//
// The file is a CSV table (a header row, '#' lines are comments):
//   - the first column is `cycle_percent` (0 to 100: the profile repeats every cycle, closed from its
//     last row back to its first at +100 %) or `time_s` (the gait's own time, s; the rows must cover
//     every sample's time);
//   - then one column per driven joint, `hip_r`, `knee_r`, `hip_l`, `knee_l`, each with its unit as a
//     suffix: `_Nm` (N m) or `_Nm_per_kg` (N m per kg of the wearer's mass); a joint left out gets no
//     torque. Signs as the torques of id.csv (OpenSim's: hip + flexor, knee + extensor).
// At least 4 rows, the first column strictly increasing; each torque within +-1000 N m or +-10 N m/kg.
// Between the rows a shape-preserving piecewise cubic (PCHIP, Fritsch & Carlson 1980; periodic over the cycle for
// cycle_percent): between two rows the torque stays between their values.
#pragma once

#include <array>
#include <string>
#include <vector>

namespace hexo {

struct AssistProfile {
  std::string source;          // the file, for messages
  bool cycle_percent = true;   // the first column: % of the cycle (true) or the gait's time in s
  std::vector<double> x;       // % or s, strictly increasing
  // [hip_r, knee_r, hip_l, knee_l]: the column's values as written (empty: no column, no torque) and
  // whether they are per kg of the wearer's mass
  std::array<std::vector<double>, 4> torque;
  std::array<bool, 4> per_kg{};
};

/// The driven joints' names in the profile's order.
inline constexpr std::array<const char*, 4> kAssistJoints = {"hip_r", "knee_r", "hip_l", "knee_l"};
/// The bounds on a profile's torques: a motor torque beyond them is a unit mix-up.
inline constexpr double kMaxAssistTorque = 1000.0, kMaxAssistTorquePerKg = 10.0;

/// Reads and checks a profile (throws InputError naming the file, the line, the column and the value).
AssistProfile readAssistProfile(const std::string& path);
/// The same from text; `source` names it in messages.
AssistProfile parseAssistProfile(const std::string& text, const std::string& source);

/// The profile's torques at the gait's sample times t, [hip_r, knee_r, hip_l, knee_l] N m, times
/// `scale`. For cycle_percent the cycle starts at `cycle_start` (s) and lasts `cycle_length` (s; a
/// sample outside it falls on the repeated profile); for time_s both are unused and each t must lie
/// within the profile's rows (InputError naming the file and the time otherwise). `wearer_mass` (kg)
/// turns N m/kg into N m.
std::vector<std::array<double, 4>> assistTorques(const AssistProfile& p, const std::vector<double>& t, double cycle_start,
                                                 double cycle_length, double wearer_mass, double scale = 1.0);

}  // namespace hexo
