"""SCOLE co-simulation from Python.

    import scole
    m = scole.modes()                          # the model's frequencies (numpy arrays)
    sc = scole.Scenario.load("fig6_roll30_udc10")
    sc["controller.R"] = 0.05                  # any key, dotted (scenario_edit)
    res = scole.run(sc, steps=500)             # in process: record as numpy arrays, units
    res.record["energy_total"], res.record.units["energy_total"], res.digest, res.summary

    run = scole.DistributedRun(sc, domain=42)  # the `scole` program, one process per component
    run.start(); run.wait_registered(); run.swap("pd"); res = run.wait()

    scole.run_controller(MyLaw)                # a controller process whose law is Python
                                               # (MyLaw(design, settings).compute(k, y))

Bad input raises ValueError naming the file and key (the C++ messages, unchanged); a run that
fails raises RunError with the summary.
"""
import json as _json
import os as _os
import subprocess as _subprocess
import sys as _sys
import time as _time
import tomllib as _tomllib

import numpy as _np

from . import _paths

if "SCOLE_DATA_DIR" not in _os.environ and _os.path.isdir(_paths.DATA_DIR):
    _os.environ["SCOLE_DATA_DIR"] = _paths.DATA_DIR

from . import _scole  # noqa: E402  (after SCOLE_DATA_DIR: the C++ side reads it)

__version__ = _scole.version
__all__ = ["modes", "Modes", "Scenario", "run", "Result", "Record", "RunError",
           "DistributedRun", "run_controller", "controller_inputs", "project_law_commands",
           "load_record_csv", "bin_dir"]


def bin_dir():
    """The directory of the `scole` programs this package was built with."""
    return _os.environ.get("SCOLE_BIN_DIR", _paths.BIN_DIR)


class RunError(RuntimeError):
    """A run that ended with a failure (summary["failure"]) or a nonzero exit code."""

    def __init__(self, message, summary=None, returncode=None):
        super().__init__(message)
        self.summary = summary
        self.returncode = returncode


# --- modes -------------------------------------------------------------------------------

class Modes:
    """The free-free modes of a model: rigid_hz (6), elastic_hz, table1_hz (the paper's Table 1)
    and rel_err (elastic against Table 1), numpy arrays; `raw` is `scole modes --json`."""

    def __init__(self, raw):
        self.raw = raw
        self.model = raw.get("model")
        self.rigid_hz = _np.asarray(raw.get("rigid_hz", []), dtype=float)
        self.elastic_hz = _np.asarray(raw.get("elastic_hz", []), dtype=float)
        self.table1_hz = _np.asarray(raw.get("table1_hz", []), dtype=float)
        self.rel_err = _np.asarray(raw.get("rel_err", []), dtype=float)

    def __repr__(self):
        return "Modes(%s: %d elastic, first %s Hz)" % (
            self.model, len(self.elastic_hz), _np.array2string(self.elastic_hz[:5], precision=4))


def modes(model="", count=20):
    """The model's modes (`model`: a model file; empty: the shipped model)."""
    return Modes(_json.loads(_scole.modes_json(model, int(count))))


# --- scenarios ---------------------------------------------------------------------------

