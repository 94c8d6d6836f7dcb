"""What a compiled (numba) AFBDSC law would give, and whether it keeps the numpy path's bits.

Run: ``python benchmarks/compiled_probe.py [bits] [loop] [speed] [compile] [callgrind]
[steps]`` (all six without arguments; ``callgrind`` and ``steps`` take 20–40 minutes on a
loaded 2-core machine). It needs numba (``pip install numba``), which the library does not
depend on; without it the script says so and exits with status 2.

The probe, not shipped code. ``law_step`` (``compiled_kernel.py``) is a numba
``@njit(cache=True)`` transcription of :class:`afbdsc_nlink.control.fused.FusedLaw` for
``per_joint`` networks, the filtered law (AFBDSC), ``finite_difference`` q̈ and the ``sign``
robust term, without leakage, projection or anti-windup (the defaults): eqs. 16–26 element by
element, in the numpy path's order of operations. It is fed the law's inputs recorded along
a real ``track`` of Panda (default gains, inertias x1.3, ``d = 0.5 sin 2t``) and replayed
open-loop: at each recorded sample both implementations start from the same state, so a
difference does not compound.

* ``bits``: per output (``u``, ``τ = RNEA(q, q̇, u)``, ``α̇``, ``s``, the new ``α``, the new
  weights ``θ``) and per intermediate (the memberships' exponentials, their sum, the
  memberships, ``ψ``, ``φ̂``), the fraction of samples bit-identical and the largest relative
  difference, for the kernel's three ways to sum ``θ·ψ`` (``dot``): ``seq`` (left to right),
  ``lanes2`` (numpy's einsum inner loop as compiled for x86-64's SSE baseline: two lanes,
  blocks of eight, then the lanes added) and ``lanes4`` (the same loop at AVX2's width).
  The first intermediate that differs names the operation. Also a ``fastmath`` build of
  the kernel (LLVM free to contract ``a*b + c`` into an FMA and to reassociate), and whether
  the default build's machine code holds any FMA instruction.
* ``loop``: whole runs with the kernel in place of ``FusedLaw``'s two methods (patched in
  this process only): a 2 s Panda ``track`` and ``benchmarks/instructions.py``'s
  ``batch128_payload`` batch for 0.2 s, every array of their results compared bit for bit
  with the library's; and again with the left-to-right ``φ̂``, a control that the comparison
  sees a difference.
* ``speed``: wall time per call of the law (control + advance), numpy and kernel
  interleaved, one run ``(7,)`` and a batch ``(128, 7)``.
* ``compile``: the first call's compile time in a fresh process with an empty cache, and
  the load time from that cache in a second fresh process.
* ``callgrind``: instructions per call of the law under valgrind's callgrind (as
  ``benchmarks/instructions.py`` counts: the difference of two runs' dumps over the
  difference of their calls), numpy path and kernel, one run and the batch of 128.
* ``steps``: instructions per whole step of ``instructions.py``'s ``panda`` and
  ``batch128_payload`` cases, the library's law and the kernel in the loop.
"""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

try:
    import numba
    from numba import njit
except ImportError:  # the probe measures numba: nothing to do without it
    print("compiled_probe.py needs numba (pip install numba); nothing measured", file=sys.stderr)
    raise SystemExit(2) from None

sys.path.insert(0, str(Path(__file__).resolve().parent))  # its kernel and instructions.py
from compiled_kernel import (  # noqa: E402
    DOT_MODES,
    LOOP_LANES,
    kernel_in_the_loop,
    law_step,
    law_step_fast,
)

#: Samples recorded along the Panda run (1 kHz): 2 s.
SAMPLES = 2000
#: The batch of the speed and callgrind cases.
BATCH = 128


# --- the recorded run ------------------------------------------------------------------------
def _robot_and_reference():
    import afbdsc_nlink as A

    robot = A.load_robot("panda")
    return A, robot, A.default_reference(robot)


