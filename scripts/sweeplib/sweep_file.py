"""The sweep file (docs/sweeps.md): read it strictly into a `Sweep`.

Every key is checked; unknown keys, wrong types and out-of-range values are errors that name
FILE:LINE:COLUMN and the key path, before anything runs.
"""
import math
import os
import re
from dataclasses import dataclass, field

from .yaml_marks import MarkedDocument, SweepError, join_path

SCHEMA_VERSION = 1

# Columns every summary row has (summary.py); parameter and metric names must not take them.
RESERVED_COLUMNS = ("variant", "status", "exit_code", "iterations", "objective", "constraint_inf",
                    "constraint_inf_relative", "solver_status", "solver_seconds", "wall_time", "worker", "attempts")

NAME_RE = re.compile(r"^[A-Za-z][A-Za-z0-9_]*$")
SWEEP_NAME_RE = re.compile(r"^[A-Za-z0-9_][A-Za-z0-9_.-]*$")


@dataclass
class Parameter:
    name: str
    keys: list            # task key paths that all receive the value
    kind: str             # "values", "grid" or "random"
    values: list = None   # for values and grid: the expanded list
    low: float = None     # for random
    high: float = None
    scale: str = "linear"  # for grid and random: linear or log
    path: str = ""        # its key path in the sweep file, for error messages


@dataclass
class Metric:
    name: str
    file: str             # a JSON file in the variant's folder, default result.json
    path: list            # keys and (possibly negative) list indices
    text: str             # as written


@dataclass
class LocalOptions:
    workers: object = "auto"   # int or "auto" (one per visible GPU, else one per core)
    threads: object = "auto"   # solver threads per variant; "auto" = cores / workers
    device: str = "auto"       # auto: GPU workers when GPUs are visible; cpu: never
    retries: int = 1           # extra attempts of a variant that failed on a GPU, each on another GPU
    gpu_failure_limit: int = 2  # consecutive failures after which a GPU worker is retired


@dataclass
class SlurmOptions:
    partition: str = None
    time: str = None
    mem: str = None
    cpus_per_task: int = 1
    gpus: int = 0
    chunk: int = 1
    max_parallel: int = 0
    account: str = None
    qos: str = None
    constraint: str = None
    extra_args: list = field(default_factory=list)


@dataclass
class Sweep:
    file: str
    name: str
    description: str
    base: str                     # absolute path of the base task
    fixed: list                   # (key, value) applied to every variant before the parameters
    parameters: list
    samples: int
    seed: int
    metrics: list
    output: str                   # absolute path
    local: LocalOptions
    slurm: SlurmOptions
    doc: MarkedDocument = None


class _Reader:
    """Typed access to the document's values with errors at the right place."""

    def __init__(self, doc):
        self.doc = doc

    def err(self, path, message, at_key=False):
        return self.doc.error(path, message, at_key)

    def mapping(self, value, path, allowed, required=()):
        if not isinstance(value, dict):
            raise self.err(path, f"expected a mapping, got {_describe(value)}")
        for k in value:
            if str(k) not in allowed:
                raise self.err(join_path(path, k), f"unknown key '{k}'{_in(path)}; allowed keys: {', '.join(allowed)}",
                               at_key=True)
        for k in required:
            if k not in value:
                raise self.err(path, f"missing required key '{k}'{_in(path)}")
        return value

    def number(self, value, path, minimum=None, exclusive=False):
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise self.err(path, f"expected a number, got {_describe(value)}")
        if not math.isfinite(value):
            raise self.err(path, f"expected a finite number, got {value}")
        if minimum is not None and (value <= minimum if exclusive else value < minimum):
            raise self.err(path, f"must be {'>' if exclusive else '>='} {minimum}, got {value}")
        return float(value)

    def integer(self, value, path, minimum=None):
        if isinstance(value, bool) or not isinstance(value, (int, float)) or \
                (isinstance(value, float) and (not math.isfinite(value) or value != int(value))):
            raise self.err(path, f"expected an integer, got {_describe(value)}")
        value = int(value)
        if minimum is not None and value < minimum:
            raise self.err(path, f"must be >= {minimum}, got {value}")
        return value

    def string(self, value, path):
        if not isinstance(value, str) or not value:
            raise self.err(path, f"expected a non-empty string, got {_describe(value)}")
        return value

    def choice(self, value, path, choices):
        if value not in choices:
            raise self.err(path, f"expected one of {', '.join(choices)}, got {_describe(value)}")
        return value


