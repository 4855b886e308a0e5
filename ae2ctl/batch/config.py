"""A batch's configuration (``ae2ctl batch CONFIG.toml``): its runs, master seed, scenario and dispersions.

    runs = 1000
    seed = 1                               # the master seed
    [scenario]                             # a landing scenario, as in a scenario file ([scenario.wind] too)
    h0_m = 100
    [vary]                                 # any scenario key; dotted keys reach into tables
    x0_m = {uniform = [-3000, -1500]}
    psi0_deg = {choice = [-90, 0, 90]}
    "wind.speed_mps" = {normal = [4, 1.5], min = 0}

Run i's values and its scenario seed come from ``numpy.random.default_rng([seed, i])`` alone (the keys of
``[vary]`` drawn in sorted order), so a batch gives the same runs whatever the number or kind of workers.
Every problem is one :class:`~ae2ctl.core.errors.UserError` naming the key, before any run starts.
"""

from __future__ import annotations

import copy
import math
import tomllib
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from ..core.errors import UserError
from ..scenarios.airframe_differences import AirframeDifferences
from ..scenarios.landing_scenario import (AIRCRAFT_RANGED, SCENARIO_RANGES, LandingCriteria, Scenario,
                                          scenario_from_table)

DISTRIBUTIONS = ("uniform", "normal", "choice")
TOP_KEYS = ("runs", "seed", "aircraft", "scenario", "vary", "criteria", "uncertainty")
MAX_RUNS = 1_000_000


@dataclass(frozen=True)
class Dispersion:
    """One ``[vary]`` entry: ``kind`` uniform (low, high), normal (mean, sd) or choice (values); optional bounds."""

    key: str
    kind: str
    args: tuple
    low: float | None = None
    high: float | None = None

    def draw(self, rng: np.random.Generator):
        if self.kind == "uniform":
            value = float(rng.uniform(*self.args))
        elif self.kind == "normal":
            value = float(rng.normal(*self.args))
        else:
            value = self.args[int(rng.integers(len(self.args)))]
            return value
        if self.low is not None:
            value = max(self.low, value)
        if self.high is not None:
            value = min(self.high, value)
        return value


@dataclass(frozen=True)
class BatchConfig:
    """A parsed batch configuration; ``text`` is the file's content (a results folder keeps a copy)."""

    runs: int
    seed: int
    scenario: dict
    vary: tuple[Dispersion, ...]
    criteria: dict
    text: str
    source: Path | None = None
    aero_scale_sd: float = 0.0  # [uncertainty]: each aerodynamic term group of JSBSim's airplane times N(1, sd)
    aero_scale_groups: tuple[str, ...] = ()  # the groups scaled (all of them by default)
    payload_mass_sd_kg: float = 0.0  # [uncertainty]: a payload of |N(0, sd)| kg the autopilot does not know of
    payload_x_sd_m: float = 0.0  # at structural x ~ N(0, sd) m from the CG (aft positive): the CG moves with it
    aircraft: str = "ae2"  # what every run flies (--aircraft's names); [scenario] and [criteria] go over its defaults

    def run_scenario(self, index: int, base: Scenario = Scenario()) -> tuple[Scenario, dict]:
        """Run ``index``'s scenario (over ``base``, the aircraft's defaults) and the values drawn for it (named as
        in ``[vary]``); the ``[uncertainty]``'s draws are its ``airframe`` (they override the ``[scenario]``'s own)."""
        rng = np.random.default_rng([self.seed, index])
        table = copy.deepcopy(self.scenario)
        drawn = {}
        for d in self.vary:
            value = d.draw(rng)
            drawn[d.key] = value
            _set_dotted(table, d.key, value)
        table["seed"] = int(rng.integers(0, 2**31 - 1))
        drawn["seed"] = table["seed"]
        scenario = scenario_from_table(table, f"run {index}: ", base)
        scales, payload = self.run_model_scale(index), self.run_payload(index)
        if scales or payload is not None:  # the run's airplane: its scenario file flies it again
            own = scenario.airframe
            factors = dict(own.aero_scale) | scales
            mass, x = payload if payload is not None else (own.payload_mass_kg, own.payload_x_m)
            scenario = replace(scenario, airframe=AirframeDifferences(tuple(factors.items()), mass, x))
        return scenario, drawn

    def run_payload(self, index: int) -> tuple[float, float] | None:
        """Run ``index``'s unknown payload (mass kg, structural x m), None without one; its own stream."""
        if not (self.payload_mass_sd_kg or self.payload_x_sd_m):
            return None
        rng = np.random.default_rng([self.seed, index, 2])
        return abs(float(rng.normal(0.0, self.payload_mass_sd_kg))), float(rng.normal(0.0, self.payload_x_sd_m))

    def run_model_scale(self, index: int) -> dict[str, float]:
        """Run ``index``'s aerodynamic scales, group -> factor (empty without ``[uncertainty]``), drawn from
        their own stream of the master seed and the index (the scenario's draws stay as without them)."""
        if not self.aero_scale_sd:
            return {}
        rng = np.random.default_rng([self.seed, index, 1])
        return {g: max(0.0, float(rng.normal(1.0, self.aero_scale_sd))) for g in self.aero_scale_groups}

    def check_vary(self, ranges: dict[str, tuple[float, float]], where: str = "", base: Scenario = Scenario()) -> None:
        """A UserError naming the first ``[vary]`` key whose draws can leave its key's type or range (``ranges`` and
        ``base``: the aircraft's scenario ranges and defaults, :func:`~ae2ctl.scenarios.profile.profile_for`)."""
        for d in self.vary:
            _check_dispersion(self, d, ranges, where, base)

    def criteria_object(self, base: LandingCriteria | None = None) -> LandingCriteria:
        """The ``[criteria]`` over ``base`` (the aircraft's; None: the AE-2's)."""
        from ..scenarios.landing_scenario import criteria_from_table
        return criteria_from_table(self.criteria, "[criteria]: ", base)


