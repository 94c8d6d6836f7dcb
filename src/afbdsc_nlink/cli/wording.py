"""The library's hints in command-line syntax: ``chain=('a', 'b')`` becomes ``--chain a,b``.

The library's messages are written for a Python caller (``load_robot(..., chain=(...))``);
the command line shows the same messages with each such hint written as the options that do
the same (:func:`cli_wording`). The library's own text is left as it is for Python users.
"""

from __future__ import annotations

import re
from collections.abc import Callable

__all__ = ["cli_wording"]

_Q = r"""(['"])([^'"]*)\{}"""  # a quoted name; the group numbers are filled in below


def _quoted(open_group: int) -> str:
    return _Q.format(open_group)


def _names(text: str) -> str:
    """``'a', 'b'`` (a Python list's inside) as ``a,b``."""
    return ",".join(re.findall(r"""['"]([^'"]*)['"]""", text))


#: (pattern, replacement): the first rules are the more specific ones.
_RULES: tuple[tuple[re.Pattern[str], str | Callable[[re.Match[str]], str]], ...] = (
    (
        re.compile(rf"load_robot\({_quoted(1)}, chain=\({_quoted(3)}, {_quoted(5)}\)\)"),
        r"--robot \2 --chain \4,\6",
    ),
    (
        re.compile(r"load_robot\(\.\.\., locked_joints=\[([^\]]*)\]\)"),
        lambda m: f"--lock {_names(m.group(1))}",
    ),
    (re.compile(r"locked_joints=\[([^\]]*)\]"), lambda m: f"--lock {_names(m.group(1))}"),
    (re.compile(rf"\bchain=\({_quoted(1)}, {_quoted(3)}\)"), r"--chain \2,\4"),
    (re.compile(r"\bchain=\(root_link, tip_link\)"), "--chain ROOT,TIP"),
    (re.compile(r"\bchain=(?=[)\s,;.]|$)"), "--chain ROOT,TIP"),
    (re.compile(rf"\bengine={_quoted(1)}"), r"--engine \2"),
    (re.compile(rf"\btorque_limit={_quoted(1)}"), r"--torque-limit \2"),
    (re.compile(r"\btorque_limit \('urdf' or values\)"), "--torque-limit urdf (or values)"),
    (re.compile(rf"\banti_windup={_quoted(1)}"), r"--anti-windup \2"),
    (re.compile(r"\banti_windup=True\b"), "--anti-windup recommended"),
    (re.compile(r"\bpackage_dirs \(--package-dir\)"), "--package-dir"),
    (re.compile(r"\blog_every=(\d+)"), r"--log-every \1"),
    (re.compile(r"\ba shorter duration\b"), "a shorter --duration"),
    (re.compile(r"\badd (\w+) to the controllers\b"), r"add \1 to --controllers"),
    (re.compile(r"\bcertify (checks|replays)\b"), r"--certify \1"),
    (re.compile(r"\ba horizon of at most\b"), "a --horizon of at most"),
    (
        re.compile(r"\bmodel_error or the uncertainty's inertia_scale/payload"),
        "--model-error or --inertia-scale/--payload",
    ),
)


def cli_wording(message: str) -> str:
    """``message`` with its Python hints written as command-line options."""
    for pattern, replacement in _RULES:
        message = pattern.sub(replacement, message)
    return message
