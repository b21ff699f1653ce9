"""hexo: dynamics of a person walking in a lower-limb exoskeleton, from Python.

The C++ library underneath; the options are those of ``hexo id`` (same names with ``_`` for ``-``,
same defaults, same checks and messages), and the results are the columns of ``id.csv`` as NumPy
arrays, units in the names. Bad input raises :class:`InputError`, a :class:`ValueError` with the
command line's message; a result that is not one (a non-finite or absurd value, a motion fit that
failed: what ``hexo id`` ends with exit 3) raises :class:`ComputationError`, a :class:`RuntimeError`
with the reason. See docs/python.md.
"""
from __future__ import annotations

import copyreg
import json
import os
from typing import Any, Iterable, Mapping

import numpy as np

from ._core import ComputationError, Gait, InputError, System, angle_names
from . import _core

try:  # the installed distribution's version (pyproject.toml)
    from importlib.metadata import PackageNotFoundError, version as _version

    __version__ = _version("hexo")
except PackageNotFoundError:  # run from a source tree without installing
    __version__ = "unknown"
InputError.__doc__ = "Bad input (a file, an element, a column, an option): the command line's exit code 2, with its message."
ComputationError.__doc__ = "A result that is not one (non-finite, absurd, a failed motion fit): the command line's exit code 3."


def _from_state(cls, state):
    """A System or Gait from its pickled state (the extension's __setstate__ checks it)."""
    obj = cls.__new__(cls)
    obj.__setstate__(state)
    return obj


# pickles of every protocol: the extension's own pickling needs protocol 2 or more (0 and 1 ended the
# interpreter), so both classes reduce to their state through a plain function
for _cls in (System, Gait):
    copyreg.pickle(_cls, lambda obj, _c=_cls: (_from_state, (_c, obj.__getstate__())))
del _cls

__all__ = ["__version__", "InputError", "ComputationError", "System", "Gait", "IdResult", "load_system", "write_model", "read_gait", "default_gait", "gait_from_arrays",
           "inverse_dynamics", "verify", "VerifyResult", "angle_names", "ID_OPTIONS", "VERIFY_OPTIONS", "GAIT_OPTIONS"]

_COMMON_OPTIONS = ("exo_delay", "strap_stiffness", "strap_damping", "split", "ds_horizontal", "pivot_height", "load_share",
                   "no_straps", "contact_height", "fit", "grf", "events", "input_cutoff", "cycle")
#: the options that are switches (True or False)
_FLAGS = ("no_straps", "solver_check", "id_no_straps", "ignore_pelvis_path")
#: the options whose values are text (choices, paths)
_TEXT_OPTIONS = ("split", "ds_horizontal", "load_share", "fit", "cycle", "exo_mode", "exo_load", "exo_feet", "replay", "replay_support",
                 "torques", "grf", "assist_profile", "wrong_mass_link", "angle_unit", "time_column", "events")
#: options given as KEY=VALUE lists (``assist="hip=0.3,knee=0.2"``), which also take a dict ({"hip": 0.3, "knee": 0.2})
_KEY_VALUE_OPTIONS = ("assist", "exo_link_mass", "strap_position")
#: keyword arguments of inverse_dynamics(): the options of ``hexo id`` that act on a model and gait already loaded
#: (with the exo modes and design parameters, docs/design_studies.md: exo_mode="passive", assist="hip=0.3,knee=0.2", exo_feet="own",
#: exo_mass_scale, exo_hip_offset=(x, y) and exo_knee_offset=(x, y) in mm, assist_profile="profile.csv", assist_scale,
#: exo_link_mass="thigh=1.5,shank=0.8" in kg, strap_position="thigh_r=150" in mm)
ID_OPTIONS = _COMMON_OPTIONS + ("exo_mode", "assist", "exo_load", "exo_feet", "exo_mass_scale", "exo_hip_offset", "exo_knee_offset",
                                "assist_profile", "assist_scale", "exo_link_mass", "strap_position")
#: keyword arguments of verify(): the options of ``hexo verify`` that act on a model and gait already loaded
VERIFY_OPTIONS = _COMMON_OPTIONS + ("torques", "rtol", "max_step", "replay", "support_omega", "replay_support", "solver_check", "max_steps",
                               "torque_scale", "wrong_mass_link", "wrong_mass_factor", "id_no_straps")
#: keyword arguments of read_gait(): the options of ``hexo id`` that act on reading a recording
GAIT_OPTIONS = ("pelvis_to_hip", "ignore_pelvis_path", "columns", "angle_unit", "time_column")
#: options of the command line that act on the pictures and files it writes, which the Python API does not
_FILE_OPTIONS = ("no_figures", "frame_time", "compare", "out", "force", "sto")

