"""A finished (or resumed) tune: :class:`Tuning`, its trials' table, the best gains, files.

The best trial is picked from the Pareto front by the least error objective (the 95th
percentile of ``max |e|``), ties broken by the least ``TV(τ)``: the trial of least error is
always on the front, so the rule is that trial.
"""

from __future__ import annotations

import dataclasses
import json
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .._outputs import RunFolder, write_text_atomic
from ..control import AfbdscGains, AfbdscSettings
from ..errors import InvalidInputError
from ..sim.uncertainty import Uncertainty
from ..study.study import Study, require_sweep_extra, write_parquet_atomic
from .config import signals_of, uncertainty_of
from .gains_file import gains_document, write_gains_file
from .objective import rate_constraint
from .saved import document_of, load_study, storage_for
from .space import gains_of, spec_of
from .storage import masked, storage_of_file

__all__ = ["SAVED_FILES", "Tuning"]

#: The files :meth:`Tuning.save` writes (besides its manifest).
SAVED_FILES = frozenset({"tuning.json", "gains.json", "trials.parquet"})

#: The columns of :attr:`Tuning.table` besides the parameters (``param_<name>``).
TABLE_COLUMNS = (
    "number", "state", "error_p95", "tv_median", "pareto", "best", "paper", "stage_errors",
    "plants_run", "feasible_plants", "diverged", "within_1e-2", "wall_s", "rate_exceeded",
    "max_tau_rate_p95",
)  # fmt: skip


