"""Expand a sweep into its variants: the product of the listed and grid parameters (the first
parameter varies slowest) crossed with `samples` seeded random draws, each with a folder name
made from its parameter values and the `--set` overrides that make it."""
import itertools
import json
import math
import random
import re
from dataclasses import dataclass

MAX_NAME = 200  # bytes; file systems allow 255


@dataclass
class Variant:
    index: int
    name: str          # its folder's name
    parameters: dict   # parameter name -> value
    overrides: list    # "key.path=value" strings for `trajopt run --set`, in order


def set_value_text(value):
    """A value as `--set` parses it (YAML): JSON is YAML, and json writes floats in their
    shortest round-trip form, so the task gets exactly the double the sweep holds."""
    return json.dumps(value)


def _name_text(value):
    if isinstance(value, bool):
        return str(value).lower()
    if isinstance(value, float):
        return format(value, ".6g")
    if isinstance(value, (list, tuple)):
        return "+".join(_name_text(v) for v in value)
    if isinstance(value, dict):
        return "+".join(f"{k}-{_name_text(v)}" for k, v in value.items())
    return str(value)


def variant_name(parameters):
    """`speed=0.5_friction=0.8`; characters outside [A-Za-z0-9.+=-] become '-'."""
    if not parameters:
        return "base"
    text = "_".join(f"{k}={_name_text(v)}" for k, v in parameters.items())
    text = re.sub(r"[^A-Za-z0-9.+=_-]", "-", text)
    return text.lstrip(".-") or "variant"


def draw_samples(sweep):
    """The random parameters' draws: `samples` rows, Python's Mersenne Twister seeded with `seed`
    (random.random() is stable across Python versions), parameters in file order."""
    rnd = [p for p in sweep.parameters if p.kind == "random"]
    if not rnd:
        return [{}]
    rng = random.Random(sweep.seed)
    rows = []
    for _ in range(sweep.samples):
        row = {}
        for p in rnd:
            u = rng.random()
            if p.scale == "log":
                a, b = math.log(p.low), math.log(p.high)
                row[p.name] = math.exp(a + (b - a) * u)
            else:
                row[p.name] = p.low + (p.high - p.low) * u
        rows.append(row)
    return rows


def expand(sweep):
    """All variants of a sweep, in a fixed order; folder names are unique."""
    fixed = [p for p in sweep.parameters if p.kind != "random"]
    draws = draw_samples(sweep)
    variants = []
    for combo in itertools.product(*[p.values for p in fixed]):
        for draw in draws:
            chosen = dict(zip([p.name for p in fixed], combo))
            chosen.update(draw)
            params = {p.name: chosen[p.name] for p in sweep.parameters}  # file order
            overrides = [f"{k}={set_value_text(v)}" for k, v in sweep.fixed]
            for p in sweep.parameters:
                overrides += [f"{k}={set_value_text(params[p.name])}" for k in p.keys]
            variants.append(Variant(index=len(variants), name=variant_name(params), parameters=params,
                                    overrides=overrides))
    _make_names_unique(variants)
    return variants


def _make_names_unique(variants):
    """Two variants whose values print alike (6 digits) or whose names are too long get their index appended."""
    count = {}
    for v in variants:
        count[v.name] = count.get(v.name, 0) + 1
    width = len(str(len(variants) - 1))
    for v in variants:
        if count[v.name] > 1 or len(v.name.encode()) > MAX_NAME:
            v.name = f"{v.name[:MAX_NAME - width - 2]}_v{v.index:0{width}d}"