_PACKAGED_MODEL = os.path.join(os.path.dirname(__file__), "models", "human_exo.urdf")


def _number(v: Any, name: str = "") -> str:
    what = f"{name}: " if name else ""
    if isinstance(v, (bool, np.bool_)) or isinstance(v, (str, bytes)):
        raise InputError(f"{what}expected a number, got {v!r}")
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    try:
        return repr(float(v))  # shortest text that reads back as the same double
    except (TypeError, ValueError):
        raise InputError(f"{what}expected a number, got {v!r}") from None


def _events(value: Any) -> list[str]:
    """``events`` as ``--events`` specs: {"right_strike": [0.62, 1.85], "left_off": "13.77%", ...} or
    ["right_strike=0.62,1.85", ...] or one such string."""
    if isinstance(value, Mapping):
        specs = []
        for name, times in value.items():
            items = [times] if isinstance(times, (str, int, float, np.number)) else list(times)
            specs.append(f"{name}=" + ",".join(t if isinstance(t, str) else _number(t, f"events {name}") for t in items))
        return specs
    return [value] if isinstance(value, str) else [str(v) for v in value]


def _args(options: Mapping[str, Any], allowed: Iterable[str], function: str) -> list[str]:
    """Keyword arguments as the command line's arguments (``exo_delay=0.02`` -> ``--exo-delay 0.02``)."""
    allowed = tuple(allowed)
    args: list[str] = []
    for key, value in options.items():
        if key in _FILE_OPTIONS:
            raise InputError(f"{function}(): {key!r} is an option of the command line's pictures and files (hexo id writes them "
                             "into --out); the Python API draws no pictures and writes no files: its results are arrays to plot "
                             "(examples/opensim_comparison.py)")
        if key not in allowed:
            raise InputError(f"{function}(): unknown option {key!r}; expected one of {', '.join(allowed)}")
        flag = "--" + key.replace("_", "-")
        if value is None:
            continue  # the command line's default
        if key == "columns":  # {"knee_r": "-kneeFlexR"} or ["knee_r=-kneeFlexR"] or one "knee_r=-kneeFlexR"
            specs = [f"{a}={c}" for a, c in value.items()] if isinstance(value, Mapping) else [value] if isinstance(value, str) else list(value)
            for spec in specs:
                args += ["--column", str(spec)]
        elif key == "events":
            for spec in _events(value):
                args += ["--events", spec]
        elif key in _FLAGS:
            if not isinstance(value, (bool, np.bool_)):
                raise InputError(f"{function}(): {key}={value!r}; expected True or False")
            if value:
                args.append(flag)
        elif key in _KEY_VALUE_OPTIONS and isinstance(value, Mapping):
            args += [flag, ",".join(f"{k}={_number(v, f'{key} {k}')}" for k, v in value.items())]
        elif isinstance(value, (str, os.PathLike)) and not os.fspath(value):
            raise InputError(f"{function}(): {key} is empty; expected {'a path' if key in ('grf', 'assist_profile', 'torques') else 'a value'}")
        elif isinstance(value, (bool, np.bool_)):  # not a switch (those are above)
            raise InputError(f"{function}(): {key}={value!r}; expected a text value" if key in _TEXT_OPTIONS + _KEY_VALUE_OPTIONS
                             else f"{key}: expected a number, got {value!r}")
        elif isinstance(value, (str, os.PathLike)):
            args += [flag, os.fspath(value)]
        elif np.ndim(value) == 1:
            args.append(flag)
            args += [_number(v, key) for v in value]
        else:
            args += [flag, _number(value, key)]
    return args


def load_system(path: str | os.PathLike | None = None, *, height: float | None = None, mass: float | None = None,
                subject: str | os.PathLike | None = None, residuals=None, residuals_cycle: str = "all") -> System:
    """The model of a URDF with hexo's extensions; ``None``: the shipped models/human_exo.urdf.

    Or, instead of a path, a subject's model as ``hexo model`` makes it (docs/model.md), without a
    file: ``height`` (m) and ``mass`` (kg) scaled by Winter (2009), or ``subject``, a subject file;
    with it ``residuals=(gait, grf)``, a recording and its force plates that set the torso's centre of
    mass as OpenSim's residual reduction does (``--residuals-gait``, ``--residuals-grf``;
    ``residuals_cycle`` "all", "right" or "left").
    """
    if height is not None or mass is not None or subject is not None or residuals is not None:
        if path is not None:
            raise InputError("load_system(): give a path, or height and mass, or subject; not both")
        return _subject_model(height, mass, subject, "", False, residuals, residuals_cycle)[0]
    if path is not None and not os.fspath(path):
        raise InputError("load_system(): path is empty; expected a URDF file (None: the shipped model)")
    if path is None:
        path = _PACKAGED_MODEL if not os.environ.get("HEXO_MODEL_DIR") and os.path.exists(_PACKAGED_MODEL) else ""
    return _core.load_system(["--model", os.fspath(path)] if path else [])