def record(samples: int = SAMPLES) -> tuple[object, list[tuple]]:
    """The law's inputs at every sample of a Panda ``track``: ``(params, [inputs, ...])``."""
    from afbdsc_nlink.control import fused

    A, robot, ref = _robot_and_reference()
    seen: list[tuple] = []
    params: list[object] = []
    original = fused.FusedLaw.control

    def recording(self, st, q, dq, q_d, dq_d, ddq_d):
        if not params:
            params.append(self.p)
        seen.append(
            (st.k, st.alpha.copy(), st.dq_prev.copy(), st.theta.copy(),
             *(np.array(v, dtype=float) for v in (q, dq, q_d, dq_d, ddq_d)))
        )  # fmt: skip
        return original(self, st, q, dq, q_d, dq_d, ddq_d)

    fused.FusedLaw.control = recording  # type: ignore[method-assign]
    try:
        A.track(robot, ref, samples * 1e-3, model_error=0.3, disturbance=0.5, t_settle=0.0)
    finally:
        fused.FusedLaw.control = original  # type: ignore[method-assign]
    p = params[0]
    assert p.structure == "per_joint" and p.filtered and p.robust == "sign"
    assert p.acceleration == "finite_difference" and p.decay == 1.0 and p.theta_max is None
    return p, seen


def numpy_step(p, law, rec) -> dict:
    """The library's fused law on one recorded sample, and its intermediates (a replica)."""
    from afbdsc_nlink.control.law import LawState

    k, alpha, dq_prev, theta, q, dq, q_d, dq_d, ddq_d = rec
    st = LawState.zeros(p)
    st.k, st.alpha, st.dq_prev, st.theta = k, alpha.copy(), dq_prev.copy(), theta.copy()
    u, _, alpha_dot, s, psi = law.control(st, q, dq, q_d, dq_d, ddq_d)
    out = {"u": u.copy(), "alpha_dot": alpha_dot.copy(), "s": s.copy(), "psi": psi.copy()}
    out["zexp"], out["rowsum"], out["mu"], out["phi"] = _replica(p, law, rec)
    law.advance(st, (u, _, alpha_dot, s, psi), dq)
    out["alpha"], out["theta"] = st.alpha.copy(), st.theta.copy()
    return out


def _replica(p, law, rec):
    """fused.py's basis, op by op, keeping what it overwrites (exp, sum, memberships, φ̂)."""
    k, alpha, dq_prev, theta, q, dq, *_ = rec
    n = p.n
    acc = (dq - dq_prev) / law._dt if k else np.zeros_like(dq)
    x = np.concatenate([q, dq, acc])
    z = np.subtract(x[None, :], p.centres_t)
    np.multiply(z, p.inv_w, z)
    np.multiply(z, z, z)
    row = np.minimum.reduce(z, axis=-2)
    z = np.subtract(row[None, :], z)
    np.exp(z, z)
    zexp = z.copy()
    total = np.add.reduce(z, axis=-2)
    mu = z / total[None, :]
    L = p.centres_t.shape[0]
    psi = np.empty((p.networks, n, L, L))  # C order, as fused.py's buffer: einsum's loop
    np.multiply(mu.T[None, :n, :, None], mu.T[n:, :].reshape(p.networks, n, 1, L), psi)
    rows = psi.reshape(-1, L * L)  # contiguous rows (a strided view would sum in another order)
    phi = np.einsum("ij,ij->i", theta.reshape(-1, L * L), rows).reshape(p.networks, n)
    return zexp, total, mu, phi


