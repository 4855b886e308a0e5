"""A table (dict) written as TOML text, for the configurations ae2ctl reads back with :mod:`tomllib`.

Top-level values first, then one ``[table]`` per dict; deeper dicts and lists are inline. Numbers, booleans,
strings, lists and dicts only: what a scenario or a batch configuration holds.
"""

from __future__ import annotations

import json
import math
import re

from .errors import UserError


def toml_text(table: dict) -> str:
    """``table`` as TOML: ``tomllib.loads(toml_text(t)) == t`` for the values above (a UserError otherwise)."""
    lines = [f"{_key(k)} = {_value(v, k)}" for k, v in table.items() if not isinstance(v, dict)]
    for name, sub in table.items():
        if isinstance(sub, dict):
            lines += ["", f"[{_key(name)}]"] + [f"{_key(k)} = {_value(v, f'{name}.{k}')}" for k, v in sub.items()]
    return "\n".join(lines) + "\n"


def _key(key: object) -> str:
    if not isinstance(key, str):
        raise UserError(f"configuration key {key!r}: expected a string")
    return key if re.fullmatch(r"[A-Za-z0-9_-]+", key) else json.dumps(key)


def _value(value: object, where: str) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if not math.isfinite(value):
            raise UserError(f"{where} = {value!r}: expected a finite number")
        return repr(value)
    if isinstance(value, str):
        return json.dumps(value)
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_value(v, where) for v in value) + "]"
    if isinstance(value, dict):
        return "{" + ", ".join(f"{_key(k)} = {_value(v, f'{where}.{k}')}" for k, v in value.items()) + "}"
    raise UserError(f"{where} = {value!r}: expected a number, a string, a list or a table")
