"""A study's sensing and actuation as its runs take them: :func:`signal_rows`.

One place for ``track`` (run 0) and a study's batches (run ``r``), so that a study's row is
its run to the last bit, noise and all.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace

from ..errors import InvalidInputError
from .actuation import Actuation
from .sensing import Sensing
from .uncertainty import PlantDraw

__all__ = ["check_delays", "signal_rows"]


def signal_rows(
    sensing: Sensing | None,
    actuation: Actuation | None,
    runs: Sequence[int | None],
    draws: Sequence[PlantDraw] | None = None,
    horizon: int | None = None,
) -> tuple[tuple[Sensing, ...] | None, tuple[Actuation, ...] | None]:
    """One study's sensing and actuation as its rows take them: each run's own seed.

    Run ``r`` gets ``sensing.for_run(r)`` and ``actuation.for_run(r)``, so its noise does not
    depend on the batch it falls in (a run ``None``, ``track``'s one run, takes the seeds as
    given: row ``r`` of a study is ``track`` with ``sensing.for_run(r)``), plus its draw's
    ``q_noise``, ``dq_noise``, ``sensing_delay`` and ``actuation_delay`` (the ranges of
    ``Uncertainty``; a delay rounded to whole samples). Settings perfect for every run give
    None (nothing is applied).

    With ``horizon`` (the run's control samples), a delay longer than the run is refused: no
    measurement or command would ever arrive, and its buffer would be that long.

    Raises
    ------
    InvalidInputError
        A delay above ``horizon``: ``.field`` ``sensing.delay``, ``actuation.delay`` or the
        uncertainty's ``sensing_delay`` / ``actuation_delay`` that made it.
    """
    base_s = Sensing() if sensing is None else sensing
    base_a = Actuation() if actuation is None else actuation
    rows_s, rows_a = [], []
    for i, r in enumerate(runs):
        d = PlantDraw() if draws is None else draws[i]
        rows_s.append(
            replace(
                base_s if r is None else base_s.for_run(r), q_noise=base_s.q_noise + d.q_noise,
                dq_noise=base_s.dq_noise + d.dq_noise,
                delay=base_s.delay + int(round(d.sensing_delay)),
            )
        )  # fmt: skip
        rows_a.append(
            replace(
                base_a if r is None else base_a.for_run(r),
                delay=base_a.delay + int(round(d.actuation_delay)),
            )
        )
        if horizon is not None:
            _within(horizon, rows_s[-1].delay, base_s.delay, "sensing", d.sensing_delay, r)
            _within(horizon, rows_a[-1].delay, base_a.delay, "actuation", d.actuation_delay, r)
    return (
        None if all(s.perfect for s in rows_s) else tuple(rows_s),
        None if all(a.perfect for a in rows_a) else tuple(rows_a),
    )


def _within(horizon: int, delay: int, base: int, what: str, drawn: float, run: int | None) -> None:
    if delay <= horizon:
        return
    name, value = (f"{what}.delay", base) if base > horizon else (f"uncertainty.{what}_delay",
                                                                   drawn)  # fmt: skip
    which = "the run" if run is None else f"run {run}"
    raise InvalidInputError(
        f"{which}: a {what} delay of {delay} samples is longer than the run ({horizon} "
        f"control samples): nothing would ever arrive; give {name} <= {horizon}",
        field=name, value=value,
    )  # fmt: skip


def check_delays(
    sensing: Sensing | None,
    actuation: Actuation | None,
    draws: Sequence[PlantDraw],
    horizon: int,
) -> None:
    """Refuse, before a study runs, a run's delay longer than the run (as :func:`signal_rows`).

    Builds no settings (cheap for a study of many runs); raises the error
    :func:`signal_rows` would raise for the first such run.
    """
    base_s = 0 if sensing is None else sensing.delay
    base_a = 0 if actuation is None else actuation.delay
    for r, d in enumerate(draws):
        _within(horizon, base_s + int(round(d.sensing_delay)), base_s, "sensing",
                d.sensing_delay, r)  # fmt: skip
        _within(horizon, base_a + int(round(d.actuation_delay)), base_a, "actuation",
                d.actuation_delay, r)  # fmt: skip
