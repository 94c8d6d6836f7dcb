"""What a figure was made under, in one line: the conditions every figure's title carries.

A run's ``info`` (:class:`~afbdsc_nlink.results.TrackingResult`) and a study's ``info``
(:class:`~afbdsc_nlink.study.Study`) hold what they were: robot, plant, controller, gains,
torque limit. :func:`run_conditions` and :func:`study_conditions` turn them into a short
line: the robot, the plant (only what differs from the nominal one), the controller and
the gains and settings that differ from the defaults, whether the torque is clipped (and
at what), and the anti-windup scheme when it is.

``info`` is read only through the small accessors below (``robot_of``, ``plant_of``, ...),
so that a change of what ``info`` holds is met in one place.
"""

from __future__ import annotations

import textwrap
from collections.abc import Mapping, Sequence
from dataclasses import fields
from typing import Any

from .._describe import in_words
from ..control.gains import AfbdscGains, AfbdscSettings
from ..sim.uncertainty import DRAW_FIELDS

__all__ = [
    "anti_windup_of",
    "changed_gains",
    "changed_settings",
    "controller_conditions",
    "controller_of",
    "plant_of",
    "robot_of",
    "run_conditions",
    "study_conditions",
    "study_plant",
    "torque_limit_of",
    "one_line",
    "varied_fields",
    "wrapped",
]

#: A title line is wrapped at this many characters.
WIDTH = 110
_GAIN_DEFAULTS = {f.name: f.default for f in fields(AfbdscGains)}
_SETTING_DEFAULTS = {f.name: f.default for f in fields(AfbdscSettings)}
#: Settings named elsewhere in the line (the anti-windup) or not a choice of the law.
_SETTINGS_SKIPPED = ("anti_windup", "epsilon", "structure", "universe")
_GAIN_SYMBOLS = {"tau_f": "τ_f", "gamma1": "Γ1", "gamma2": "Γ2", "sigma1": "σ1", "sigma2": "σ2"}
_UNITS = {name: unit for name, _, _, _, unit in DRAW_FIELDS}
_NOMINAL = {name: default for name, default, *_ in DRAW_FIELDS}
_NONE = (None, "None", "none", "", "0", "0.0", 0, 0.0, False)


def _g(value: Any) -> str:
    """A number or a per-joint list in a few characters: ``87``, ``[87×4, 12×3]``."""
    if isinstance(value, bool) or value is None:
        return str(value)
    if isinstance(value, (int, float)):
        return f"{value:g}"
    if isinstance(value, str):  # a repr: "0.0", "'paper'", "None"
        text = value.strip("'\"")
        return f"{float(text):g}" if _is_number(text) else text
    if isinstance(value, Sequence):
        runs: list[list[Any]] = []
        for v in value:
            if runs and runs[-1][0] == v:
                runs[-1][1] += 1
            else:
                runs.append([v, 1])
        if len(runs) == 1:
            return _g(runs[0][0])
        return "[" + ", ".join(_g(v) + (f"×{c}" if c > 1 else "") for v, c in runs) + "]"
    return str(value)


# --- accessors: the only code here that knows the keys of ``info`` ---------------------
def robot_of(info: Mapping[str, Any]) -> str:
    """The robot's name."""
    return str(info.get("robot") or "robot")


def controller_of(info: Mapping[str, Any]) -> str:
    """The run's controller: ``label: name`` if it has a label of its own, else its name."""
    name = str(info.get("controller") or "controller")
    label = info.get("label")
    return f"{label}: {name}" if label and label != name else name


def torque_limit_of(info: Mapping[str, Any]) -> list[float] | None:
    """The torque limit the run was clipped at [N·m] per joint, or None (not clipped)."""
    limit = info.get("torque_limit")
    if limit is None or isinstance(limit, str):
        return None
    return [float(v) for v in limit]


def _settings(info: Mapping[str, Any]) -> Mapping[str, Any]:
    settings = info.get("settings")
    return settings if isinstance(settings, Mapping) else {}


def anti_windup_of(info: Mapping[str, Any]) -> str | None:
    """The anti-windup scheme (None: the paper's law, none)."""
    value = _settings(info).get("anti_windup")
    text = None if value is None else str(value).strip("'\"")
    return None if text in ("None", "False", "") else text


def changed_gains(info: Mapping[str, Any]) -> dict[str, Any]:
    """The gains that differ from the defaults (the paper's), by symbol.

    AFBDSC and BAFC: those of :class:`~afbdsc_nlink.control.gains.AfbdscGains`; the
    baselines: ``kp``, ``kd`` when given, ``omega`` when not 10 rad/s.
    """
    out: dict[str, Any] = {}
    gains = info.get("gains")
    if isinstance(gains, Mapping):
        for name, value in gains.items():
            default = _GAIN_DEFAULTS.get(str(name))
            plain = (
                value if not isinstance(value, (list, tuple)) or len(set(value)) > 1 else value[0]
            )
            if default is not None and plain != default:
                out[_GAIN_SYMBOLS.get(str(name), str(name))] = value
    for name in ("kp", "kd"):
        if info.get(name) is not None:
            out[name] = info[name]
    omega = info.get("omega")
    if isinstance(omega, (int, float)) and omega != 10.0:
        out["ω"] = omega
    return out