def _toml_value(v):
    """A Python value as a TOML value."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, _np.integer)):
        return str(int(v))
    if isinstance(v, (float, _np.floating)):
        f = float(v)
        if f != f:
            return "nan"
        if f in (float("inf"), float("-inf")):
            return "inf" if f > 0 else "-inf"
        return repr(f)
    if isinstance(v, str):
        return _json.dumps(v)  # a JSON string is a TOML basic string
    if isinstance(v, (list, tuple, _np.ndarray)):
        return "[" + ", ".join(_toml_value(x) for x in list(v)) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join("%s = %s" % (k, _toml_value(x)) for k, x in v.items()) + "}"
    raise TypeError("no TOML value for %r" % (v,))


class Scenario:
    """A scenario's text and the file it came from. `set` / `[]=` change any key (dotted:
    "controller.R", "scenario.seed", "actuator.0.limit" for the first [[actuator]]); the text is
    parsed and checked like a file by `check()` and by every run."""

    def __init__(self, text, path):
        self.text = text
        self.path = path

    @classmethod
    def load(cls, name_or_path=""):
        """A scenario by name (scenarios/) or path; empty: the default scenario."""
        path = _scole.resolve_scenario(name_or_path or _scole.default_scenario_name())
        try:
            with open(path, encoding="utf-8") as f:
                return cls(f.read(), path)
        except OSError as e:
            raise ValueError("%s: cannot read the scenario: %s" % (path, e.strerror)) from None

    @classmethod
    def from_text(cls, text, path="<text>.toml"):
        return cls(text, path)

    def copy(self):
        return Scenario(self.text, self.path)

    def set(self, key, value):
        """Sets `key` to a Python value (bool, int, float, str, list, dict); returns self."""
        self.text = _scole.set_key(self.text, key, _toml_value(value), self.path)
        return self

    def set_toml(self, key, value_toml):
        """Sets `key` to a value written as TOML ("0.05", '"shuttle"'); returns self."""
        self.text = _scole.set_key(self.text, key, value_toml, self.path)
        return self

    def get(self, key):
        """The value of `key` as a Python value (ValueError when absent)."""
        return _tomllib.loads("v = " + _scole.get_key(self.text, key, self.path))["v"]

    __getitem__ = get

    def __setitem__(self, key, value):
        self.set(key, value)

    def check(self):
        """Parses and validates; a dict of what it says (name, steps, dt_s, model_path,
        controllers, actuators). ValueError naming the file and key when it is not valid."""
        return _scole.check_scenario(self.text, self.path)

    @property
    def name(self):
        return self.check()["name"]

    def save(self, path):
        """Writes the text to `path`; a model path relative to the scenario's file is made
        absolute, so that the copy names the same model."""
        text = self.text
        try:
            model = self.get("scenario.model")
        except ValueError:
            model = ""
        if model and not _os.path.isabs(model):
            text = _scole.set_key(text, "scenario.model", _toml_value(self.check()["model_path"]),
                                  self.path)
        d = _os.path.dirname(_os.path.abspath(path))
        _os.makedirs(d, exist_ok=True)
        with open(path, "w", encoding="utf-8") as f:
            f.write(text)
        return path

    def __repr__(self):
        return "Scenario(%s)" % self.path


def _as_scenario(s):
    if isinstance(s, Scenario):
        return s
    return Scenario.load(s or "")


# --- records -----------------------------------------------------------------------------

class Record(dict):
    """A run's record: quantity name -> numpy array, one row per step (a quantity of one column
    is 1-D, one of several columns 2-D: steps x columns). Metadata: units[name] (a string, or a
    list, one per column), columns[name], description[name]."""

    def __init__(self, quantities, rows):
        super().__init__()
        self.units, self.columns, self.description = {}, {}, {}
        c = 0
        for q in quantities:
            n = len(q["columns"])
            a = _np.ascontiguousarray(rows[:, c:c + n])
            c += n
            name = q["name"]
            if n == 1 and q["columns"] == [name]:
                a = a[:, 0]
                self.units[name] = q["units"][0]
                if name == "step":
                    a = a.astype(_np.int64)
            else:
                self.units[name] = list(q["units"])
            self[name] = a
            self.columns[name] = list(q["columns"])
            self.description[name] = q["description"]

    @property
    def steps(self):
        return len(self["step"]) if "step" in self else 0

    def to_dataframe(self):
        """A pandas DataFrame, one column per record column ("cmd.shuttle_rx"), units in
        df.attrs["units"]. Needs pandas (Debian: python3-pandas)."""
        try:
            import pandas as pd
        except ImportError:
            raise ImportError("Record.to_dataframe needs pandas (Debian: python3-pandas)") from None
        cols, units = {}, {}
        for name, a in self.items():
            if a.ndim == 1:
                cols[name] = a
                units[name] = self.units[name]
            else:
                for i, c in enumerate(self.columns[name]):
                    cols[name + "." + c] = a[:, i]
                    units[name + "." + c] = self.units[name][i]
        df = pd.DataFrame(cols)
        df.attrs["units"] = units
        return df


class Result:
    """A finished run: summary (summary.json as a dict), digest, record and measurements
    (Record; None when the run kept no record in memory), out_dir (None: no files)."""

    def __init__(self, summary, record=None, measurements=None, out_dir=None):
        self.summary = summary
        self.digest = summary.get("digest")
        self.record = record
        self.measurements = measurements
        self.out_dir = out_dir

    @property
    def failure(self):
        return self.summary.get("failure")

    def __repr__(self):
        return "Result(%s steps, digest %s)" % (self.summary.get("steps"), self.digest)


def run(scenario="", steps=None, out_dir=None, record_dofs=False, record="csv", check=True,
        laws=None):
    """Runs a scenario (a Scenario, a name or a path) in this process, every component on the
    in-process bus (as `scole run --inprocess`). Returns a Result with the record as numpy
    arrays. out_dir: also write record.csv / record.h5 and summary.json there (record: "csv",
    "hdf5" or "both"). check: raise RunError when the run failed. laws: {controller name: a
    Python law (as for run_controller)} for the scenario's controllers of type "external", which
    then run in process too."""
    sc = _as_scenario(scenario)
    r = _scole.run_inprocess(sc.text, sc.path, int(steps) if steps else -1, out_dir or "",
                             bool(record_dofs), record, dict(laws or {}))
    summary = _json.loads(r["summary"])
    res = Result(summary, Record(r["quantities"], r["rows"]),
                 Record(r["measurement_quantities"], r["measurements"]), out_dir)
    if check and summary.get("failure"):
        raise RunError("run failed: %s" % (summary["failure"],), summary)
    return res


def load_record_csv(path):
    """record.csv (or measurements.csv) as a dict: column name (units in the name) -> array."""
    with open(path, encoding="utf-8") as f:
        header = f.readline().strip().split(",")
    data = _np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    return {h: data[:, i] for i, h in enumerate(header)}


# --- distributed runs --------------------------------------------------------------------

class DistributedRun:
    """A distributed run: the `scole run` program (one process per component over DDS) in a
    subprocess, with its run id, so that controllers can join it and `swap` can swap them in
    live. The scenario is written to out_dir/scenario.toml first (with any edits)."""

    def __init__(self, scenario="", out_dir=None, run_id=None, domain=None, steps=None,
                 dds="cyclone", record_dofs=False, extra_args=(), registry=None):
        self.scenario = _as_scenario(scenario)
        name = self.scenario.name
        self.run_id = run_id or "%s-py-%d-%d" % (name, _os.getpid(), int(_time.time() * 1000))
        self.out_dir = _os.path.abspath(out_dir or _os.path.join("out", name))
        self.domain, self.steps, self.dds = domain, steps, dds
        self.record_dofs = record_dofs
        self.extra_args = list(extra_args)
        # The user's private registry (SCOLE_RUN_REGISTRY, else the user's own folder: the
        # C++ side says which), where the run's entry is; scole makes it 0700.
        self.registry = registry or _scole.run_registry_dir()
        self.proc = None
        self.log_path = _os.path.join(self.out_dir, "scole-run.log")

    def _env(self):
        env = dict(_os.environ)
        env["SCOLE_RUN_REGISTRY"] = self.registry
        return env

    def command(self):
        path = _os.path.join(self.out_dir, "scenario.toml")
        cmd = [_os.path.join(bin_dir(), "scole"), "run", path, "--run-id", self.run_id,
               "--out", self.out_dir, "--no-plots", "--dds", self.dds]
        if self.domain is not None:
            cmd += ["--domain", str(self.domain)]
        if self.steps:
            cmd += ["--steps", str(int(self.steps))]
        if not self.record_dofs:
            cmd.append("--no-dofs")
        return cmd + self.extra_args

    def start(self):
        """Starts the run (returns at once); its output goes to out_dir/scole-run.log."""
        _os.makedirs(self.out_dir, exist_ok=True)
        self.scenario.save(_os.path.join(self.out_dir, "scenario.toml"))
        self._log = open(self.log_path, "w")
        self.proc = _subprocess.Popen(self.command(), stdout=self._log, stderr=_subprocess.STDOUT,
                                      env=self._env())
        return self

    def registry_entry(self):
        return _os.path.join(self.registry, self.run_id + ".json")

    def wait_registered(self, timeout_s=30.0):
        """Waits until the run's registry entry exists (others can join it by its id)."""
        deadline = _time.monotonic() + timeout_s
        while not _os.path.exists(self.registry_entry()):
            if self.proc.poll() is not None:
                raise RunError("the run ended before it registered (exit %d): see %s"
                               % (self.proc.returncode, self.log_path), None, self.proc.returncode)
            if _time.monotonic() > deadline:
                raise RunError("the run did not register in %g s: see %s" % (timeout_s, self.log_path))
            _time.sleep(0.05)  # polls for the file; nothing waits on this sleep but this loop
        return self.registry_entry()

    def swap(self, to, at_step=None, timeout_s=60.0):
        """`scole swap --run ID --to NAME`: the controller `to` takes over live. Returns the
        outcome (dict: state, step, from, to, reason); RunError when refused or unanswered."""
        cmd = [_os.path.join(bin_dir(), "scole"), "swap", "--run", self.run_id, "--to", to,
               "--json", "--timeout-s", str(timeout_s)]
        if at_step is not None:
            cmd += ["--at-step", str(int(at_step))]
        p = _subprocess.run(cmd, capture_output=True, text=True, env=self._env(),
                            timeout=timeout_s + 30)
        try:
            out = _json.loads(p.stdout) if p.stdout.strip() else {}
        except ValueError:
            out = {"raw": p.stdout}
        if p.returncode != 0:
            raise RunError("scole swap --to %s: exit %d: %s %s" % (to, p.returncode,
                                                                   p.stdout.strip(), p.stderr.strip()),
                           out, p.returncode)
        return out

    def wait(self, timeout_s=600.0, check=True):
        """Waits for the run to end; a Result from out_dir/summary.json (record from
        record.csv)."""
        try:
            rc = self.proc.wait(timeout=timeout_s)
        finally:
            if self.proc.poll() is None:
                self.proc.kill()
                self.proc.wait()
            self._log.close()
        summary_path = _os.path.join(self.out_dir, "summary.json")
        summary = {}
        if _os.path.exists(summary_path):
            with open(summary_path, encoding="utf-8") as f:
                summary = _json.load(f)
        if check and (rc != 0 or summary.get("failure")):
            raise RunError("scole run exited %d (failure %s): see %s"
                           % (rc, summary.get("failure"), self.log_path), summary, rc)
        rec = _os.path.join(self.out_dir, "record.csv")
        return Result(summary, load_record_csv(rec) if _os.path.exists(rec) else None,
                      None, self.out_dir)


