// hexo's Python extension: the library and the command line's option handling and stages
// (apps/cli.cpp, apps/report.cpp) behind a small API; python/hexo/__init__.py gives it Python's idiom.
// Options arrive as the command line's arguments and are parsed and checked by the same code as
// `hexo id` and `hexo verify`, so they have the same names, defaults, checks and messages.
#include "cli.hpp"
#include "report.hpp"

#include <hexo/errors.hpp>
#include <hexo/gait.hpp>
#include <hexo/inverse_dynamics.hpp>
#include <hexo/io.hpp>
#include <hexo/system.hpp>
#include <hexo/tables.hpp>
#include <hexo/verify.hpp>

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <array>
#include <chrono>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace py = pybind11;
using namespace hexo;

namespace {

/// The layout of hexo's pickles (System, Gait): a pickle of another layout is refused, not misread.
constexpr int kPickleVersion = 1;
void checkPickle(const py::tuple& t, size_t size, const char* what) {
  if (t.size() != size || t[0].cast<int>() != kPickleVersion)
    throw InputError(std::string("a pickled hexo.") + what + " of another hexo version (layout " +
                     (t.size() ? py::str(t[0]).cast<std::string>() : std::string("?")) + "; this one reads layout " +
                     std::to_string(kPickleVersion) + ")");
}

/// A model with the path it was loaded from and its URDF text (what a pickle of it carries).
struct PySystem {
  System sys;
  std::string path;
  std::string urdf;
};

/// The command line's picture and output options act on files the Python API does not write: refused
/// rather than ignored (they arrive only past python/hexo/__init__.py, which names them itself).
void refuseFileOptions(const cli::CommonOptions& o, const char* function) {
  const char* given = o.no_figures ? "--no-figures" : !std::isnan(o.frame_time) ? "--frame-time" : !o.compare.empty() ? "--compare"
                      : o.sto ? "--sto" : o.force ? "--force" : o.out != cli::CommonOptions{}.out ? "--out" : nullptr;
  if (given)
    throw InputError(std::string(function) + ": " + given + " is an option of the command line's pictures and files; the Python API draws "
                     "no pictures and writes no files (its results are arrays)");
}

/// The options of `hexo id` from its command-line arguments (throws InputError with CLI11's message).
cli::CommonOptions idOptions(const std::vector<std::string>& args) {
  cli::Command cmd;
  const std::string msg = cli::parseSubcommandOptions("id", args, cmd);
  if (!msg.empty()) throw InputError(msg);
  refuseFileOptions(cmd.id, "hexo");
  return cmd.id;
}

/// `hexo model` (apps/model_cmd.hpp): the model of stature and mass (NaN: not given) or of a subject
/// file, loaded; with `out`, also written there as the command line writes it (its printout returned).
py::tuple subjectModelPy(double height, double mass, const std::string& subject, const std::string& out, bool force,
                         const std::string& residuals_gait, const std::string& residuals_grf, const std::string& residuals_cycle) {
  cli::ModelCli m;
  m.height = height, m.mass = mass, m.subject = subject, m.out = out, m.force = force;
  m.residuals_gait = residuals_gait, m.residuals_grf = residuals_grf, m.residuals_cycle = residuals_cycle;
  std::string text;
  std::string path = out;
  if (out.empty())
    path = subject.empty() ? "hexo model --height " + fmt(height) + " --mass " + fmt(mass) : "hexo model --subject " + subject;
  PySystem sys;
  {
    py::gil_scoped_release nogil;
    const std::string urdf = cli::modelUrdf(m);
    if (!out.empty()) {
      std::ostringstream os;
      cli::runModel(m, os);
      text = os.str();
    }
    sys = PySystem{loadSystemFromString(urdf, path), path, urdf};
  }
  return py::make_tuple(std::move(sys), text);
}

PySystem loadSystemPy(const std::vector<std::string>& args) {
  const cli::CommonOptions o = idOptions(args);
  const std::string path = o.model.empty() ? defaultModelPath() : o.model;
  py::gil_scoped_release nogil;
  std::string urdf = readInputFile(path, "model file", 64u << 20);  // loadSystem's own limit
  System sys = loadSystemFromString(urdf, path);
  return PySystem{std::move(sys), path, std::move(urdf)};
}

Gait readGaitPy(const std::vector<std::string>& args) {
  const cli::CommonOptions o = idOptions(args);
  py::gil_scoped_release nogil;
  return cli::readGaitOf(o);
}

/// The same, with the model's own pelvis-to-hip offset when the arguments give none (<hexo:pelvis>).
Gait readGaitForPy(const PySystem& s, const std::vector<std::string>& args) {
  const cli::CommonOptions o = idOptions(args);
  py::gil_scoped_release nogil;
  return cli::readGaitOf(cli::withModelPelvis(o, s.sys));
}

/// A gait from arrays, through the CSV reader's checks: `header` names the columns of `values`
/// (time, then the angles with their unit suffix, optionally lumbar_* and base_x_m, base_y_m).
Gait gaitFromArrays(const std::vector<std::string>& header, const Eigen::Ref<const Eigen::MatrixXd>& values, const std::string& name) {
  if (static_cast<Eigen::Index>(header.size()) != values.cols())
    throw InputError(name + ": " + std::to_string(values.cols()) + " columns for " + std::to_string(header.size()) + " names");
  CsvTable t;
  t.source = name;
  t.header = header;
  t.rows.assign(static_cast<size_t>(values.rows()), std::vector<double>(header.size()));
  for (Eigen::Index i = 0; i < values.rows(); ++i)
    for (Eigen::Index c = 0; c < values.cols(); ++c) {
      const double v = values(i, c);
      if (!std::isfinite(v))
        throw InputError(name + ": row " + std::to_string(i + 1) + ", column '" + header[static_cast<size_t>(c)] + "': " + fmt(v) +
                         " is not a finite number");
      t.rows[static_cast<size_t>(i)][static_cast<size_t>(c)] = v;
    }
  return gaitFromCsv(t);
}

/// A result that is not one (cli::resultProblem): what `hexo id` ends with exit 3 for.
struct ComputationError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// `hexo id` on a model and a gait: the id.csv columns (names, values, the support text) and summary.json.
py::tuple inverseDynamicsPy(const PySystem& s, const Gait& gait, const std::vector<std::string>& args) {
  const cli::CommonOptions o = idOptions(args);
  IdTable table;
  std::string summary;
  {
    py::gil_scoped_release nogil;
    const auto t0 = std::chrono::steady_clock::now();
    const cli::Prepared p = cli::prepareRun(o, s.sys, gait, s.path);
    const cli::IdRows rows = cli::idRows(o, p);
    const IdResult r = inverseDynamics(p.sys, p.kin, p.id, p.grf.empty() ? nullptr : &p.grf);
    for (size_t k = 0; k < r.samples.size(); ++k)  // the command line's last check, over every sample
      if (const std::string bad = cli::resultProblem(p.sys, p.kin, k, r.samples[k], !p.grf.empty()); !bad.empty())
        throw ComputationError("hexo.inverse_dynamics(): the inverse dynamics gave an absurd result at sample " + std::to_string(k + 1) +
                               " (t = " + fmt(p.kin.t[k]) + " s): " + bad);
    table = idTable(p.sys, p.kin, r, rows.rows.first, rows.rows.last);
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    summary = cli::idSummary(o, p, r, rows, wall).dump();
  }
  return py::make_tuple(table.names, std::move(table.values), table.support, summary);
}

/// `hexo verify` on a model and a gait: verify.csv's text (empty if the reference failed at once) and summary.json.
py::tuple verifyPy(const PySystem& s, const Gait& gait, const std::vector<std::string>& args) {
  cli::Command cmd;
  const std::string msg = cli::parseSubcommandOptions("verify", args, cmd);
  if (!msg.empty()) throw InputError(msg);
  refuseFileOptions(cmd.verify, "hexo.verify()");
  const cli::CommonOptions& o = cmd.verify;
  const cli::VerifyCli& v = cmd.verify_only;
  std::string csv, summary;
  {
    py::gil_scoped_release nogil;
    const auto t0 = std::chrono::steady_clock::now();
    cli::Prepared p = cli::prepareRun(o, s.sys, gait, s.path);
    cli::prepareVerify(o, v, p);
    const VerifyOptions vo = cli::verifyOptions(o, v, p);
    const cli::VerifyRun run = cli::runVerification(v, p, vo);
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    summary = cli::verifySummary(o, v, p, vo, run, wall).dump();
    if (!run.result.t.empty()) csv = cli::verifyCsv(p.sys, run.result);
  }
  return py::make_tuple(csv, summary);
}

}  // namespace

