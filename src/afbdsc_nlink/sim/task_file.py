"""A task path from a file: a CSV of timed poses, or a small JSON for a line or a circle.

:func:`read_task_path` reads

- **CSV**: one sample a line, ``t,x,y,z`` or ``t,x,y,z,qx,qy,qz,qw`` (time [s], position [m],
  unit quaternion), an optional header line naming those columns, ``#`` comments and blank
  lines ignored; at least 4 samples, times strictly increasing;
- **JSON**: an object ``{"kind": "line", "start": [x, y, z], "end": [x, y, z], "speed": v}``
  or ``{"kind": "circle", "centre": [x, y, z], "radius": r, "speed": v}`` (optional
  ``"normal"``, ``"start_angle"`` [rad], ``"turns"``), both with an optional
  ``"acceleration"`` [m/s²], ``"frame"`` and ``"relative": true`` (the points are offsets
  [m] from the frame's position at the robot's home pose, where the IK starts by default).

A bad file is refused with an error naming the file, the line or the field, and what was
expected.
"""

from __future__ import annotations

import csv
import json
import math
import os
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import InvalidInputError
from ..model import Robot
from .inverse_kinematics import frame_position
from .task_path import TaskPath

__all__ = ["read_task_path"]

_CSV_COLUMNS = ("t", "x", "y", "z", "qx", "qy", "qz", "qw")
_JSON_FIELDS = {
    "line": {"kind", "start", "end", "speed", "acceleration", "frame", "relative"},
    "circle": {"kind", "centre", "radius", "speed", "normal", "start_angle", "turns",
               "acceleration", "frame", "relative"},
}  # fmt: skip


def read_task_path(path: str | os.PathLike[str], robot: Robot) -> TaskPath:
    """Read a task path from a ``.csv`` or ``.json`` file for ``robot``.

    Parameters
    ----------
    path : path
        The file; its suffix (``.csv`` or ``.json``) says which format.
    robot : Robot
        The arm: a frame named in the file must be one of its frames, and ``"relative"``
        points are offsets from its tool frame (or the named one) at its home pose.

    Returns
    -------
    TaskPath

    Raises
    ------
    InvalidInputError
        The file is missing, of another kind, or malformed (the message names the line or
        the field).
    """
    file = Path(path)
    if not file.is_file():
        raise InvalidInputError(f"task path file {str(file)!r} does not exist")
    suffix = file.suffix.lower()
    if suffix == ".csv":
        return _read_csv(file)
    if suffix == ".json":
        return _read_json(file, robot)
    raise InvalidInputError(
        f"task path file {str(file)!r}: expected a .csv (t,x,y,z[,qx,qy,qz,qw]) or a .json "
        f"(a line or a circle), got a {suffix or 'file without suffix'!r}"
    )


def _read_csv(file: Path) -> TaskPath:
    rows: list[list[float]] = []
    width: int | None = None
    with file.open(newline="", encoding="utf-8") as handle:
        for number, fields in enumerate(csv.reader(handle), start=1):
            cells = [c.strip() for c in fields]
            if not cells or all(not c for c in cells) or cells[0].startswith("#"):
                continue
            if not rows and width is None and not _is_number(cells[0]):
                names = tuple(c.lower() for c in cells)
                if names not in (_CSV_COLUMNS[:4], _CSV_COLUMNS):
                    raise InvalidInputError(
                        f"{file}:{number}: the header must be t,x,y,z or "
                        f"t,x,y,z,qx,qy,qz,qw, got {','.join(cells)}"
                    )
                width = len(names)
                continue
            if len(cells) not in (4, 8) or (width is not None and len(cells) != width):
                expected = f"{width}" if width is not None else "4 (t,x,y,z) or 8 (with qx..qw)"
                raise InvalidInputError(
                    f"{file}:{number}: expected {expected} columns, got {len(cells)}"
                )
            width = len(cells)
            values = []
            for column, cell in zip(_CSV_COLUMNS, cells, strict=False):
                if not _is_number(cell) or not math.isfinite(float(cell)):
                    raise InvalidInputError(
                        f"{file}:{number}: column {column!r} must be a finite number, got {cell!r}"
                    )
                values.append(float(cell))
            if rows and values[0] <= rows[-1][0]:
                raise InvalidInputError(
                    f"{file}:{number}: times must increase strictly, got t = {values[0]:g} s "
                    f"after {rows[-1][0]:g} s"
                )
            rows.append(values)
    if len(rows) < 4:
        raise InvalidInputError(f"{file}: a path of samples needs at least 4, got {len(rows)}")
    data = np.array(rows)
    quats = data[:, 4:8] if data.shape[1] == 8 else None
    try:
        return TaskPath.samples(data[:, 0], data[:, 1:4], quats)
    except InvalidInputError as exc:
        raise InvalidInputError(f"{file}: {exc}") from exc