def changed_settings(info: Mapping[str, Any]) -> dict[str, str]:
    """The law's settings that differ from the defaults (the anti-windup excepted)."""
    out: dict[str, str] = {}
    for name, value in _settings(info).items():
        if name in _SETTINGS_SKIPPED or name not in _SETTING_DEFAULTS:
            continue
        text = _g(value)
        if text != _g(_SETTING_DEFAULTS[name]):
            out[name] = text
    if out.get("robust"):
        out["robust"] += f"(s/ε), ε = {_g(_settings(info).get('epsilon'))} rad/s"
    return out


def plant_of(info: Mapping[str, Any]) -> list[str]:
    """How the run's plant differs from the nominal robot (empty: the nominal plant)."""
    parts = []
    for key, label, unit in (("model_error", "model error", ""),
                             ("disturbance", "disturbance", " rad/s²"),
                             ("friction", "friction", "")):  # fmt: skip
        value = info.get(key)
        if value not in _NONE:
            text = _described(value)
            text = text if len(text) <= 40 else text[:39] + "…"
            level = info.get("disturbance_level", "acceleration")
            if key == "disturbance" and level == "torque":
                unit = " N·m"
            parts.append(f"{label} {text}{unit if _is_number(text) else ''}")
    uncertainty = info.get("uncertainty")
    if isinstance(uncertainty, Mapping):
        parts += _uncertainty_parts(uncertainty)
    return parts


def _described(value: Any) -> str:
    """A plant field of ``info`` in a few words: a number, a function's name, a model's name."""
    words = in_words(value)
    return _g(value) if words is None else words


def varied_fields(info: Mapping[str, Any]) -> list[str]:
    """The fields a study draws differently per plant."""
    return [str(v) for v in info.get("varied") or []]


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def _uncertainty_parts(uncertainty: Mapping[str, Any], skip: Sequence[str] = ()) -> list[str]:
    """``name low–high unit`` of each field drawn, ``name value`` of each off-nominal one."""
    parts = []
    for name, value in uncertainty.items():
        if name in skip or name not in _NOMINAL:
            continue
        unit = _UNITS.get(name, "")
        if isinstance(value, (list, tuple)) and len(value) == 2 and value[0] != value[1]:
            lo, hi = value
            text = f"{name} ×{lo:g}–{hi:g}" if unit == "×" else f"{name} {lo:g}–{hi:g} {unit}"
        elif isinstance(value, (list, tuple)) and len(value) > 2:
            text = f"{name} ({len(value)} values) {'' if unit == '×' else unit}".rstrip()
        else:
            plain = value[0] if isinstance(value, (list, tuple)) and value else value
            if plain in (None, _NOMINAL[name]):
                continue
            text = f"{name} ×{plain:g}" if unit == "×" else f"{name} {plain:g} {unit}"
        parts.append(text)
    return parts


#: How a sensing's and an actuation's fields are named in a title: (label, unit).
_SIGNAL_WORDS = {
    "resolution": ("q grid", "rad"), "q_noise": ("q noise", "rad"),
    "dq_noise": ("q̇ noise", "rad/s"), "q_bias": ("q bias", "rad"),
    "velocity_cutoff": ("q̇ low-pass", "Hz"), "delay": ("delay", "samples"),
    "loss": ("loss", ""), "cutoff": ("low-pass", "Hz"), "rate_limit": ("rate limit", "N·m/s"),
    "drop": ("drop", ""),
}  # fmt: skip


def signals_of(info: Mapping[str, Any]) -> str:
    """``sensing …, actuation …``: the fields that are not perfect, or ``""`` (none)."""
    out = []
    for key in ("sensing", "actuation"):
        value = info.get(key)
        if not isinstance(value, Mapping):
            continue
        parts = []
        for name, raw in value.items():
            if name == "velocity":
                if raw == "difference":
                    parts.append("q̇ differenced")
                continue
            if name not in _SIGNAL_WORDS or not raw:
                continue
            label, unit = _SIGNAL_WORDS[name]
            parts.append(f"{label} {_g(raw)} {unit}".rstrip())
        if parts:
            out.append(f"{key} {', '.join(parts)}")
    return "; ".join(out)


# --- the lines -------------------------------------------------------------------------
def _limit_text(info: Mapping[str, Any]) -> str:
    limit = torque_limit_of(info)
    if limit is None:
        return "torque not clipped"
    scheme = anti_windup_of(info)
    return f"torque clipped at ±{_g(limit)} N·m, anti-windup {scheme or 'none'}"


