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
import warnings
from collections.abc import Mapping
from typing import Any

import numpy as np

from .._describe import describe
from ..errors import InvalidInputError
from ..model.provenance import dynamics_digest
from .objective import RateConstraint
from .space import paper_point
from .storage import masked, open_study

__all__ = ["ensure_paper_trial", "open_tune_study", "reference_digest", "tune_identity"]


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


def open_tune_study(
    optuna: Any,
    storage: Any,
    name: str,
    key: str,
    config: Mapping[str, Any],
    space: Mapping[str, Any],
    seed: int,
    parallel: int,
    allowed: float | None = None,
) -> Any:
    """The Optuna study of this tune in ``storage``: new, or continued; trial 0 the paper's.

    A study of that name holding another tune (another key) is refused; the paper's trial is
    enqueued again when a killed tune left it unfinished
    (:func:`~afbdsc_nlink.tuning.identity.ensure_paper_trial`).
    """
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", optuna.exceptions.ExperimentalWarning)
        # Optuna 5 keeps a trial's constraints on the trial (``set_constraint``, in _search);
        # before it, the sampler asks its constraints_func.
        constrained: dict[str, Any] = {}
        if allowed is not None and not hasattr(optuna.trial.Trial, "set_constraint"):
            constrained["constraints_func"] = RateConstraint(allowed)
        sampler = optuna.samplers.TPESampler(seed=seed, constant_liar=parallel > 1, **constrained)
    optuna.logging.set_verbosity(optuna.logging.WARNING)

    def create(where: Any) -> Any:
        return optuna.create_study(
            storage=where, study_name=name, directions=["minimize", "minimize"],
            sampler=sampler, load_if_exists=True,
        )  # fmt: skip

    def setup(study: Any) -> None:
        held = study.user_attrs.get("config_key")
        if held is None:
            study.set_user_attr("config_key", key)
            study.set_user_attr("config", json.loads(json.dumps(config, default=repr)))
            study.set_user_attr("objectives", ["error_p95", "tv_median"])
        elif held != key:
            raise InvalidInputError(
                f"storage {masked(storage)!r} holds a study {name!r} of another tune (other "
                "robot, reference, plants, space or timing); give another study_name or storage",
                field="storage",
            )
        ensure_paper_trial(study, paper_point(space, config["controller"]), optuna)  # if killed

    return open_study(optuna, storage, create, setup)