def _is_number(cell: str) -> bool:
    try:
        float(cell)
    except ValueError:
        return False
    return True


def _read_json(file: Path, robot: Robot) -> TaskPath:
    try:
        spec = json.loads(file.read_text(encoding="utf-8"))
    except json.JSONDecodeError as exc:
        raise InvalidInputError(f"{file}:{exc.lineno}: not valid JSON ({exc.msg})") from exc
    if not isinstance(spec, dict):
        raise InvalidInputError(f"{file}: expected a JSON object, got {type(spec).__name__}")
    kind = spec.get("kind")
    if kind not in _JSON_FIELDS:
        raise InvalidInputError(f"{file}: field 'kind' must be 'line' or 'circle', got {kind!r}")
    unknown = sorted(set(spec) - _JSON_FIELDS[kind])
    if unknown:
        raise InvalidInputError(
            f"{file}: unknown field(s) {unknown} for a {kind}; expected some of "
            f"{sorted(_JSON_FIELDS[kind])}"
        )
    frame = spec.get("frame")
    if frame is not None:
        if not isinstance(frame, str):
            raise InvalidInputError(f"{file}: field 'frame' must be a frame name, got {frame!r}")
        robot.frame_id(frame)  # an unknown frame is named with close matches
    relative = spec.get("relative", False)
    if not isinstance(relative, bool):
        raise InvalidInputError(f"{file}: field 'relative' must be true or false, got {relative!r}")
    origin = frame_position(robot, None, frame) if relative else np.zeros(3)
    extra = {k: _real(file, k, spec[k]) for k in ("acceleration",) if k in spec}
    speed = _real(file, "speed", _required(file, spec, "speed"))
    try:
        if kind == "line":
            start = origin + _point(file, "start", _required(file, spec, "start"))
            end = origin + _point(file, "end", _required(file, spec, "end"))
            return TaskPath.line(start, end, speed, frame=frame, **extra)
        for key in ("start_angle", "turns"):
            if key in spec:
                extra[key] = _real(file, key, spec[key])
        centre = origin + _point(file, "centre", _required(file, spec, "centre"))
        radius = _real(file, "radius", _required(file, spec, "radius"))
        normal = _point(file, "normal", spec["normal"]) if "normal" in spec else (0.0, 0.0, 1.0)
        return TaskPath.circle(centre, radius, speed, normal=normal, frame=frame, **extra)
    except InvalidInputError as exc:
        raise InvalidInputError(f"{file}: {exc}") from exc


def _required(file: Path, spec: dict[str, Any], key: str) -> Any:
    if key not in spec:
        raise InvalidInputError(f"{file}: field {key!r} is missing")
    return spec[key]


def _real(file: Path, key: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise InvalidInputError(f"{file}: field {key!r} must be a finite number, got {value!r}")
    return float(value)


def _point(file: Path, key: str, value: Any) -> np.ndarray:
    if not (isinstance(value, list) and len(value) == 3):
        raise InvalidInputError(f"{file}: field {key!r} must be [x, y, z] [m], got {value!r}")
    return np.array([_real(file, f"{key}[{i}]", v) for i, v in enumerate(value)])