def _subject_model(height, mass, subject, out, force, residuals=None, residuals_cycle="all"):
    h = float("nan") if height is None else float(_number(height, "height"))
    m = float("nan") if mass is None else float(_number(mass, "mass"))
    for name, v, unit in (("height", h, "m"), ("mass", m, "kg")):
        if (name == "height" and height is not None or name == "mass" and mass is not None) and not np.isfinite(v):
            raise InputError(f"{name}: {v} {unit}; expected a finite number")
    if subject is not None and (height is not None or mass is not None):
        raise InputError("--subject gives the whole wearer; give it without --height and --mass")
    if residuals is not None and (not isinstance(residuals, (tuple, list)) or len(residuals) != 2):
        raise InputError("residuals: expected (gait, grf), the recording and its force plates (--residuals-gait, --residuals-grf)")
    gait, grf = ("", "") if residuals is None else (os.fspath(residuals[0]), os.fspath(residuals[1]))
    for name, f in (("gait", gait), ("grf", grf)):
        if f and not os.path.isfile(f):
            raise InputError(f"--residuals-{name}: File does not exist: {f}")
    if residuals_cycle not in ("all", "right", "left"):
        raise InputError(f"--residuals-cycle: {residuals_cycle} not in {{all,right,left}}")
    return _core.subject_model(h, m, "" if subject is None else os.fspath(subject), os.fspath(out), bool(force), gait, grf,
                               residuals_cycle)


def write_model(out: str | os.PathLike, *, height: float | None = None, mass: float | None = None,
                subject: str | os.PathLike | None = None, force: bool = False, residuals=None,
                residuals_cycle: str = "all") -> System:
    """``hexo model``: writes the URDF of a subject's model to ``out`` (``height`` in m and ``mass`` in kg,
    Winter 2009; or ``subject``, a subject file, with ``residuals=(gait, grf)`` the torso's centre of mass
    set by their force plates, as load_system; ``force`` replaces an existing file) and returns it loaded."""
    if not os.fspath(out):
        raise InputError("write_model(): out is empty; expected the URDF file to write")
    return _subject_model(height, mass, subject, out, force, residuals, residuals_cycle)[0]


def read_gait(path: str | os.PathLike, pelvis_to_hip=None, columns=None, angle_unit=None, time_column=None,
              ignore_pelvis_path=False, system: System | None = None) -> Gait:
    """A recorded gait: an OpenSim motion file (.mot, .sto) or a hexo gait CSV, as ``hexo id --gait``.

    pelvis_to_hip: (x, y) m, the hip axis in the pelvis frame, for the base path of a motion file
    (a motion file with pelvis_tx/ty needs it, or ignore_pelvis_path=True, or a ``system`` whose model
    carries it, ``<hexo:pelvis>``: hexo model --subject from an .osim); columns: {angle: column} or ["angle=[-]column"], as ``--column``; angle_unit: "auto", "deg" or
    "rad"; time_column: the time column's name.
    """
    opts = dict(pelvis_to_hip=pelvis_to_hip, ignore_pelvis_path=ignore_pelvis_path, columns=columns, angle_unit=angle_unit,
                time_column=time_column)
    args = ["--gait", os.fspath(path)] + _args(opts, GAIT_OPTIONS, "read_gait")
    return _core.read_gait(args) if system is None else _core.read_gait_for(system, args)


def default_gait(samples: int = 1000) -> Gait:
    """The shipped default gait (one cycle of OpenSim's subject01), ``samples`` per cycle."""
    if isinstance(samples, (float, np.floating)) and float(samples).is_integer():
        samples = int(samples)  # 1e3, 100.0: a count written as a float
    return _core.read_gait(["--samples", _number(samples, "samples")])


