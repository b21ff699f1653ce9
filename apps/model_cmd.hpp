// hexo model: a subject's human-exo URDF from stature and body mass (Winter 2009) or from a subject
// file (docs/model.md, "A subject's model"). Apart from hexo.cpp and cli.cpp so that the Python
// package links it.
#pragma once

#include <hexo/subject_model.hpp>

#include <iosfwd>
#include <limits>
#include <string>

namespace CLI {
class App;
}

namespace hexo::cli {

struct ModelCli {
  double height = std::numeric_limits<double>::quiet_NaN();  // --height (m)
  double mass = std::numeric_limits<double>::quiet_NaN();    // --mass (kg)
  std::string subject;                                       // --subject SUBJECT.json
  std::string out;                                           // --out FILE.urdf
  bool force = false;
  // the residual reduction's mass-centre step (--residuals-gait, --residuals-grf, --residuals-cycle):
  // the torso's centre of mass moved to take out the plates' average residual moment
  std::string residuals_gait, residuals_grf, residuals_cycle = "all";
};

/// Adds the `model` subcommand's options to `app`.
void addModelOptions(CLI::App& app, ModelCli& m);

/// The wearer of a subject file (models/make_human_exo.py's format; throws InputError naming the file
/// and the entry).
SubjectSegments readSubjectFile(const std::string& path);

/// The URDF text of `hexo model` with these options (throws InputError): nothing is written. With
/// --residuals-gait the torso's centre of mass is moved (torsoShiftForResiduals), and `shift` (when
/// given) says by how much and what it did.
std::string modelUrdf(const ModelCli& m, TorsoShift* shift = nullptr);

/// hexo model: writes the URDF, prints what it holds; returns the exit code (throws InputError).
int runModel(const ModelCli& m, std::ostream& out);

}  // namespace hexo::cli