def kernel_step(p, rec, lanes: int, fn=None) -> dict:
    """The kernel on one recorded sample (batch of 1)."""
    k, alpha, dq_prev, theta, q, dq, q_d, dq_d, ddq_d = rec
    n, m = p.n, p.networks
    L, inputs = p.centres_t.shape
    th = theta.copy()[None]
    o = {
        "u": np.empty((1, n)), "alpha_dot": np.empty((1, n)), "s": np.empty((1, n)),
        "alpha": np.empty((1, n)), "zexp": np.empty((1, L, inputs)),
        "rowsum": np.empty((1, inputs)), "mu": np.empty((1, L, inputs)),
        "psi": np.empty((1, m, n, L * L)),
        "phi": np.empty((1, m, n)),
    }  # fmt: skip
    fn = law_step if fn is None else fn
    fn(q[None], dq[None], q_d[None], dq_d[None], ddq_d[None], k, alpha[None], dq_prev[None], th,
       p.k1, p.k2, p.tau_f, p.rho, p.rates, np.full(n, p.dt), p.centres_t, p.inv_w, lanes,
       o["u"], o["alpha_dot"], o["s"], o["alpha"], o["zexp"], o["rowsum"], o["mu"], o["psi"],
       o["phi"])  # fmt: skip
    out = {key: v[0] for key, v in o.items()}
    out["psi"] = out["psi"].reshape(m, n, L * L)
    out["theta"] = th[0]
    return out


#: The outputs and intermediates compared, in the order the law computes them.
COMPARED = ("zexp", "rowsum", "mu", "psi", "phi", "u", "tau", "alpha_dot", "s", "alpha",
            "theta")  # fmt: skip


def bits(samples: int = SAMPLES) -> dict:
    """Per output and mode: fraction of samples bit-identical, max relative difference."""
    from afbdsc_nlink.control.fused import FusedLaw

    _, robot, _ = _robot_and_reference()
    p, recs = record(samples)
    law = FusedLaw(p)
    ref = []
    for rec in recs:
        o = numpy_step(p, law, rec)
        o["tau"] = robot.inverse_dynamics(rec[4], rec[5], o["u"])
        ref.append(o)
    # the replica of the basis is the library's: its ψ and φ̂ are the buffers', bit for bit
    if not all(_check_psi_buffer(p, law, rec) for rec in recs[::50]):
        raise RuntimeError("the replica of fused.py's basis does not give its bits")
    result: dict = {"samples": len(recs)}
    modes: list = [(name, lanes, None) for name, lanes in DOT_MODES.items()]
    modes.append(("lanes2+fastmath", 2, law_step_fast))
    for name, lanes, fn in modes:
        same = {key: 0 for key in COMPARED}
        worst = {key: 0.0 for key in COMPARED}
        first: dict[str, int] = {}
        for o, rec in zip(ref, recs, strict=True):
            kq = kernel_step(p, rec, lanes, fn)
            kq["tau"] = robot.inverse_dynamics(rec[4], rec[5], kq["u"])
            differed = None
            for key in COMPARED:
                a, b = o[key], kq[key]
                if np.array_equal(a.view(np.int64), b.view(np.int64)):
                    same[key] += 1
                else:
                    differed = differed or key
                    scale = np.maximum(np.abs(a), np.finfo(float).tiny)
                    worst[key] = max(worst[key], float(np.max(np.abs(a - b) / scale)))
            if differed is not None:
                first[differed] = first.get(differed, 0) + 1
        result[name] = {
            "identical": {key: same[key] / len(recs) for key in COMPARED},
            "max_rel": worst,
            "first_differs": first,
        }
    # numba shows no machine code of a function loaded from its cache: the same source and
    # flags compiled afresh, for the count of fused multiply-adds and the exp it calls
    fresh = njit(cache=False, fastmath=False)(law_step.py_func)
    kernel_step(p, recs[5], 2, fresh)
    asm = fresh.inspect_asm(fresh.signatures[0])
    fast_asm = law_step_fast.inspect_asm(law_step_fast.signatures[0])
    fma = r"\bvfn?m(?:add|sub)\w*[sp]d\b"
    result["fma_instructions"] = len(re.findall(fma, asm))
    result["fma_instructions_fastmath"] = len(re.findall(fma, fast_asm))
    result["exp_calls"] = sorted({c.strip() for c in re.findall(r"call\w*\s+[^\n]*exp[^\n]*", asm)})
    return result