def _describe(value):
    if value is None:
        return "nothing (null)"
    if isinstance(value, bool):
        return f"the bool {str(value).lower()}"
    if isinstance(value, dict):
        return "a mapping"
    if isinstance(value, list):
        return "a list"
    if isinstance(value, str):
        return f"the string '{value}'"
    return f"'{value}'"


def _in(path):
    return f" in '{path}'" if path else ""


def check_task_key(r, key, path):
    """A task key path as `trajopt run --set` takes it: dot-separated non-empty parts."""
    if not isinstance(key, str) or not key:
        raise r.err(path, f"expected a task key path (e.g. environment.contact.friction), got {_describe(key)}")
    if any(not part or re.search(r"[\s=]", part) for part in key.split(".")):
        raise r.err(path, f"'{key}' is not a task key path: dot-separated names and list indices, no spaces or '='")
    return key


def _rounded(v):
    """Grid points to 12 significant digits, so that 0.2 + 2 * 0.2 is 0.6 and not 0.6000000000000001."""
    return float(f"{v:.12g}")


def _read_grid(r, g, path):
    r.mapping(g, path, ("start", "stop", "num", "step", "scale"), required=("start", "stop"))
    start = r.number(g["start"], join_path(path, "start"))
    stop = r.number(g["stop"], join_path(path, "stop"))
    scale = r.choice(g.get("scale", "linear"), join_path(path, "scale"), ("linear", "log"))
    if ("num" in g) == ("step" in g):
        raise r.err(path, "give exactly one of 'num' (number of points, ends included) and 'step'")
    if scale == "log" and (start <= 0 or stop <= 0):
        raise r.err(path, f"a log grid needs start > 0 and stop > 0, got {start} and {stop}")
    if "num" in g:
        num = r.integer(g["num"], join_path(path, "num"), minimum=1)
        if num == 1:
            return [start]
        if scale == "log":
            a, b = math.log(start), math.log(stop)
            return [start] + [_rounded(math.exp(a + (b - a) * i / (num - 1))) for i in range(1, num - 1)] + [stop]
        return [start] + [_rounded(start + (stop - start) * i / (num - 1)) for i in range(1, num - 1)] + [stop]
    step = r.number(g["step"], join_path(path, "step"))
    if scale == "log":
        if step <= 1 if stop >= start else step >= 1:
            raise r.err(join_path(path, "step"), f"a log grid's step is a factor that leads from start to stop, got {step}")
        n = math.floor(math.log(stop / start) / math.log(step) + 1e-9)
        values = [_rounded(start * step ** i) for i in range(n + 1)]
    else:
        if step == 0 or (stop - start) * step < 0:
            raise r.err(join_path(path, "step"), f"the step {step} does not lead from {start} to {stop}")
        n = math.floor((stop - start) / step + 1e-9)
        values = [_rounded(start + step * i) for i in range(n + 1)]
    if len(values) > 100000:
        raise r.err(path, f"{len(values)} grid points: more than 100000")
    return values


def _read_parameter(r, name, spec, path):
    if not NAME_RE.match(str(name)):
        raise r.err(path, f"parameter name '{name}' must be a letter followed by letters, digits or '_'", at_key=True)
    if name in RESERVED_COLUMNS:
        raise r.err(path, f"'{name}' is a summary column name; reserved: {', '.join(RESERVED_COLUMNS)}", at_key=True)
    r.mapping(spec, path, ("key", "values", "grid", "random"), required=("key",))
    keys = spec["key"]
    if isinstance(keys, list):
        if not keys:
            raise r.err(join_path(path, "key"), "the list of task keys is empty")
        keys = [check_task_key(r, k, join_path(join_path(path, "key"), i)) for i, k in enumerate(keys)]
    else:
        keys = [check_task_key(r, keys, join_path(path, "key"))]
    kinds = [k for k in ("values", "grid", "random") if k in spec]
    if len(kinds) != 1:
        raise r.err(path, "give exactly one of 'values' (a list), 'grid' (start, stop, num or step) "
                          f"and 'random' (low, high){'; got ' + ', '.join(kinds) if kinds else ''}")
    kind = kinds[0]
    p = Parameter(name=name, keys=keys, kind=kind, path=path)
    sub = join_path(path, kind)
    if kind == "values":
        vals = spec["values"]
        if not isinstance(vals, list) or not vals:
            raise r.err(sub, f"expected a non-empty list of values, got {_describe(vals)}")
        for i, v in enumerate(vals):
            check_value(r, v, join_path(sub, i))
        p.values = vals
    elif kind == "grid":
        p.values = _read_grid(r, spec["grid"], sub)
    else:
        g = r.mapping(spec["random"], sub, ("low", "high", "scale"), required=("low", "high"))
        p.low = r.number(g["low"], join_path(sub, "low"))
        p.high = r.number(g["high"], join_path(sub, "high"))
        p.scale = r.choice(g.get("scale", "linear"), join_path(sub, "scale"), ("linear", "log"))
        if p.high < p.low:
            raise r.err(join_path(sub, "high"), f"must be >= low ({p.low}), got {p.high}")
        if p.scale == "log" and p.low <= 0:
            raise r.err(join_path(sub, "low"), f"a log-uniform distribution needs low > 0, got {p.low}")
    return p


