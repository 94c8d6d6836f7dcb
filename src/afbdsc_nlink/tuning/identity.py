"""What a tune is, as a key: the robot's dynamics, the reference by value, never an address.

A tune study in a storage is found again by its key (:func:`tune_identity`): a SHA-256 digest
of the tune's description, which holds the robot's dynamics digest
(:func:`~afbdsc_nlink.model.provenance.dynamics_digest`: inertias, limits, joints, gravity,
chain, locked joints) and the reference by value (a digest of its samples ``q_d``, ``q̇_d``,
``q̈_d`` on the run's grid, beside its description without any object's address). So the
same call resumes its study, whatever object spells the reference, and a URDF edited at the
same path, another ``Robot`` of the same name or another reference is another tune.

:func:`ensure_paper_trial` puts the paper's gains back in the queue of a study whose trial 0
never finished (a tune killed while it ran): its report's paper baseline is never empty.
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Mapping
from typing import Any

import numpy as np

from .._describe import describe
from ..model.provenance import dynamics_digest

__all__ = ["ensure_paper_trial", "reference_digest", "tune_identity"]


def reference_digest(samples: tuple[np.ndarray, np.ndarray, np.ndarray]) -> str:
    """SHA-256 of a reference's ``(q_d, q̇_d, q̈_d)`` samples, each ``(K, n)`` (exact bits)."""
    digest = hashlib.sha256()
    for part in samples:
        array = np.ascontiguousarray(part, dtype=float)
        digest.update(repr(array.shape).encode())
        digest.update(array.tobytes())
    return digest.hexdigest()


def tune_identity(
    model: Any,
    source: Any,
    reference: Any,
    samples: tuple[np.ndarray, np.ndarray, np.ndarray],
    described: Mapping[str, Any],
) -> tuple[dict[str, Any], str]:
    """``(config, key)`` of a tune: its description and the digest the study is found by.

    Parameters
    ----------
    model : Robot
        The robot the trials run (its dynamics enter as :func:`dynamics_digest`).
    source : str or Robot
        What the tune was given (a name or path is kept, for ``validate`` after ``load``).
    reference : Reference
        The trials' reference; its description (no address) is kept for the reader, not
        keyed: two functions of other names and the same values are one reference.
    samples : tuple of 3 (K, n) arrays
        ``q_d``, ``q̇_d`` and ``q̈_d`` on the run's grid [rad, rad/s, rad/s²]: the reference
        by value, what the key holds of it.
    described : mapping
        Everything else the trials depend on (timing, plants, controller, space, stages,
        version), JSON-able.

    Returns
    -------
    config : dict
        The description stored with the study and in ``tuning.json``.
    key : str
        64 hex digits.
    """
    config: dict[str, Any] = {
        "robot": model.name,
        "source": source if isinstance(source, str) else None,
        "robot_digest": dynamics_digest(model),
        "reference": describe(reference),
        "reference_digest": reference_digest(samples),
        **described,
    }
    keyed = {k: v for k, v in config.items() if k != "reference"}  # by value: the digest
    text = json.dumps(keyed, sort_keys=True, default=repr)
    return config, hashlib.sha256(text.encode()).hexdigest()


def ensure_paper_trial(study: Any, first: Mapping[str, Any] | None, optuna: Any) -> bool:
    """Queue the paper's gains unless a trial of them is waiting or has finished.

    A trial of the paper's gains that failed (the tune was interrupted while it ran) or was
    left running (the process was killed) is run again on resume. Returns whether a trial
    was queued. ``first`` is :func:`~afbdsc_nlink.tuning.space.paper_point` (None: the space
    does not hold the paper's gains; nothing is queued).
    """
    if first is None:
        return False
    state = optuna.trial.TrialState
    kept = (state.COMPLETE, state.PRUNED, state.WAITING)
    for trial in study.get_trials(deepcopy=False):
        attrs = trial.user_attrs
        if attrs.get("paper") and (trial.state in kept or "refused" in attrs):
            return False
    study.enqueue_trial(dict(first), user_attrs={"paper": True})
    return True