# [uncertainty]'s ranges: a factor's sd beyond 0.5 clips many draws at 0 (no lift, no damping), a payload sd of half
# the AE-2's 6 kg, a CG shift sd of a quarter of its 2 m span
UNCERTAINTY_RANGES = {"aero_scale_sd": (0.0, 0.5), "payload_mass_sd_kg": (0.0, 3.0), "payload_x_sd_m": (0.0, 0.5)}


def _uncertainty(table, where: str) -> tuple[float, tuple[str, ...], float, float]:
    """``[uncertainty]``: ``aero_scale_sd``, optionally ``aero_scale_groups`` (names of term groups, only with
    ``aero_scale_sd`` > 0), ``payload_mass_sd_kg`` and ``payload_x_sd_m``, each in :data:`UNCERTAINTY_RANGES`."""
    from ..airframe.polynomials import GROUPS
    if not isinstance(table, dict):
        raise UserError(f"{where}uncertainty must be a table ([uncertainty])")
    known = ("aero_scale_sd", "aero_scale_groups", "payload_mass_sd_kg", "payload_x_sd_m")
    unknown = sorted(set(table) - set(known))
    if unknown:
        raise UserError(f"{where}[uncertainty] {unknown[0]}: unknown key, expected some of {', '.join(known)}")
    for key, (lo, hi) in UNCERTAINTY_RANGES.items():
        value = table.get(key, 0.0)
        if not _number(value) or not lo <= value <= hi:
            raise UserError(f"{where}[uncertainty] {key} = {value!r}: expected a number in {lo:g}..{hi:g}")
    sd = table.get("aero_scale_sd", 0.0)
    names = [g.name for g in GROUPS]
    groups = table.get("aero_scale_groups", names)
    if not isinstance(groups, list) or not all(isinstance(g, str) for g in groups):
        raise UserError(f"{where}[uncertainty] aero_scale_groups = {groups!r}: expected a list of term-group names")
    bad = [g for g in groups if g not in names]
    if bad:
        raise UserError(f"{where}[uncertainty] aero_scale_groups: unknown group {bad[0]!r}: expected some of "
                        f"{', '.join(names)}")
    if "aero_scale_groups" in table and not sd:
        raise UserError(f"{where}[uncertainty] aero_scale_groups without aero_scale_sd > 0 scales nothing: set "
                        f"aero_scale_sd or remove aero_scale_groups")
    if sd and not groups:
        raise UserError(f"{where}[uncertainty] aero_scale_groups = []: aero_scale_sd {sd:g} scales no group: name "
                        f"some of {', '.join(names)}, or leave the key out for all")
    if len(set(groups)) != len(groups):
        raise UserError(f"{where}[uncertainty] aero_scale_groups names a group twice: name each once")
    return (float(sd), tuple(groups), float(table.get("payload_mass_sd_kg", 0.0)),
            float(table.get("payload_x_sd_m", 0.0)))