def check_value(r, v, path):
    """A value that can be written as a `--set` value: numbers, bools, strings, lists and mappings of them."""
    if v is None:
        raise r.err(path, "a value must not be null")
    if isinstance(v, float) and not math.isfinite(v):
        raise r.err(path, f"a value must be finite, got {v}")
    if isinstance(v, list):
        for i, x in enumerate(v):
            check_value(r, x, join_path(path, i))
    elif isinstance(v, dict):
        for k, x in v.items():
            check_value(r, x, join_path(path, k))
    elif not isinstance(v, (int, float, str, bool)):
        raise r.err(path, f"unsupported value {_describe(v)}")
    return v


def parse_metric_path(text):
    """`[FILE:]a.b.-1.c` -> (file, [keys]); list indices are ints (negative from the end)."""
    file, _, path = text.rpartition(":") if ":" in text else ("result.json", "", text)
    parts = path.split(".") if path else []
    if not file or "/" in file or any(not p for p in parts) or not parts:
        return None
    return file, [int(p) if re.fullmatch(r"-?\d+", p) else p for p in parts]


def _read_metric(r, name, text, path):
    if not NAME_RE.match(str(name)):
        raise r.err(path, f"metric name '{name}' must be a letter followed by letters, digits or '_'", at_key=True)
    if name in RESERVED_COLUMNS:
        raise r.err(path, f"'{name}' is a summary column name; reserved: {', '.join(RESERVED_COLUMNS)}", at_key=True)
    if not isinstance(text, str):
        raise r.err(path, f"expected a field path such as solver.terms.torque or frames.-1.x.0, got {_describe(text)}")
    parsed = parse_metric_path(text)
    if parsed is None:
        raise r.err(path, f"'{text}' is not a field path: [FILE:]key.key.index (e.g. solver.terms.torque, "
                          "frames.-1.x.0, validity.json:max_penetration)")
    return Metric(name=name, file=parsed[0], path=parsed[1], text=text)