def gait_from_arrays(time, angles, unit: str = "deg", lumbar=None, base=None, name: str = "arrays") -> Gait:
    """A gait from arrays: ``time`` (n,) s, strictly increasing; ``angles`` (n, 7) in ``unit`` ("deg"
    or "rad"), columns as :data:`angle_names` (pitch, hip_r, knee_r, ankle_r, hip_l, knee_l, ankle_l;
    OpenSim's signs); optionally ``lumbar`` (n,) in ``unit`` and ``base`` (n, 2) m, the hip axis's
    path. Checked as a gait CSV is (the messages name ``name``)."""
    if unit not in ("deg", "rad"):
        raise InputError(f"{name}: unit {unit!r}; expected 'deg' or 'rad'")
    t = np.asarray(time, dtype=float)
    a = np.asarray(angles, dtype=float)
    if t.ndim != 1:
        raise InputError(f"{name}: time has shape {t.shape}; expected (n,)")
    if a.shape != (t.size, 7):
        raise InputError(f"{name}: angles have shape {a.shape}; expected ({t.size}, 7), columns {', '.join(angle_names)}")
    header = ["time"] + [f"{n}_{unit}" for n in angle_names]
    cols = [t[:, None], a]
    if lumbar is not None:
        lum = np.asarray(lumbar, dtype=float)
        if lum.shape != t.shape:
            raise InputError(f"{name}: lumbar has shape {lum.shape}; expected ({t.size},)")
        header.append(f"lumbar_{unit}")
        cols.append(lum[:, None])
    if base is not None:
        b = np.asarray(base, dtype=float)
        if b.shape != (t.size, 2):
            raise InputError(f"{name}: base has shape {b.shape}; expected ({t.size}, 2), x and y in m")
        header += ["base_x_m", "base_y_m"]
        cols.append(b)
    return _core.gait_from_arrays(header, np.hstack(cols), name)


class IdResult(dict):
    """The columns of id.csv, name -> NumPy array (units in the names; ``support`` is text, the
    others float64), in id.csv's order; ``summary`` is summary.json as a dict."""

    summary: dict

    def to_pandas(self):
        """The same table as a pandas DataFrame (needs pandas)."""
        import pandas  # optional dependency

        return pandas.DataFrame(dict(self))


def inverse_dynamics(system: System, gait: Gait, **options) -> IdResult:
    """``hexo id`` on a model and a gait. Keyword arguments: :data:`ID_OPTIONS`, the options of
    ``hexo id`` with ``_`` for ``-`` and the same defaults (exo_delay=0.010 s, split="lever",
    ds_horizontal="pivot", load_share="none", no_straps=False, contact_height=0.010 m, fit="auto",
    input_cutoff="auto" (6 Hz for a recording, none for the default gait), cycle="all", grf=None: a path to an OpenSim _grf.mot, ...).
    With cycle="right"/"left" the rows are that cycle's, as in id.csv."""
    names, values, support, summary = _core.inverse_dynamics(system, gait, _args(options, ID_OPTIONS, "inverse_dynamics"))
    out = IdResult()
    for c, n in enumerate(names):
        out[n] = values[:, c]
        if c == 0:
            out["support"] = np.array(support, dtype=str)
    out.summary = json.loads(summary)
    return out


class VerifyResult(dict):
    """The columns of verify.csv, name -> float64 NumPy array (NaN where the CSV's cell is empty: the
    replay's columns after a failed replay); ``summary`` is summary.json as a dict."""

    summary: dict

    @property
    def within_paper_bands(self) -> bool:
        """Every hip and knee error of wearer and exo within the paper's bands (``summary["within_paper_bands"]``)."""
        return bool(self.summary["within_paper_bands"]) and not self.summary["partial"]

    @property
    def passed(self) -> bool:
        """The CLI's exit code 0: within the paper's bands, and of a reference that walks (the ground carries
        at least half the weight; ``summary["reference_walking"]``), and the run ended."""
        return self.within_paper_bands and bool(self.summary.get("reference_walking"))

    def to_pandas(self):
        """The same table as a pandas DataFrame (needs pandas)."""
        import pandas  # optional dependency

        return pandas.DataFrame(dict(self))


def verify(system: System, gait: Gait, **options) -> VerifyResult:
    """``hexo verify`` on a model and a gait: the inverse-dynamics torques replayed on the forward
    model (docs/verifier.md). Keyword arguments: :data:`VERIFY_OPTIONS`, the options of ``hexo
    verify`` with ``_`` for ``-`` and the same defaults (replay="both", rtol=1e-8, max_step=1e-3 s,
    solver_check=False, ...; the command line's default gait has 250 samples:
    ``hexo.default_gait(250)``). A simulation that fails returns what it has, with
    ``summary["partial"]`` true (the command line's exit code 3)."""
    text, summary = _core.verify(system, gait, _args(options, VERIFY_OPTIONS, "verify"))
    out = VerifyResult()
    lines = text.splitlines()
    if lines:
        names = lines[0].split(",")
        cells = [line.split(",") for line in lines[1:]]
        values = np.array([[float(c) if c else np.nan for c in row] for row in cells], dtype=float).reshape(len(cells), len(names))
        for c, n in enumerate(names):
            out[n] = values[:, c]
    out.summary = json.loads(summary)
    return out