PYBIND11_MODULE(_core, m) {
  m.doc() = "hexo's C++ library (see the hexo package for the API)";
  // bad input: a ValueError carrying the command line's message (the file, element, column or option)
  py::register_exception<InputError>(m, "InputError", PyExc_ValueError);
  // a result that is not one (non-finite, absurd, a failed motion fit): a RuntimeError with the reason
  py::register_exception<ComputationError>(m, "ComputationError", PyExc_RuntimeError);

  // a gait's arrays as NumPy copies that cannot be written: a write into a copy would change nothing, silently
  auto readOnly = [](const auto& matrix) {
    py::array a = py::cast(matrix);
    a.attr("setflags")(py::arg("write") = false);
    return a;
  };
  py::class_<PySystem>(m, "System", "A human and exoskeleton model (hexo.load_system)")
      .def_property_readonly("path", [](const PySystem& s) { return s.path; },
                             "the URDF it was loaded from, or the hexo model command that made it (height and mass, a subject file)")
      .def_property_readonly("human_mass_kg", [](const PySystem& s) { return s.sys.human.totalMass(); }, "the wearer's mass (kg)")
      .def_property_readonly("exo_mass_kg", [](const PySystem& s) { return s.sys.exo.totalMass(); }, "the exoskeleton's mass (kg)")
      .def_property_readonly("straps", [](const PySystem& s) {
        std::vector<std::string> n;
        for (const Strap& st : s.sys.straps) n.push_back(st.name);
        return n;
      }, "strap names")
      .def_property_readonly("has_torso", [](const PySystem& s) { return s.sys.torso.has_value(); },
                             "whether the wearer's torso sits on its own lumbar joint inside the upper body (<hexo:torso>)")
      .def("__repr__", [](const PySystem& s) { return "<hexo.System " + s.path + ">"; })
      // a pickle carries the URDF text, loaded again (and checked again) on unpickling: a System goes to
      // another process (multiprocessing) without the file it came from
      .def(py::pickle([](const PySystem& s) { return py::make_tuple(kPickleVersion, s.path, py::bytes(s.urdf)); },
                      [](const py::tuple& t) {
                        checkPickle(t, 3, "System");
                        std::string path = t[1].cast<std::string>(), urdf = t[2].cast<std::string>();
                        System sys = loadSystemFromString(urdf, path);
                        return PySystem{std::move(sys), std::move(path), std::move(urdf)};
                      }));

  py::class_<Gait>(m, "Gait", "Sampled joint angles of the wearer (hexo.read_gait, hexo.default_gait, hexo.gait_from_arrays)")
      .def_property_readonly("name", [](const Gait& g) { return g.name; }, "the recording's name (its file, or the arrays' name)")
      .def_property_readonly("time_s", [readOnly](const Gait& g) {
        return readOnly(Eigen::Map<const Eigen::VectorXd>(g.t.data(), static_cast<Eigen::Index>(g.t.size())).eval());
      }, "(n,) the samples' times (s); read-only")
      .def_property_readonly("angles_rad", [readOnly](const Gait& g) { return readOnly(g.angles); },
                             "(n, 7) radians: pitch, hip_r, knee_r, ankle_r, hip_l, knee_l, ankle_l (OpenSim's signs); read-only")
      .def_property_readonly("lumbar_rad", [readOnly](const Gait& g) {
        return readOnly(Eigen::Map<const Eigen::VectorXd>(g.lumbar.data(), static_cast<Eigen::Index>(g.lumbar.size())).eval());
      }, "(n,) or (0,): the torso's angle to the pelvis when recorded; read-only")
      .def_property_readonly("base_m", [readOnly](const Gait& g) { return readOnly(g.has_base ? g.base : Eigen::MatrixXd(0, 2)); },
                             "(n, 2) the measured hip-axis path, or (0, 2); read-only")
      .def_property_readonly("periodic", [](const Gait& g) { return g.periodic; }, "whether the gait is one periodic cycle (the default gait)")
      .def_property_readonly("period_s", [](const Gait& g) { return g.period; }, "a periodic gait's cycle time (s); 0 for a recording")
      .def("__len__", [](const Gait& g) { return g.t.size(); })
      .def("__repr__", [](const Gait& g) { return "<hexo.Gait " + g.name + ", " + std::to_string(g.t.size()) + " samples>"; })
      // every field, so that an unpickled gait gives the same results (its events and contacts included)
      .def(py::pickle(
          [](const Gait& g) {
            const GaitEvents& e = g.events;
            return py::make_tuple(kPickleVersion, g.name, g.t, g.angles, g.lumbar, g.periodic, g.period, g.has_events,
                                  py::make_tuple(e.hs_r, e.to_r, e.hs_l, e.to_l), g.contact, g.event_times.times,
                                  g.pelvis_translation, g.has_base, g.base);
          },
          [](const py::tuple& t) {
            checkPickle(t, 14, "Gait");
            Gait g;
            g.name = t[1].cast<std::string>();
            g.t = t[2].cast<std::vector<double>>();
            g.angles = t[3].cast<Eigen::MatrixXd>();
            g.lumbar = t[4].cast<std::vector<double>>();
            g.periodic = t[5].cast<bool>();
            g.period = t[6].cast<double>();
            g.has_events = t[7].cast<bool>();
            const auto e = t[8].cast<std::array<double, 4>>();
            g.events = GaitEvents{e[0], e[1], e[2], e[3]};
            g.contact = t[9].cast<std::vector<std::array<bool, 2>>>();
            g.event_times.times = t[10].cast<std::array<std::vector<double>, 4>>();
            g.pelvis_translation = t[11].cast<bool>();
            g.has_base = t[12].cast<bool>();
            g.base = t[13].cast<Eigen::MatrixXd>();
            const auto n = static_cast<Eigen::Index>(g.t.size());
            if (g.angles.rows() != n || g.angles.cols() != kNumAngles || (!g.lumbar.empty() && g.lumbar.size() != g.t.size()) ||
                (!g.contact.empty() && g.contact.size() != g.t.size()) || (g.has_base && (g.base.rows() != n || g.base.cols() != 2)))
              throw InputError("a pickled hexo.Gait whose arrays do not match its " + std::to_string(n) + " samples");
            return g;
          }));

  m.attr("angle_names") = std::vector<std::string>(kAngleNames.begin(), kAngleNames.end());
  m.def("load_system", &loadSystemPy, py::arg("args"));
  m.def("subject_model", &subjectModelPy, py::arg("height"), py::arg("mass"), py::arg("subject"), py::arg("out"), py::arg("force"),
        py::arg("residuals_gait") = "", py::arg("residuals_grf") = "", py::arg("residuals_cycle") = "all");
  m.def("read_gait", &readGaitPy, py::arg("args"));
  m.def("read_gait_for", &readGaitForPy, py::arg("system"), py::arg("args"));
  m.def("gait_from_arrays", &gaitFromArrays, py::arg("header"), py::arg("values"), py::arg("name"));
  m.def("inverse_dynamics", &inverseDynamicsPy, py::arg("system"), py::arg("gait"), py::arg("args"));
  m.def("verify", &verifyPy, py::arg("system"), py::arg("gait"), py::arg("args"));
}
