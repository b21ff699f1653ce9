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
};

/// Adds the `model` subcommand's options to `app`.
void addModelOptions(CLI::App& app, ModelCli& m);

/// The wearer of a subject file (models/make_human_exo.py's format; throws InputError naming the file
/// and the entry).
SubjectSegments readSubjectFile(const std::string& path);

/// The URDF text of `hexo model` with these options (throws InputError): nothing is written.
std::string modelUrdf(const ModelCli& m);

/// hexo model: writes the URDF, prints what it holds; returns the exit code (throws InputError).
int runModel(const ModelCli& m, std::ostream& out);

}  // namespace hexo::cli
