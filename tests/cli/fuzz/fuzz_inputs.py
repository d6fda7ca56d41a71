#!/usr/bin/env python3
"""Seeded fuzzing of scole's inputs: every key of every shipped scenario and of the model file,
mutated by type, range, size and encoding, and the command-line options.

Each case runs `scole run --inprocess --steps 5` (scenarios, options) or `scole modes --model`
(model files) under a time limit and checks the documented contract:
  - the exit code is 0, 1, 2, 3 or 4 (no signal, no other code);
  - an exit 2 names the key (or option) that was changed;
  - no hang (a case over the time limit fails);
  - no NaN or inf in record.csv or summary.json.

  fuzz_inputs.py --scole build/bin/scole --data . [--cases N] [--seed S] [--workers W]

The runs use the shipped model at a coarse mesh (mast 5 elements, 2 per antenna tube; the
model cases mutate that copy): the same keys and checks, at about a tenth of the cost of the
converged mesh, whose eigen-analysis is most of a 5-step run. --mesh shipped keeps the shipped
mesh.

SCOLE_FUZZ_CASES overrides --cases (a longer run: SCOLE_FUZZ_CASES=20000). The cases are a
deterministic function of the seed; the same seed gives the same cases in the same order.
"""
import argparse
import json
import math
import os
import random
import shutil
import subprocess
import sys
import tempfile
import tomllib
from concurrent.futures import ThreadPoolExecutor

# ---- TOML writing (the subset the shipped files use, and the mutants) ------------------------


def toml_key(k):
    if k and all(c.isalnum() or c in "_-" for c in k) and k.isascii():
        return k
    return toml_str(k)


def toml_str(s):
    out = '"'
    for ch in s:
        o = ord(ch)
        if ch == '"':
            out += '\\"'
        elif ch == "\\":
            out += "\\\\"
        elif o < 0x20 or o == 0x7F:
            out += "\\u%04x" % o
        else:
            out += ch
    return out + '"'