@dataclass(eq=False)
class Tuning:
    """The result of :func:`~afbdsc_nlink.tuning.tune`.

    Attributes
    ----------
    study : optuna.Study or None
        The study (in its storage); None after :meth:`load` of an in-memory tune.
    config : dict
        What the tune was (robot, plants, timing, controller, space, stages).
    space : dict
        The search space the trials were drawn from.
    robot, q_d, uncertainty : optional
        What :meth:`validate` runs again (a loaded tune: the robot by name or path).
    storage : str or None
        The storage URL (with its password: held here, never written or shown; ``repr``,
        :meth:`save` and every message hide it).
    """

    study: Any
    config: dict[str, Any]
    space: dict[str, Any]
    robot: Any = None
    q_d: Any = None
    uncertainty: Uncertainty | None = None
    storage: str | None = None
    _table: Any = field(default=None, repr=False)

    # --- the trials --------------------------------------------------------------------
    @property
    def table(self) -> Any:
        """One row per trial: ``number``, ``state``, ``param_*``, the objectives, the stages.

        ``error_p95`` [rad] and ``tv_median`` [N·m] are NaN for a pruned or failed trial (its
        ``stage_errors`` hold the error after each stage it ran); ``pareto`` marks the Pareto
        front, ``best`` the trial of :attr:`best_gains`, ``paper`` the paper's gains.
        """
        if self.study is None:
            return self._table
        pd = require_sweep_extra()
        trials = self.study.get_trials(deepcopy=False)
        front = {t.number for t in _front(self.study)}
        best = self._best_number()
        rows = []
        for t in trials:
            attrs = t.user_attrs
            row: dict[str, Any] = {
                "number": t.number,
                "state": t.state.name,
                "error_p95": t.values[0] if t.values else np.nan,
                "tv_median": t.values[1] if t.values else np.nan,
                "pareto": t.number in front,
                "best": t.number == best,
                "paper": bool(attrs.get("paper", False)),
                "stage_errors": json.dumps(attrs.get("stage_errors", [])),
            }
            for k in ("plants_run", "feasible_plants", "diverged", "within_1e-2", "wall_s",
                      "rate_exceeded", "max_tau_rate_p95"):  # fmt: skip
                row[k] = attrs.get(k, np.nan)
            for name in self.space:
                if isinstance(self.space[name], tuple | list):
                    row[f"param_{name}"] = t.params.get(name)
            rows.append(row)
        return pd.DataFrame(rows)

    def _completed(self) -> list[Any]:
        from optuna.trial import TrialState

        return list(self.study.get_trials(deepcopy=False, states=(TrialState.COMPLETE,)))

    def _best_number(self) -> int | None:
        done = self._completed() if self.study is not None else []
        if not done:
            return None
        allowed = self.config.get("max_rate_exceeded")  # the constraint: feasible ones first
        if allowed is not None:
            done = [t for t in done if rate_constraint(t.user_attrs, allowed) <= 0] or done
        return min(done, key=lambda t: (t.values[0], t.values[1], t.number)).number

    def _best_point(self) -> dict[str, Any]:
        if self.study is None:
            return dict(self.config["best_point"])
        number = self._best_number()
        if number is None:
            raise InvalidInputError("the tune has no completed trial yet: no best gains")
        params = self.study.trials[number].params
        fixed = {k: v for k, v in self.space.items() if not isinstance(v, tuple | list)}
        return {**fixed, **params}

    @property
    def best_values(self) -> tuple[float, float]:
        """The best trial's ``(error_p95 [rad], tv_median [N·m])`` on the training plants."""
        if self.study is None:
            return tuple(self.config["best_values"])  # type: ignore[return-value]
        number = self._best_number()
        if number is None:
            raise InvalidInputError("the tune has no completed trial yet")
        values = self.study.trials[number].values
        return float(values[0]), float(values[1])

    @property
    def best_gains(self) -> Any:
        """The gains of the best trial (least error on the Pareto front, then least TV).

        Of the tuned controller's type: ``AfbdscGains`` for the AFBDSC and BAFC,
        ``SlotineLiGains`` for ``slotine_li``, ``SlidingModeGains`` for ``sliding_mode``.
        """
        return gains_of(self.config["controller"], self._best_point())[0]

    @property
    def best_settings(self) -> AfbdscSettings | None:
        """The settings of the best trial (None for a controller without settings)."""
        return gains_of(self.config["controller"], self._best_point())[1]

    @property
    def paper_values(self) -> tuple[float, float] | None:
        """The paper's gains' objectives on the training plants (trial 0), if it ran."""
        if self.study is None:
            value = self.config.get("paper_values")
            return None if value is None else (float(value[0]), float(value[1]))
        for t in self._completed():
            if t.user_attrs.get("paper"):
                return float(t.values[0]), float(t.values[1])
        return None

    # --- held-out plants -----------------------------------------------------------------
    def validate(
        self,
        runs: int | None = None,
        seed: int | None = None,
        *,
        torque_limit: Any = "tune",
        executor: Any = None,
        workers: int | None = None,
        progress: bool = False,
    ) -> Study:
        """A :class:`~afbdsc_nlink.study.Study` of the paper's and the tuned gains.

        On held-out plants: ``runs`` (default the tune's) draws of the tune's uncertainty
        with ``seed`` (default the tune's + 1, other plants than the training ones). The
        table's ``controller`` is ``"<name> paper"`` or ``"<name> tuned"`` ("paper" is the
        documented defaults of a controller with its own gains class, ``slotine_li``'s);
        ``torque_limit`` defaults to the tune's (``None``: not clipped; the tuned settings then
        run without their anti-windup scheme, which acts on the actuators' limits).
        """
        from ..study import sweep

        pd = require_sweep_extra()
        robot = self.robot if self.robot is not None else self.config.get("source")
        if robot is None:
            raise InvalidInputError(
                "this tune was loaded without its robot (a Robot object, not a name or path); "
                "set tuning.robot = load_robot(...) first"
            )
        if self.q_d is None and not self.config.get("default_reference", True):
            raise InvalidInputError(
                "this tune ran a reference of yours; set tuning.q_d to it before validate"
            )
        uncertainty = self.uncertainty or uncertainty_of(self.config["uncertainty"])
        limit = self.config["torque_limit"] if torque_limit == "tune" else torque_limit
        name = self.config["controller"]
        common = dict(
            runs=self.config["runs"] if runs is None else runs,
            seed=self.config["seed"] + 1 if seed is None else seed,
            uncertainty=uncertainty, controllers=(name,), torque_limit=limit,
            dt=self.config["dt"], t_settle=self.config["t_settle"], executor=executor,
            workers=workers, progress=progress, **signals_of(self.config),
        )  # fmt: skip
        tables: list[Any] = []
        info: dict[str, Any] = {}
        tuned = self.best_settings
        if tuned is not None and limit is None and tuned.anti_windup is not None:
            tuned = dataclasses.replace(tuned, anti_windup=None)  # no limits to act on
        if tuned is None:  # a controller with its own gains class: its defaults, then the best
            defaults = gains_of(name, {})[0]
            cases: tuple[tuple[str, Any, Any], ...] = (
                ("paper", defaults, None), ("tuned", self.best_gains, None),
            )  # fmt: skip
        else:
            cases = (("paper", AfbdscGains(), AfbdscSettings()),
                     ("tuned", self.best_gains, tuned))  # fmt: skip
        for label, gains, settings in cases:
            if settings is None:
                spec = spec_of(name, dataclasses.asdict(gains))
                study = sweep(robot, self.q_d, self.config["duration"],
                              **{**common, "controllers": (spec,)})  # type: ignore[arg-type]  # fmt: skip
            else:
                study = sweep(robot, self.q_d, self.config["duration"], gains=gains,
                              settings=settings, **common)  # type: ignore[arg-type]  # fmt: skip
            table = study.table.copy()
            table["controller"] = f"{name} {label}"
            tables.append(table)
            info = {**study.info, **{k: v for k, v in info.items() if k.startswith("gains_")}}
            info[f"gains_{label}"] = gains_document(gains, settings, name)
        info["controllers"] = [f"{name} paper", f"{name} tuned"]
        return Study(pd.concat(tables, ignore_index=True), info)

    # --- figures -------------------------------------------------------------------------
    def plot_history(self) -> Any:
        """A Figure: each trial's error objective, the pruned ones, the best so far."""
        from .figures import plot_history

        return plot_history(self.table)

    def plot_pareto(self) -> Any:
        """A Figure: error against TV(τ) of the completed trials, the front, the best."""
        from .figures import plot_pareto

        return plot_pareto(self.table)

    # --- files ---------------------------------------------------------------------------
    def save(self, folder: str | os.PathLike[str], *, overwrite: bool = False) -> Path:
        """Write ``tuning.json``, ``gains.json`` and ``trials.parquet`` to ``folder``, as a whole.

        The files are written into a new folder beside ``folder`` that then replaces it
        (:class:`~afbdsc_nlink._outputs.RunFolder`, with a manifest of what it wrote): a save
        over a previous one never mixes the two tunes' files, and a save that fails or is
        interrupted leaves the previous folder as it was. The study itself lives in its
        storage. A save replaces the folder as a whole: over a ``tune`` command's ``--out``,
        its figures and reports (``history``, ``pareto``, ``report.md``, ``report.json``) go
        with the rest. A folder an earlier version of this method wrote (exactly these three
        files, no manifest) is a previous save, replaced.

        Parameters
        ----------
        folder : path
            The folder (created with its parents); not the current folder, one holding it,
            the home folder or the root, which a save would empty.
        overwrite : bool
            Replace a folder that holds files no save or command of this package wrote
            (they are deleted); without it such a folder is refused.

        Raises
        ------
        InvalidInputError
            With ``field="folder"``: ``folder`` is a file, the root, the home or current
            folder, or holds files this package did not write (without ``overwrite``). With
            ``field="storage"``, even with ``overwrite``: the tune's SQLite storage file is
            inside ``folder`` (the save would delete it) or holds it.
        """
        target = RunFolder(Path(folder), "Tuning.save", overwrite=overwrite,
                           flag="Tuning.save: folder", earlier=SAVED_FILES)  # fmt: skip
        target.check_apart(
            storage_of_file(self.storage), "storage", "a tune's database", field="storage"
        )
        with target as out:
            self.write_into(out)
        return Path(folder)

    def write_into(self, folder: str | os.PathLike[str]) -> None:
        """Write ``tuning.json``, ``gains.json`` and ``trials.parquet`` into ``folder``.

        Each file through a temporary file renamed into place, the folder as it is: what
        :meth:`save` writes into its new folder, and what the ``tune`` command writes into
        the folder it has open (:class:`~afbdsc_nlink._outputs.RunFolder`), beside its
        figures.

        Parameters
        ----------
        folder : path
            An existing folder.
        """
        pd = require_sweep_extra()
        import pyarrow as pa
        import pyarrow.parquet as pq

        doc = {
            "config": self.config,
            "space": {k: list(v) if isinstance(v, tuple) else v for k, v in self.space.items()},
            "storage": masked(self.storage),  # the password never reaches the file
            "study_name": None if self.study is None else self.study.study_name,
            "best_point": self._best_point(),
            "best_values": list(self.best_values),
            "paper_values": None if self.paper_values is None else list(self.paper_values),
        }
        table = pa.Table.from_pandas(pd.DataFrame(self.table), preserve_index=False)
        out = Path(folder)
        write_text_atomic(out / "tuning.json", json.dumps(doc, indent=2, default=repr) + "\n")
        write_gains_file(
            out / "gains.json", self.best_gains, self.best_settings,
            self.config["controller"], tuned_under=self._tuned_under(),
        )  # fmt: skip
        write_parquet_atomic(table, out / "trials.parquet", pq)

    def _tuned_under(self) -> dict[str, Any]:
        """What the gains were tuned under, for ``gains.json``: torque limit, ``dt``, ``t_settle``.

        The limit is ``"urdf"`` when it is the robot's URDF effort limits (what ``urdf``
        resolves to on this robot, float for float), else its values [N·m] or None, so that
        ``track --gains`` on the same robot runs under the same limit.
        """
        config = self.config
        limit = config.get("torque_limit")
        if limit is not None and self.robot is not None:
            urdf = [float(v) for v in np.asarray(self.robot.effort_limit, dtype=float)]
            limit = "urdf" if [float(v) for v in limit] == urdf else list(limit)
        return {"torque_limit": limit, "dt": config["dt"], "t_settle": config["t_settle"]}

    @classmethod
    def load(cls, folder: str | os.PathLike[str], storage: str | None = None) -> Tuning:
        """Read a folder written by :meth:`save` (the study from its storage, if any).

        Parameters
        ----------
        folder : str or path
            What :meth:`save` wrote.
        storage : str, optional
            The storage URL, password included, when ``tuning.json`` holds it masked
            (``postgresql://bob:***@host/db``); default: the environment variable
            ``AFBDSC_NLINK_TUNE_STORAGE`` (:data:`~afbdsc_nlink.tuning.storage.STORAGE_ENV`),
            else the file's own copy.

        Raises
        ------
        InvalidInputError
            Naming the file: no ``tuning.json``, one that is not a tune's JSON (truncated,
            edited), a SQLite storage file that no longer exists, a storage that does not
            hold the study, a masked URL with no storage given, or an unreadable
            ``trials.parquet``.
        """
        require_sweep_extra()
        import pyarrow.parquet as pq

        p = Path(folder)
        path = p / "tuning.json"
        if not path.is_file():
            raise InvalidInputError(f"No tuning in {p} (no tuning.json)")
        doc = document_of(path)
        space = {k: tuple(v) if _is_range(v) else v for k, v in doc["space"].items()}
        config = dict(doc["config"])
        config["best_point"] = doc["best_point"]
        config["best_values"] = doc["best_values"]
        config["paper_values"] = doc["paper_values"]
        study = None
        url = storage_for(path, doc.get("storage"), storage)
        if url is not None:
            study = load_study(path, doc.get("study_name"), url)
        try:
            table = pq.read_table(p / "trials.parquet").to_pandas()
        except Exception as exc:  # pyarrow's ArrowInvalid, OSError, ...: the file is damaged
            raise InvalidInputError(
                f"{p / 'trials.parquet'} cannot be read as the tune's trials: {exc}"
            ) from exc
        return cls(study=study, config=config, space=space, storage=url,
                   _table=table)  # fmt: skip

    def __repr__(self) -> str:
        count = len(self.table) if self.table is not None else 0
        return (
            f"Tuning(robot={self.config.get('robot')!r}, controller="
            f"{self.config.get('controller')!r}, trials={count})"
        )


def _is_range(value: Any) -> bool:
    return (
        isinstance(value, list)
        and len(value) == 3
        and value[2] in ("log", "linear")
        and all(isinstance(v, int | float) for v in value[:2])
    )


def _front(study: Any) -> list[Any]:
    try:
        return list(study.best_trials)
    except (RuntimeError, ValueError):
        return []