# --- controllers written in Python -------------------------------------------------------

def controller_inputs(scenario, instance="controller"):
    """What the law of a controller instance ("controller", a [[controllers]] name, or
    "<controller>.<actuator>" for a per-node one) is built from, as its process gets it:
    {design, settings, sensors}; sensors: the instance's channels in a full measurement row
    (Result.measurements["y"])."""
    sc = _as_scenario(scenario)
    return _scole.instance_inputs(sc.text, sc.path, instance)


def project_law_commands(scenario, instance, Y, k0=0):
    """The commands the project's C++ law of `instance` gives for each full measurement row of
    Y (steps x channels, row i being step k0 + i): a Python law's commands can be compared
    with it."""
    sc = _as_scenario(scenario)
    return _scole.law_commands(sc.text, sc.path, instance, _np.ascontiguousarray(Y, dtype=float),
                               int(k0))


def run_controller(law, argv=None):
    """The main of a controller process whose law is Python: `law(design, settings)` (a class
    or any callable) is made once the design model has come from the plant, and its
    `compute(k, y)` gives the commands of step k (one per actuator the instance drives, in
    design["actuators"] order, a 1-D array) from the measurement y of step k (design["sensors"]
    order). The node is the project's controller node on the C++ node runtime (roster, shadow,
    retire, resend): it joins a run (--join RUN_ID --instance NAME, or the options the
    orchestrator passes when it starts it) and can be swapped in live. `design`: a dict of
    numpy arrays (omega_rad_s, X_sensor, MX_sensor, X_actuator, MX_actuator, M_actuator,
    m_sensor, m_actuator) and numbers (act_a_per_s, act_b, dt_s), sensors and actuators (lists
    of {name, dof, kind}); `settings`: the scenario's {type, numbers, words, key} of that
    controller. Returns the process exit code (0 finished, 1 error, 2 bad option)."""
    args = list(_sys.argv if argv is None else [_sys.argv[0]] + list(argv))
    return _scole.run_controller(law, args)
