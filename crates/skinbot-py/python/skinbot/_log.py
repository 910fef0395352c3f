"""The channels of a skinbot log as columns: each channel's messages (dicts in Foxglove's JSON
conventions, decoded by skinbot's reader from either encoding) turned into numpy arrays.

The rules, applied field by field and recursively:

- numbers: a float64 array (n,); booleans: a bool array; strings: a str array;
- a time ``{sec, nsec}``: float64 seconds (n,);
- a vector ``{x, y, z}``: (n, 3); a quaternion ``{x, y, z, w}``: (n, 4), in that order;
- another message: a dict of its fields' columns;
- a list of messages that name themselves the same way in every message (a ``child_frame_id``
  on ``/tf``, a ``name`` on ``/joint_states``): a dict from the name to that item's columns;
- a list of ``{key, value}`` pairs (an event's metadata): one dict a message;
- a list of numbers of one length: (n, k);
- anything else (a scene's entities, a field some messages leave out): a list, one item a
  message, as decoded.
"""

from __future__ import annotations

from typing import Any

import numpy as np

_NAMES = ("child_frame_id", "name")


def channel(times_ns: np.ndarray, messages: list[dict[str, Any]]) -> dict[str, Any]:
    """The columns of one channel, with ``t``, each message's log time (s)."""
    out: dict[str, Any] = {"t": np.asarray(times_ns, dtype=np.float64) * 1e-9}
    out.update(columns(messages))
    return out


def columns(messages: list[dict[str, Any]]) -> dict[str, Any]:
    """The columns of a list of messages of one type, one row a message."""
    keys: dict[str, None] = {}
    for m in messages:
        keys.update(dict.fromkeys(m))
    return {k: column([m.get(k) for m in messages]) for k in keys}


def _named(values: list[list[Any]]):
    """The name of each item, when every list's items are messages named the same way."""
    first = values[0]
    if not first or not all(isinstance(x, dict) for x in first):
        return None
    for key in _NAMES:
        names = [x.get(key) for x in first]
        if all(isinstance(n, str) for n in names) and len(set(names)) == len(names):
            if all(len(v) == len(first) and all(isinstance(x, dict) and x.get(key) == n
                                                for x, n in zip(v, names)) for v in values):
                return names
    return None


def column(values: list[Any]) -> Any:
    """One field's values, one a message, as a column (the module's rules)."""
    if not values or any(v is None for v in values):
        return values
    if all(isinstance(v, bool) for v in values):
        return np.array(values, dtype=bool)
    if all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in values):
        return np.array(values, dtype=np.float64)
    if all(isinstance(v, str) for v in values):
        return np.array(values, dtype=str)
    if all(isinstance(v, dict) for v in values):
        keys = set(values[0])
        if any(set(v) != keys for v in values):
            return values
        if keys == {"sec", "nsec"}:
            return np.array([v["sec"] for v in values], dtype=np.float64) + \
                np.array([v["nsec"] for v in values], dtype=np.float64) * 1e-9
        for axes in (("x", "y", "z"), ("x", "y", "z", "w")):
            if keys == set(axes) and all(isinstance(v[a], (int, float)) for v in values for a in axes):
                return np.array([[v[a] for a in axes] for v in values], dtype=np.float64)
        return columns(values)
    if all(isinstance(v, list) for v in values):
        names = _named(values)
        if names is not None:
            return {n: columns([v[i] for v in values]) for i, n in enumerate(names)}
        if all(isinstance(x, dict) and set(x) == {"key", "value"} for v in values for x in v):
            return [{x["key"]: x["value"] for x in v} for v in values]
        k = len(values[0])
        if k and all(len(v) == k and all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in v)
                     for v in values):
            return np.array(values, dtype=np.float64)
    return values