def toml_value(v):
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(v, str):
        return toml_str(v)
    if isinstance(v, list):
        return "[" + ", ".join(toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(toml_key(k) + " = " + toml_value(x) for k, x in v.items()) + "}"
    raise TypeError(type(v))


def is_table_array(v):
    return isinstance(v, list) and v and all(isinstance(x, dict) for x in v)


def dump_toml(doc):
    lines = []

    def table(path, t, header):
        scalars = [(k, v) for k, v in t.items() if not isinstance(v, dict) and not is_table_array(v)]
        if header:
            lines.append(header)
        for k, v in scalars:
            lines.append(toml_key(k) + " = " + toml_value(v))
        for k, v in t.items():
            p = path + [toml_key(k)]
            if isinstance(v, dict):
                table(p, v, "[" + ".".join(p) + "]")
            elif is_table_array(v):
                for e in v:
                    table(p, e, "[[" + ".".join(p) + "]]")

    table([], doc, None)
    return "\n".join(lines) + "\n"


# ---- Mutations ---------------------------------------------------------------------------------

BIG_INTS = [0, -1, 1, 2**31 - 1, 2**31, 2**32, 2**32 + 15, 2**63 - 1, -(2**63), 10**12]
FLOATS = [0.0, -0.0, -1.0, 1.5, 1e308, -1e308, 1e-308, 5e-324, float("nan"), float("inf"),
          float("-inf"), 1e200, 2.0]
STRINGS = ["", "x", "5", "none", "../x", "a/b", "a\u0000b", "a,b", "a\nb", "\u00e9t\u00e9",
           "\U0001F680", ".hidden", "x" * 5000, "-", "NaN"]


def leaves(doc):
    """(path, key-name-in-messages, container, key) of every value, tables included."""
    out = []

    def walk(t, names, shown):
        for k, v in t.items():
            name = shown + ("." if shown else "") + k
            if isinstance(v, dict):
                out.append((names + [k], name, t, k))
                walk(v, names + [k], name)
            elif is_table_array(v):
                out.append((names + [k], name, t, k))
                for i, e in enumerate(v):
                    walk(e, names + [k, i], "%s[%d]" % (name, i))
            else:
                out.append((names + [k], name, t, k))

    walk(doc, [], "")
    return out


def mutant_values(rng, v):
    """Values of another type, out of range, large, or oddly encoded, for a value v."""
    cands = []
    cands += [rng.choice(STRINGS), rng.choice(BIG_INTS), rng.choice(FLOATS), True, [1, 2], {}]
    if isinstance(v, bool):
        cands += [0, 1, "true"]
    elif isinstance(v, int):
        cands += BIG_INTS + [v * 1000, -v, float(v), v + 0.5]
    elif isinstance(v, float):
        cands += FLOATS + [v * 1e6, -v, v * 1e-9, int(v) if math.isfinite(v) else 0]
    elif isinstance(v, str):
        cands += STRINGS + [v + "x", v.upper(), v + "\u0000", " " + v]
    elif isinstance(v, list):
        cands += [[], [0, 0, 0], [1e200, 0, 0], [float("nan")] * len(v) or [1],
                  ["a"] * max(1, len(v)), v * 300, v[:-1] if v else [1]]
    return cands


def mutate(rng, doc, pick=None):
    """A deep copy of doc with one change (to its value number `pick`, else one drawn);
    returns (doc, key name, description)."""
    d = json.loads(json.dumps(doc, allow_nan=True))
    lv = leaves(d)
    path, name, cont, key = lv[pick % len(lv)] if pick is not None else rng.choice(lv)
    kind = rng.random()
    if kind < 0.08:
        del cont[key]
        return d, name, "deleted"
    if kind < 0.16:
        # An unknown key beside it (in the same table).
        extra = rng.choice(["R2", "bogus", "x y", "type_", "\u00e9", "a\u0000"])
        if extra not in cont:
            cont[extra] = rng.choice([1, "x", 2.5, True])
            parent = name.rsplit(".", 1)[0] if "." in name else ""
            return d, (parent + "." if parent else "") + extra, "unknown key"
    v = cont[key]
    if isinstance(v, dict) or is_table_array(v):
        cont[key] = rng.choice([1, "x", [1], True])
        return d, name, "table replaced"
    new = rng.choice(mutant_values(rng, v))
    cont[key] = new
    return d, name, "value %r" % (new if not isinstance(new, str) or len(new) < 40 else new[:40] + "...")


# ---- Checks ------------------------------------------------------------------------------------

OK_CODES = {0, 1, 2, 3, 4}


def names_key(stderr, key):
    """Whether an error message names the key: its full path, or its last part in a quoted key
    path with its table's name."""
    text = stderr
    k = key.encode("unicode_escape").decode().replace("\\x00", "\\x00")
    if key in text or k in text:
        return True
    printable = "".join(c if 0x20 <= ord(c) < 0x7F else "\\x%02x" % ord(c) for c in key)
    if printable in text:
        return True
    leaf = key.rsplit(".", 1)[-1].split("[")[0]
    top = key.split(".")[0].split("[")[0]
    return leaf in text and top in text


def check_outputs(out_dir):
    rec = os.path.join(out_dir, "record.csv")
    if os.path.exists(rec):
        with open(rec) as f:
            header = f.readline().split(",")
            for n, line in enumerate(f, 2):
                fields = line.rstrip("\n").split(",")
                if len(fields) != len(header):
                    return "record.csv line %d has %d fields, not %d" % (n, len(fields), len(header))
                for x in fields:
                    if not math.isfinite(float(x)):
                        return "record.csv line %d holds %s" % (n, x)
    summ = os.path.join(out_dir, "summary.json")
    if os.path.exists(summ):
        def no_constant(c):
            raise ValueError("summary.json holds " + c)

        with open(summ) as f:
            try:
                j = json.load(f, parse_constant=no_constant)
            except ValueError as e:
                return str(e)
        for k in ("final_energy", "peak_energy", "effort", "effort_total", "energy_integral"):
            if j.get(k) is None:
                return "summary.json: %s is null (NaN)" % k
    return None


def run_case(case, scole, timeout, env):
    work = tempfile.mkdtemp(prefix="scole-fuzz-")
    try:
        args = [a.replace("{work}", work) for a in case["args"]]
        for fname, text in case.get("files", {}).items():
            with open(os.path.join(work, fname), "w", encoding="utf-8", errors="surrogatepass") as f:
                f.write(text)
        try:
            p = subprocess.run([scole] + args, cwd=work, env=env, capture_output=True,
                               timeout=timeout, stdin=subprocess.DEVNULL)
        except subprocess.TimeoutExpired:
            return "timed out after %g s" % timeout
        err = p.stderr.decode("utf-8", "replace") + p.stdout.decode("utf-8", "replace")
        if p.returncode < 0:
            return "killed by signal %d: %s" % (-p.returncode, err[-400:])
        if p.returncode not in OK_CODES:
            return "exit code %d: %s" % (p.returncode, err[-400:])
        key = case.get("key")
        key = key.replace("{work}", work) if key else key
        if p.returncode == 2 and key and not names_key(err, key):
            return "exit 2 without naming %r: %s" % (key, err[-400:])
        bad = check_outputs(os.path.join(work, "out"))
        if bad:
            return bad
        return None
    finally:
        shutil.rmtree(work, ignore_errors=True)


# ---- Cases -------------------------------------------------------------------------------------


def run_steps(doc):
    """5 steps, or enough to pass the scenario's last scheduled swap."""
    last = max([w.get("step", 0) for w in doc.get("swap", [])] + [0])
    return str(max(5, last + 2))


def scenario_cases(rng, scenarios, model_path, n):
    out = []
    # Every value of every scenario once, then values drawn at random.
    every = [(name, i) for name in sorted(scenarios) for i in range(len(leaves(scenarios[name])))]
    rng.shuffle(every)
    names = sorted(scenarios)
    for i in range(n):
        name, pick = every[i] if i < len(every) else (names[i % len(names)], None)
        doc = scenarios[name]
        d, key, what = mutate(rng, doc, pick)
        # The shipped model, wherever the mutant is written.
        sc = d.get("scenario")
        if isinstance(sc, dict) and sc.get("model") == doc["scenario"].get("model") and "model" in doc["scenario"]:
            sc["model"] = os.path.join(os.path.dirname(model_path), doc["scenario"]["model"].split("/")[-1])
        try:
            text = dump_toml(d)
        except (TypeError, ValueError):
            continue
        out.append({"what": "%s: %s %s" % (name, key, what), "key": key,
                    "files": {"s.toml": text},
                    "args": ["run", "{work}/s.toml", "--inprocess", "--steps", run_steps(doc), "--no-plots",
                             "--out", "{work}/out"]})
    return out


def model_cases(rng, model, n):
    out = []
    n_values = len(leaves(model))
    for i in range(n):
        d, key, what = mutate(rng, model, i if i < n_values else None)
        text = dump_toml(d)
        out.append({"what": "model: %s %s" % (key, what), "key": key, "files": {"m.toml": text},
                    "args": ["modes", "--model", "{work}/m.toml", "--json"]})
    return out


def cli_cases(rng, n):
    base = ["run", "fig5_roll30_none", "--inprocess", "--no-plots", "--out", "{work}/out"]
    opts = [
        ("--steps", ["5", "0", "-1", "abc", "1e3", "99999999999", "20000000", "", "5.5"]),
        ("--step-deadline-s", ["nan", "inf", "-1", "0", "1", "x"]),
        ("--grant-window", ["0", "1", "-5", "x", "99999999999"]),
        ("--run-id", ["../../x", "ok"]),
        ("--dds-profile", ["bogus"]),
        ("--dds", ["bogus", "cyclone"]),
        ("--domain", ["-5", "999", "x", "240"]),
        ("--record-batch-us", ["-1", "x", "5"]),
        ("--pin-chain", ["-1", "x", "99999", "0", "1023", ""]),
        ("--bogus-option", ["1"]),
    ]
    fixed = [
        (["modes", "--count", "0"], "--count"), (["modes", "--count", "x"], "--count"),
        (["modes", "--model", "/dev/zero"], "/dev/zero"), (["modes", "--model", "/nonexistent"], "/nonexistent"),
        (["modes", "--model", "{work}"], "{work}"), (["run", "/dev/null", "--inprocess", "--steps", "5"], "/dev/null"),
        (["run", "no_such_scenario", "--inprocess"], "no_such_scenario"), (["bogus"], "bogus"),
        (["plot", "{work}"], "{work}"), ([], None), (["run", "--help"], None),
        (["swap", "--to", "x", "--timeout-s", "nan"], "--timeout-s"),
        (["swap", "--to", "x", "--at-step", "-5"], "--at-step"),
        (["swap", "--to", "x", "--domain", "999"], "--domain"), (["swap"], "--to"),
        (["calibrate", "--out", "{work}/c.toml", "--max-iter", "0"], "--max-iter"),
        (["calibrate", "--model", "/dev/zero", "--out", "{work}/c.toml"], "/dev/zero"),
        (["calibrate"], "--out"), (["bench", "--steps", "1"], "--steps"),
        (["bench", "--domain", "999"], "--domain"), (["bench", "--pin-chain", "-1"], "--pin-chain"), (["plot", "{work}/nonexistent"], "{work}/nonexistent"),
        (["modes", "--count", "100001"], "--count"), (["modes", "--json", "--count", "3"], None),
        (["run", "fig5_roll30_none", "--inprocess", "--steps", "5", "--out", "/dev/null/x"], None),
        (["run", "fig5_roll30_none", "--inprocess", "--steps", "5", "--no-dofs", "--no-plots",
          "--out", "{work}/out"], None),
        (["run", "fig5_roll30_none", "--inprocess", "--steps", "20000000"], "--allow-long"),
        (["paper", "--out", "/dev/null/x", "--bogus"], "--bogus"),
    ]
    out = []
    for args, key in fixed:
        out.append({"what": "cli: " + " ".join(args), "key": key, "args": args})
    for _ in range(max(0, n - len(fixed))):
        opt, vals = rng.choice(opts)
        v = rng.choice(vals)
        args = base + [opt, v] if not (opt == "--steps" and v in ("5",)) else base + [opt, v]
        if opt != "--steps":
            args += ["--steps", "5"]
        out.append({"what": "cli: %s %s" % (opt, v), "key": opt, "args": args})
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--scole", required=True)
    ap.add_argument("--data", required=True, help="the source tree (scenarios/, models/)")
    ap.add_argument("--cases", type=int, default=2000)
    ap.add_argument("--seed", type=int, default=16)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--timeout", type=float, default=30)
    ap.add_argument("--mesh", choices=["coarse", "shipped"], default="coarse")
    a = ap.parse_args()
    n = int(os.environ.get("SCOLE_FUZZ_CASES", a.cases))
    rng = random.Random(a.seed)
    scole = os.path.abspath(a.scole)
    data = os.path.abspath(a.data)
    model_path = os.path.join(data, "models", "scole.toml")
    scenarios = {}
    for f in sorted(os.listdir(os.path.join(data, "scenarios"))):
        if f.endswith(".toml"):
            with open(os.path.join(data, "scenarios", f), "rb") as fh:
                scenarios[f[:-5]] = tomllib.load(fh)
    with open(model_path, "rb") as fh:
        model = tomllib.load(fh)
    reg = tempfile.mkdtemp(prefix="scole-fuzz-reg-")
    env = dict(os.environ, SCOLE_DATA_DIR=data, SCOLE_RUN_REGISTRY=reg)
    if a.mesh == "coarse":
        model["mast"]["elements"] = 5
        model["antenna"]["elements_per_tube"] = 2
        model_path = os.path.join(reg, "scole.toml")
        with open(model_path, "w", encoding="utf-8") as fh:
            fh.write(dump_toml(model))
        env["SCOLE_MODEL"] = model_path
    n_model = n // 5
    n_cli = max(40, n // 25)
    cases = scenario_cases(rng, scenarios, model_path, n - n_model - n_cli)
    cases += model_cases(rng, model, n_model)
    cases += cli_cases(rng, n_cli)
    failures = []
    codes = {}
    with ThreadPoolExecutor(max_workers=a.workers) as ex:
        for case, bad in zip(cases, ex.map(lambda c: run_case(c, scole, a.timeout, env), cases)):
            if bad:
                failures.append((case["what"], bad))
    shutil.rmtree(reg, ignore_errors=True)
    n_values = sum(len(leaves(d)) for d in scenarios.values()) + len(leaves(model))
    each = n - n_model - n_cli >= n_values - len(leaves(model)) and n_model >= len(leaves(model))
    print("fuzz: %d cases (%d values of %d scenarios and the model%s), seed %d, %d failures" %
          (len(cases), n_values, len(scenarios), ", each changed at least once" if each else "",
           a.seed, len(failures)))
    for what, bad in failures[:50]:
        print("FAIL %s\n     %s" % (what.encode("unicode_escape").decode()[:200], bad.strip()[:600]))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