def _check_psi_buffer(p, law, rec) -> bool:
    """The replica's ψ is the library's buffer's, bit for bit (the replica is faithful)."""
    from afbdsc_nlink.control.law import LawState

    k, alpha, dq_prev, theta, q, dq, q_d, dq_d, ddq_d = rec
    st = LawState.zeros(p)
    st.k, st.alpha, st.dq_prev, st.theta = k, alpha.copy(), dq_prev.copy(), theta.copy()
    u, _, _, _, psi = law.control(st, q, dq, q_d, dq_d, ddq_d)
    zexp, total, mu, phi = _replica(p, law, rec)
    L = p.centres_t.shape[0]
    n = p.n
    psi_r = (mu.T[None, :n, :, None] * mu.T[n:, :].reshape(p.networks, n, 1, L)).reshape(
        p.networks, n, L * L
    )
    return bool(np.array_equal(psi_r, psi) and np.array_equal(phi, law._phi))


def _arrays(obj, prefix: str = "") -> dict[str, np.ndarray]:
    """Every array a result holds (its attributes and their dicts), by dotted name."""
    found: dict[str, np.ndarray] = {}
    items = obj.items() if isinstance(obj, dict) else vars(obj).items()
    for key, value in items:
        name = f"{prefix}{key}"
        if isinstance(value, np.ndarray) and value.dtype.kind in "fiub":
            found[name] = value
        elif isinstance(value, dict) or (hasattr(value, "__dict__") and not callable(value)):
            if not isinstance(value, type) and prefix.count(".") < 3:
                found.update(_arrays(value, name + "."))
    return found