def _parameters(info: Mapping[str, Any]) -> str:
    """`` (k1 = 50, leakage 0.1)``: the changed gains and settings, or `` (default gains)``."""
    parts = [f"{k} = {_g(v)}" for k, v in changed_gains(info).items()]
    parts += [f"{k} {v}" if k != "robust" else v for k, v in changed_settings(info).items()]
    return f" ({', '.join(parts)})" if parts else " (default gains)"


def _controller_text(info: Mapping[str, Any]) -> str:
    return controller_of(info) + _parameters(info)


def run_conditions(info: Mapping[str, Any], controller: bool = True) -> str:
    """One run's conditions: ``robot · plant · controller (changed gains) · torque limit``.

    ``controller=False`` leaves the controller out (a figure that overlays several runs
    names them in its legend; :func:`controller_conditions` gives each one's entry).
    """
    plant = plant_of(info)
    parts = [robot_of(info), ", ".join(plant) if plant else "nominal plant"]
    if controller:
        parts.append(_controller_text(info))
    parts.append(_limit_text(info))
    signals = signals_of(info)
    if signals:
        parts.append(signals)
    return " · ".join(parts)


def controller_conditions(info: Mapping[str, Any]) -> str:
    """A run's controller with the gains and settings that differ from the defaults."""
    return _controller_text(info)


def study_plant(info: Mapping[str, Any], skip: Sequence[str] = ()) -> list[str]:
    """How a study's plants are drawn (its uncertainty fields; those in ``skip`` left out)."""
    uncertainty = info.get("uncertainty")
    parts = _uncertainty_parts(uncertainty, skip) if isinstance(uncertainty, Mapping) else []
    if info.get("disturbance") not in _NONE:
        parts.append(f"disturbance {_g(info.get('disturbance'))}")
    return parts


def _spec_info(info: Mapping[str, Any], name: str) -> dict[str, Any]:
    """A study controller's parameters as a run's ``info`` holds them (the specs' own)."""
    spec = (info.get("controller_specs") or {}).get(name) or {}
    out: dict[str, Any] = {"controller": spec.get("controller", name)}  # a label: its controller
    for key in ("gains", "settings"):
        value = spec.get(key) if spec.get(key) is not None else info.get(key)
        if value is not None:
            out[key] = value
    return out


def study_conditions(info: Mapping[str, Any]) -> str:
    """A study's conditions: plants, horizon, controllers (changed gains), torque limit."""
    names = [str(c) for c in info.get("controllers") or []]
    groups: dict[str, list[str]] = {}  # the controllers of the same parameters, together
    for name in names:
        text = _parameters(_spec_info(info, name))
        groups.setdefault(text, []).append(name)
    joint = "; " if any("," in n for n in names) else ", "
    controllers = [joint.join(group) + text for text, group in groups.items()]
    limit = torque_limit_of(info)
    schemes = {anti_windup_of(_spec_info(info, n)) for n in names}
    if limit is None:
        torque = "torque not clipped"
    else:
        torque = f"torque clipped at ±{_g(limit)} N·m"
        if len(schemes) == 1:
            torque += f", anti-windup {next(iter(schemes)) or 'none'}"
    runs, duration, seed = info.get("runs"), info.get("duration"), info.get("seed")
    horizon = f"{duration:g} s" if isinstance(duration, (int, float)) else "?"
    plant = study_plant(info)
    return " · ".join(
        [
            f"{robot_of(info)}, {runs} plants ({', '.join(plant) or 'nominal'}), "
            f"{horizon}, seed {seed}",
            "; ".join(controllers) or "no controller",
            torque,
        ]
    )


def wrapped(*lines: str, width: int = WIDTH) -> str:
    """``lines`` joined by newlines, each wrapped at ``width`` characters (at ``·`` first).

    A line broken at a ``·`` keeps it at the end (``"... · torque not clipped"`` becomes
    ``"... ·"`` and ``"torque not clipped"``), so that the lines after the first, joined by
    spaces, are the line given.
    """
    out: list[str] = []
    for line in lines:
        groups: list[str] = []
        for piece in line.split(" · "):
            candidate = f"{groups[-1]} · {piece}" if groups else piece
            if groups and len(candidate) <= width:
                groups[-1] = candidate
            else:
                groups.append(piece)
        for k, group in enumerate(groups):
            text = group if k == len(groups) - 1 else f"{group} ·"
            out += textwrap.wrap(text, width) or [""]
    return "\n".join(out)


def one_line(title: str) -> str:
    """A title of :func:`wrapped` lines on one line: ``first line — the rest``."""
    head, _, rest = title.partition("\n")
    return f"{head} — {' '.join(rest.split(chr(10)))}" if rest else head