def read_sweep(file):
    """Read and check a sweep file; raises SweepError naming file, line, column and key."""
    try:
        with open(file, encoding="utf-8") as f:
            text = f.read()
    except OSError as e:
        raise SweepError(f"cannot read the sweep file: {e.strerror}", file) from None
    doc = MarkedDocument(file, text)
    r = _Reader(doc)
    top = r.mapping(doc.value, "", ("schema_version", "name", "description", "base", "set", "parameters", "samples",
                                    "seed", "metrics", "output", "local", "slurm"),
                    required=("schema_version", "base"))
    version = r.integer(top["schema_version"], "schema_version")
    if version != SCHEMA_VERSION:
        raise r.err("schema_version", f"unsupported sweep schema version {version}; this scripts/sweep reads {SCHEMA_VERSION}")
    folder = os.path.dirname(os.path.abspath(file))

    stem = re.sub(r"[^A-Za-z0-9_.-]", "_", os.path.splitext(os.path.basename(file))[0])
    name = r.string(top["name"], "name") if "name" in top else stem
    if not SWEEP_NAME_RE.match(name):
        raise r.err("name", f"'{name}': letters, digits, '_', '-', '.', not starting with '.' or '-'")
    description = top.get("description", "")
    if not isinstance(description, str):
        raise r.err("description", f"expected a string, got {_describe(description)}")

    base = os.path.normpath(os.path.join(folder, r.string(top["base"], "base")))
    if not os.path.isfile(base):
        raise r.err("base", f"the base task '{base}' does not exist")

    fixed = []
    if "set" in top:
        s = top["set"]
        if not isinstance(s, dict):
            raise r.err("set", f"expected a mapping of task key paths to values, got {_describe(s)}")
        for k, v in s.items():
            check_task_key(r, str(k), join_path("set", k))
            check_value(r, v, join_path("set", k))
            fixed.append((str(k), v))

    params = []
    if "parameters" in top:
        ps = top["parameters"]
        if not isinstance(ps, dict):
            raise r.err("parameters", f"expected a mapping of parameter names to their keys and values, got {_describe(ps)}")
        for name_, spec in ps.items():
            params.append(_read_parameter(r, name_, spec, join_path("parameters", name_)))
    have_random = any(p.kind == "random" for p in params)
    if have_random and "samples" not in top:
        raise r.err("", "missing required key 'samples' (the number of random draws) for the random parameters")
    if not have_random and "samples" in top:
        raise r.err("samples", "'samples' is for random parameters, and there are none")
    samples = r.integer(top["samples"], "samples", minimum=1) if have_random else 1
    seed = r.integer(top.get("seed", 0), "seed", minimum=0)

    metrics = []
    if "metrics" in top:
        ms = top["metrics"]
        if not isinstance(ms, dict):
            raise r.err("metrics", f"expected a mapping of metric names to result.json field paths, got {_describe(ms)}")
        pnames = {p.name for p in params}
        for name_, text_ in ms.items():
            if name_ in pnames:
                raise r.err(join_path("metrics", name_), f"'{name_}' is already a parameter name", at_key=True)
            metrics.append(_read_metric(r, name_, text_, join_path("metrics", name_)))

    if "output" in top:
        output = os.path.normpath(os.path.join(folder, r.string(top["output"], "output")))
    else:
        output = os.path.abspath(os.path.join("out", "sweeps", name))

    local = LocalOptions()
    if "local" in top:
        lo = r.mapping(top["local"], "local", ("workers", "threads", "device", "retries", "gpu_failure_limit"))
        for k in ("workers", "threads"):
            if k in lo:
                setattr(local, k, "auto" if lo[k] == "auto" else r.integer(lo[k], f"local.{k}", minimum=1))
        if "device" in lo:
            local.device = r.choice(lo["device"], "local.device", ("auto", "cpu"))
        if "retries" in lo:
            local.retries = r.integer(lo["retries"], "local.retries", minimum=0)
        if "gpu_failure_limit" in lo:
            local.gpu_failure_limit = r.integer(lo["gpu_failure_limit"], "local.gpu_failure_limit", minimum=1)

    slurm = SlurmOptions()
    if "slurm" in top:
        so = r.mapping(top["slurm"], "slurm", ("partition", "time", "mem", "cpus_per_task", "gpus", "chunk",
                                               "max_parallel", "account", "qos", "constraint", "extra_args"))
        for k in ("partition", "mem", "account", "qos", "constraint"):
            if k in so:
                setattr(slurm, k, r.string(so[k], f"slurm.{k}"))
        if "time" in so:  # minutes as a number, or Slurm's D-HH:MM:SS forms as a string
            t = so["time"]
            slurm.time = str(r.integer(t, "slurm.time", minimum=1)) if isinstance(t, (int, float)) else r.string(t, "slurm.time")
        slurm.cpus_per_task = r.integer(so.get("cpus_per_task", 1), "slurm.cpus_per_task", minimum=1)
        slurm.gpus = r.integer(so.get("gpus", 0), "slurm.gpus", minimum=0)
        slurm.chunk = r.integer(so.get("chunk", 1), "slurm.chunk", minimum=1)
        slurm.max_parallel = r.integer(so.get("max_parallel", 0), "slurm.max_parallel", minimum=0)
        if "extra_args" in so:
            ea = so["extra_args"]
            if not isinstance(ea, list):
                raise r.err("slurm.extra_args", f"expected a list of sbatch arguments, got {_describe(ea)}")
            slurm.extra_args = [r.string(a, f"slurm.extra_args.{i}") for i, a in enumerate(ea)]

    return Sweep(file=os.path.abspath(file), name=name, description=description, base=base, fixed=fixed,
                 parameters=params, samples=samples, seed=seed, metrics=metrics, output=output, local=local,
                 slurm=slurm, doc=doc)