def closed_loop(samples: int = SAMPLES, lanes: int = LOOP_LANES) -> dict:
    """Whole runs with the kernel in the loop against the library: arrays bit for bit.

    One Panda ``track`` (as recorded above) and a batch of 128 Panda runs with payloads
    (as ``benchmarks/instructions.py``'s ``batch128_payload``, ``samples`` / 10 samples).
    """
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    import instructions

    out = {}
    for case, steps in (("panda", samples), ("batch128_payload", samples // 10)):
        results = []
        for kernel in (False, True):
            from afbdsc_nlink.study import batches

            captured: list = []
            original = batches.simulate_draws

            def keeping(*args, _original=original, _captured=captured, **kwargs):
                _captured.append(_original(*args, **kwargs))
                return _captured[-1]

            batches.simulate_draws = keeping  # _runner imports it by name when called
            try:
                run, _ = instructions._runner(case)
                if kernel:
                    with kernel_in_the_loop(lanes):
                        got = run(steps)
                else:
                    got = run(steps)
            finally:
                batches.simulate_draws = original
            got = got if case == "panda" else captured[-1]
            results.append(_arrays(got))
        numpy_arrays, kernel_arrays = results
        same = [
            k
            for k in numpy_arrays
            if np.array_equal(numpy_arrays[k].view(np.uint8), kernel_arrays[k].view(np.uint8))
        ]
        out[case] = {"arrays": sorted(numpy_arrays), "bit_identical": len(same),
                     "differ": sorted(set(numpy_arrays) - set(same))}  # fmt: skip
    return out


# --- wall time and callgrind -----------------------------------------------------------------
def _callers(p, recs, batch: int | None):
    """``numpy()`` and ``kernel()``: one law sample each (control + advance), state kept."""
    from afbdsc_nlink.control.fused import FusedLaw
    from afbdsc_nlink.control.law import LawState

    law = FusedLaw(p)
    n, m = p.n, p.networks
    L, inputs = p.centres_t.shape
    if batch is None:
        k, alpha, dq_prev, theta, q, dq, q_d, dq_d, ddq_d = recs[100]
        B = 1
    else:
        chosen = recs[100 : 100 + batch]
        if len(chosen) != batch:
            raise ValueError(f"a batch of {batch} needs {100 + batch} recorded samples")
        alpha, dq_prev, theta, q, dq, q_d, dq_d, ddq_d = (
            np.stack([r[i] for r in chosen]) for i in range(1, 9)
        )
        k, B = 100, batch
    st = LawState.zeros(p)
    st.k, st.alpha, st.dq_prev, st.theta = k, alpha.copy(), dq_prev.copy(), theta.copy()

    def numpy_call() -> None:
        step = law.control(st, q, dq, q_d, dq_d, ddq_d)
        law.advance(st, step, dq)

    shape = (B, n)
    q2, dq2, qd2, dqd2, ddqd2 = (v.reshape(shape) for v in (q, dq, q_d, dq_d, ddq_d))
    a2, dp2 = alpha.reshape(shape).copy(), dq_prev.reshape(shape).copy()
    th = theta.reshape(B, m, n, L * L).copy()
    outs = [np.empty(shape) for _ in range(4)]
    zexp, rowsum, mu = np.empty((B, L, inputs)), np.empty((B, inputs)), np.empty((B, L, inputs))
    psi, phi = np.empty((B, m, n, L * L)), np.empty((B, m, n))
    dt = np.full(n, p.dt)
    lanes = DOT_MODES["lanes2"]

    def kernel_call() -> None:
        law_step(q2, dq2, qd2, dqd2, ddqd2, k, a2, dp2, th, p.k1, p.k2, p.tau_f, p.rho,
                 p.rates, dt, p.centres_t, p.inv_w, lanes, *outs, zexp, rowsum, mu, psi,
                 phi)  # fmt: skip

    return numpy_call, kernel_call


def speed(rounds: int = 7, calls: int = 2000) -> dict:
    """Wall time per law sample [µs], numpy and kernel interleaved, best and median of rounds."""
    p, recs = record(300)
    result = {}
    for label, batch in (("one run (7,)", None), (f"batch ({BATCH}, 7)", BATCH)):
        numpy_call, kernel_call = _callers(p, recs, batch)
        kernel_call()  # compiled or loaded from the cache before timing
        per = calls if batch is None else calls // 20
        times: dict[str, list[float]] = {"numpy": [], "kernel": []}
        for _ in range(rounds):
            for name, fn in (("numpy", numpy_call), ("kernel", kernel_call)):
                t0 = time.perf_counter()
                for _ in range(per):
                    fn()
                times[name].append((time.perf_counter() - t0) / per * 1e6)
        result[label] = {
            name: {"best_us": min(v), "median_us": float(np.median(v))} for name, v in times.items()
        }
    return result


def compile_times() -> dict:
    """First call with an empty cache, then a fresh process loading the cache [s]."""
    folder = tempfile.mkdtemp(prefix="afbdsc-numba-cache-")
    env = dict(os.environ, NUMBA_CACHE_DIR=folder)
    code = (
        "import time; t0 = time.perf_counter(); import numba; t1 = time.perf_counter();"
        "import compiled_probe as c; t2 = time.perf_counter();"
        "p, recs = c.record(5); t3 = time.perf_counter();"
        "c.kernel_step(p, recs[2], 2); t4 = time.perf_counter();"
        "print(t1 - t0, t2 - t1, t4 - t3)"
    )
    here = str(Path(__file__).resolve().parent)
    out = {}
    try:
        for label in ("cold (empty cache)", "warm (cache loaded)"):
            text = subprocess.run(
                [sys.executable, "-c", code], cwd=here, env=env, check=True,
                capture_output=True, text=True,
            ).stdout.split()  # fmt: skip
            out[label] = {"import_numba_s": float(text[0]), "first_call_s": float(text[2])}
    finally:
        shutil.rmtree(folder, ignore_errors=True)
    return out


def _inside(which: str, batch: str, short: int, long: int) -> None:
    p, recs = record(300)  # the batch takes samples 100 to 227
    numpy_call, kernel_call = _callers(p, recs, None if batch == "1" else int(batch))
    fn = numpy_call if which == "numpy" else kernel_call
    for _ in range(short):  # warm-up
        fn()
    for calls in (short, long):
        os.getppid()  # callgrind: zero the counters
        for _ in range(calls):
            fn()
        os.getpgrp()  # callgrind: dump


def _count(args: list[str], short: int, long: int) -> float:
    """Instructions per call between the markers of a ``--inside*`` run of this script."""
    folder = Path(tempfile.mkdtemp(prefix="afbdsc-callgrind-"))
    out = folder / "cg"
    command = [
        "valgrind", "--tool=callgrind", f"--callgrind-out-file={out}.%p",
        "--zero-before=os_getppid", "--dump-before=os_getpgrp", "--dump-instr=no",
        sys.executable, __file__, *args, str(short), str(long),
    ]  # fmt: skip
    env = dict(os.environ, OPENBLAS_NUM_THREADS="1", OMP_NUM_THREADS="1", MKL_NUM_THREADS="1")
    try:
        subprocess.run(command, check=True, stdout=subprocess.DEVNULL,
                       stderr=subprocess.PIPE, env=env)  # fmt: skip
        dumps = sorted(folder.glob("cg.*.[0-9]*"), key=lambda p: int(p.suffix[1:]))
        if len(dumps) != 2:
            raise RuntimeError(f"callgrind wrote {len(dumps)} dumps, expected 2")
        first, second = (_total(d) for d in dumps)
    finally:
        shutil.rmtree(folder, ignore_errors=True)
    return (second - first) / (long - short)


def callgrind(laws: tuple[str, ...] = ("numpy", "kernel")) -> list[dict]:
    """Instructions per law sample (and per run-sample of the batch), numpy and kernel."""
    if shutil.which("valgrind") is None:
        return []
    rows = []
    for batch, short, long in (("1", 100, 400), (str(BATCH), 10, 40)):
        for which in laws:
            per = _count(["--inside", which, batch], short, long)
            rows.append({"law": which, "batch": int(batch), "per_call": per,
                         "per_run_sample": per / int(batch)})  # fmt: skip
            print(rows[-1], file=sys.stderr, flush=True)  # a long job: each row as it comes
    return rows


def callgrind_steps(laws: tuple[str, ...] = ("numpy", "kernel")) -> list[dict]:
    """Instructions per whole step (and run-step) of instructions.py's cases, both laws."""
    if shutil.which("valgrind") is None:
        return []
    rows = []
    for case, short, long, runs in (("panda", 100, 400, 1), ("batch128_payload", 20, 60, BATCH)):
        for which in laws:
            per = _count(["--inside-track", which, case], short, long)
            rows.append({"case": case, "law": which, "per_step": per,
                         "per_run_step": per / runs})  # fmt: skip
            print(rows[-1], file=sys.stderr, flush=True)
    return rows


def _inside_track(which: str, case: str, short: int, long: int) -> None:
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    import instructions

    run, _ = instructions._runner(case)
    if which == "kernel":
        kernel_in_the_loop().__enter__()  # for the whole process
    run(short)  # warm-up (and the kernel loaded from its cache)
    for samples in (short, long):
        os.getppid()  # callgrind: zero the counters
        run(samples)
        os.getpgrp()  # callgrind: dump


def _total(path: Path) -> int:
    found = re.search(r"^(?:summary|totals):\s+(\d+)", path.read_text(), re.M)
    if found is None:
        raise RuntimeError(f"no instruction total in {path}")
    return int(found.group(1))


def main(argv: list[str]) -> int:
    if argv[:1] == ["--inside"]:
        _inside(argv[1], argv[2], int(argv[3]), int(argv[4]))
        return 0
    if argv[:1] == ["--inside-track"]:
        _inside_track(argv[1], argv[2], int(argv[3]), int(argv[4]))
        return 0
    chosen = argv or ["bits", "loop", "speed", "compile", "callgrind", "steps"]
    report: dict = {"numba": numba.__version__, "numpy": np.__version__}
    if "bits" in chosen:
        report["bits"] = bits()
    if "speed" in chosen:
        report["speed"] = speed()
    if "compile" in chosen:
        report["compile"] = compile_times()
    if "loop" in chosen:
        report["loop"] = {"lanes2": closed_loop(), "seq (control)": closed_loop(lanes=1)}
    if "callgrind" in chosen:
        report["callgrind"] = callgrind() or "valgrind is not on the PATH"
    if "steps" in chosen:
        report["steps"] = callgrind_steps() or "valgrind is not on the PATH"
    print(json.dumps(report, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