def _set_dotted(table: dict, key: str, value) -> None:
    parts = key.split(".")
    for part in parts[:-1]:
        table = table.setdefault(part, {})
    table[parts[-1]] = value


def _number(value) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


def _dispersion(key: str, spec, where: str) -> Dispersion:
    if not isinstance(spec, dict):
        raise UserError(f"{where}[vary] {key} = {spec!r}: expected a table such as {{uniform = [low, high]}}, "
                        f"{{normal = [mean, sd]}} or {{choice = [a, b, ...]}}")
    kinds = [k for k in spec if k in DISTRIBUTIONS]
    unknown = sorted(set(spec) - set(DISTRIBUTIONS) - {"min", "max"})
    if unknown:
        raise UserError(f"{where}[vary] {key}: unknown distribution or option {unknown[0]!r}: expected one of "
                        f"{', '.join(DISTRIBUTIONS)} (and min, max)")
    if len(kinds) != 1:
        raise UserError(f"{where}[vary] {key}: expected exactly one of {', '.join(DISTRIBUTIONS)}")
    kind, args = kinds[0], spec[kinds[0]]
    if not isinstance(args, list) or not args:
        raise UserError(f"{where}[vary] {key}: {kind} = {args!r}: expected a list")
    low, high = spec.get("min"), spec.get("max")
    for name, bound in (("min", low), ("max", high)):
        if bound is not None and not _number(bound):
            raise UserError(f"{where}[vary] {key}: {name} = {bound!r}: expected a finite number")
    if low is not None and high is not None and not low < high:
        raise UserError(f"{where}[vary] {key}: min {low} >= max {high}: expected min < max")
    if kind == "choice":
        if low is not None or high is not None:
            raise UserError(f"{where}[vary] {key}: min and max bound a uniform or normal draw, not a choice: remove "
                            f"them (every value of the choice is drawn as it is)")
        return Dispersion(key, kind, tuple(args))
    if len(args) != 2 or not all(_number(a) for a in args):
        what = "[low, high]" if kind == "uniform" else "[mean, sd]"
        raise UserError(f"{where}[vary] {key}: {kind} = {args!r}: expected {what}, two finite numbers")
    if kind == "uniform" and not args[0] < args[1]:
        raise UserError(f"{where}[vary] {key}: uniform = {args!r}: bounds reversed, expected low < high")
    if kind == "normal" and args[1] < 0:
        raise UserError(f"{where}[vary] {key}: normal = {args!r}: the sd is below zero, expected sd >= 0")
    return Dispersion(key, kind, (float(args[0]), float(args[1])),
                      None if low is None else float(low), None if high is None else float(high))


def parse_config(text: str, source: Path | None = None) -> BatchConfig:
    """Parse and check a batch configuration; each run's scenario is built once here to refuse bad keys early."""
    where = f"{source}: " if source else ""
    try:
        raw = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise UserError(f"{where}not valid TOML ({exc}): fix the syntax at that line") from None
    unknown = sorted(set(raw) - set(TOP_KEYS))
    if unknown:
        raise UserError(f"{where}unknown key {unknown[0]!r}: expected some of {', '.join(TOP_KEYS)}")
    uncertainty = _uncertainty(raw.get("uncertainty", {}), where)
    runs = raw.get("runs")
    if isinstance(runs, bool) or not isinstance(runs, int) or not 1 <= runs <= MAX_RUNS:
        raise UserError(f"{where}runs = {runs!r}: expected a whole number in 1..{MAX_RUNS}")
    seed = raw.get("seed", 1)
    if isinstance(seed, bool) or not isinstance(seed, int) or not 0 <= seed < 2**63:
        raise UserError(f"{where}seed = {seed!r}: expected a whole number >= 0")
    scenario = raw.get("scenario", {})
    if not isinstance(scenario, dict):
        raise UserError(f"{where}scenario must be a table ([scenario])")
    if "seed" in scenario:
        raise UserError(f"{where}[scenario] seed: each run's seed comes from the master seed; remove it")
    vary_table = raw.get("vary", {})
    if not isinstance(vary_table, dict):
        raise UserError(f"{where}vary must be a table ([vary])")
    vary = tuple(_dispersion(key, vary_table[key], where) for key in sorted(vary_table))
    criteria = raw.get("criteria", {})
    if not isinstance(criteria, dict):
        raise UserError(f"{where}criteria must be a table ([criteria])")
    aircraft = raw.get("aircraft", "ae2")
    if not isinstance(aircraft, str) or not aircraft:
        raise UserError(f"{where}aircraft = {aircraft!r}: expected an aircraft's name (ae2, c172p, ...) or folder")
    from ..airframe.catalog import find_aircraft
    try:
        found = find_aircraft(aircraft)
    except UserError as exc:
        raise UserError(f"{where}aircraft: {exc}") from None
    if found.data_file is None and (uncertainty[0] or uncertainty[2] or uncertainty[3]):
        key = "aero_scale_sd" if uncertainty[0] else "payload_mass_sd_kg" if uncertainty[2] else "payload_x_sd_m"
        raise UserError(f"{where}[uncertainty] {key}: aircraft {aircraft!r} flies its own XML, which has no "
                        f"aerodynamic scale properties or payload point mass: [uncertainty] applies to aircraft "
                        f"generated from a data file (ae2); remove it")
    config = BatchConfig(runs, seed, scenario, vary, criteria, text, source, *uncertainty, aircraft=aircraft)
    scenario_from_table(copy.deepcopy(scenario), f"{where}[scenario]: ")  # the fixed keys' errors
    ranges = dict(SCENARIO_RANGES)
    if found.data_file is None:  # another aircraft's speeds, pitches and distances: checked against its profile by
        for key in (*AIRCRAFT_RANGED, "x0_m", "y0_m", "h0_m"):  # the runner
            ranges.pop(key)
    config.check_vary(ranges, where)
    config.criteria_object()
    return config


_TABLE_KEYS = ("wind", "sensor_faults")  # the scenario's tables, which [vary] may reach into without [scenario] naming them


def _dispersion_values(d: Dispersion) -> list:
    """The values that bound what ``d`` draws: a uniform's bounds, a normal's mean and bounds, every choice."""
    if d.kind == "choice":
        return list(d.args)
    values = list(d.args) if d.kind == "uniform" else [d.args[0]]
    return values + [b for b in (d.low, d.high) if b is not None]


def _check_dispersion(config: BatchConfig, d: Dispersion, ranges: dict, where: str, base: Scenario) -> None:
    """A UserError unless every value bounding ``d``'s draws makes a valid scenario (type and range)."""
    if d.key == "seed" or d.key.startswith("seed."):
        raise UserError(f"{where}[vary] seed: each run's seed is drawn from the master seed; remove it")
    parts = d.key.split(".")
    table = config.scenario
    for depth, part in enumerate(parts[:-1]):
        inner = table.get(part) if isinstance(table, dict) else None
        if isinstance(inner, list) or (part == "gusts" and depth == 1):
            raise UserError(f"{where}[vary] {d.key}: reaches into a list ({'.'.join(parts[:depth + 1])}); [vary] "
                            f"sets scenario keys and keys of their tables (\"wind.speed_mps\"), not list items")
        if (inner is not None and not isinstance(inner, dict)) or (depth == 0 and part not in _TABLE_KEYS):
            raise UserError(f"{where}[vary] {d.key}: {'.'.join(parts[:depth + 1])} is a value, not a table: "
                            f"expected a scenario key such as x0_m or \"wind.speed_mps\"")
        if inner is None and not (depth == 0 and part in _TABLE_KEYS):
            raise UserError(f"{where}[vary] {d.key}: [scenario] has no table {'.'.join(parts[:depth + 1])}: "
                            f"add it to [scenario] (with its required keys) or vary another key")
        table = inner or {}
    for value in _dispersion_values(d):
        probe = copy.deepcopy(config.scenario)
        _set_dotted(probe, d.key, value)
        try:
            scenario_from_table(probe, "", base).validated(ranges)
        except UserError as exc:
            if "unknown" in str(exc):
                raise UserError(f"{where}[vary] {d.key}: not a scenario key ({exc})") from None
            raise UserError(f"{where}[vary] {d.key}: the value {value!r} it can draw is refused ({exc})") from None
        except (TypeError, AttributeError, ValueError):
            raise UserError(f"{where}[vary] {d.key}: not a scenario key") from None


def load_config(path: Path) -> BatchConfig:
    """Read a batch configuration file; every problem is one UserError naming the file and the key."""
    from ..core.textfile import read_text_file
    text = read_text_file(path, f"{path}", "a batch configuration file (TOML)")
    return parse_config(text, Path(path))
