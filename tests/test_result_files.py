"""TrackingResult files: a bad file is refused clearly, a failed save destroys nothing."""

import io
import json
import os
import subprocess
import sys
import textwrap
import zipfile

import numpy as np
import pytest

import afbdsc_nlink as A

K, N = 6, 2


def small_result(k: int = K, metrics: bool = True) -> A.TrackingResult:
    t = np.arange(k) * 1e-3
    rows = np.outer(np.arange(k), np.arange(1, N + 1)) * 0.01
    return A.TrackingResult(
        t=t, q=rows, dq=rows + 1, q_d=rows + 2, dq_d=rows + 3, tau=rows * 10,
        theta_norm=np.linspace(1.0, 2.0, k), saturated=np.zeros((k, N), dtype=bool),
        info={"controller": "afbdsc", "n": N, "robot": "two_link"},
        run_metrics={"rmse": [0.1, 0.2]} if metrics else None,
    )  # fmt: skip


def members(result: A.TrackingResult) -> dict[str, np.ndarray]:
    """The arrays ``save`` writes, to be edited into a bad file."""
    arrays = {k: getattr(result, k) for k in A.TrackingResult._ARRAYS}
    arrays["saturated"] = result.saturated
    arrays["info"] = np.array(json.dumps(result.info))
    arrays["metrics"] = np.array(json.dumps(result.run_metrics))
    return arrays


def npz(path, **changes):
    """Write an .npz of a valid result with ``changes`` (None: the member is left out)."""
    arrays = members(small_result())
    arrays.update(changes)
    np.savez(path, **{k: v for k, v in arrays.items() if v is not None})


def saved_bytes(tmp_path) -> bytes:
    return small_result().save(tmp_path / "good.npz").read_bytes()


def write_empty(p, tmp):
    p.write_bytes(b"")


def write_random(p, tmp):
    p.write_bytes(np.random.default_rng(1).bytes(4096))


def write_text(p, tmp):
    p.write_text("t,q1,q2\n0.0,0.1,0.2\n", encoding="utf-8")


def write_npy(p, tmp):
    with open(p, "wb") as f:
        np.save(f, np.zeros((K, N)))


def write_truncated_half(p, tmp):
    data = saved_bytes(tmp)
    p.write_bytes(data[: len(data) // 2])


def write_truncated_tail(p, tmp):
    p.write_bytes(saved_bytes(tmp)[:-10])


def write_corrupt_member(p, tmp):
    data = bytearray(saved_bytes(tmp))
    with zipfile.ZipFile(io.BytesIO(bytes(data))) as z:
        info = z.getinfo("q.npy")
    # Past the local header (30 bytes + name) and the .npy header: flip a byte of q's data.
    at = info.header_offset + 30 + len(info.filename) + 140
    data[at] ^= 0xFF
    p.write_bytes(bytes(data))


def write_zip_of_text(p, tmp):
    with zipfile.ZipFile(p, "w") as z:
        z.writestr("notes.txt", "not a result")


def write_pickled_objects(p, tmp):
    npz(p, q=np.array([{"a": 1}] * K, dtype=object))


BAD_FILES = [
    ("empty", write_empty, r"is empty \(0 bytes\)"),
    ("random-bytes", write_random, "is not a result file"),
    ("text", write_text, "looks like a text file"),
    ("npy", write_npy, r"single numpy array \(\.npy\)"),
    ("truncated-half", write_truncated_half, "truncated or corrupt"),
    ("truncated-tail", write_truncated_tail, "truncated or corrupt"),
    ("corrupt-member", write_corrupt_member, "truncated or corrupt"),
    ("zip-not-npz", write_zip_of_text, r"missing \['t', 'q'"),
    ("pickled-objects", write_pickled_objects, "Python objects"),
    ("missing-tau", lambda p, tmp: npz(p, tau=None), r"missing \['tau'\]"),
    ("missing-info", lambda p, tmp: npz(p, info=None), r"missing \['info'\]"),
    ("q-rows", lambda p, tmp: npz(p, q=np.zeros((K - 1, N))), r"q must have shape \(K, n\)"),
    ("tau-rows", lambda p, tmp: npz(p, tau=np.zeros((K + 2, N))), r"tau must have shape \(6, 2\)"),
    ("dq-columns", lambda p, tmp: npz(p, dq=np.zeros((K, N + 1))), r"dq must have shape \(6, 2\)"),
    (
        "q-columns-vs-info",
        lambda p, tmp: npz(
            p,
            **{k: np.zeros((K, 3)) for k in ("q", "dq", "q_d", "dq_d", "tau")},
            saturated=None,
        ),  # fmt: skip
        "q has 3 columns but info says n = 2",
    ),
    ("theta-shape", lambda p, tmp: npz(p, theta_norm=np.zeros((K, 1))), r"theta_norm must have"),
    ("t-2d", lambda p, tmp: npz(p, t=np.zeros((K, 1))), "t must be 1-D"),
    ("text-array", lambda p, tmp: npz(p, tau=np.full((K, N), "x")), "must hold real numbers"),
    ("saturated-float", lambda p, tmp: npz(p, saturated=np.zeros((K, N))), "must hold booleans"),
    (
        "info-not-json",
        lambda p, tmp: npz(p, info=np.array("{robot: two_link")),
        "info is not valid",
    ),
    ("info-a-list", lambda p, tmp: npz(p, info=np.array("[1, 2]")), "must be a JSON object"),
    ("info-numbers", lambda p, tmp: npz(p, info=np.zeros(3)), "info must be one JSON text"),
    ("metrics-not-json", lambda p, tmp: npz(p, metrics=np.array("{'a': 1}")), "metrics is not"),
]


@pytest.mark.parametrize(
    ("write", "piece"), [c[1:] for c in BAD_FILES], ids=[c[0] for c in BAD_FILES]
)
def test_bad_file_is_refused_naming_the_file(tmp_path, write, piece):
    path = tmp_path / "bad.npz"
    write(path, tmp_path)
    with pytest.raises(A.InvalidInputError, match=piece) as caught:
        A.TrackingResult.load(path)
    message = str(caught.value)
    assert str(path) in message
    assert "allow_pickle" not in message


@pytest.mark.parametrize(
    ("make", "piece"),
    [
        (lambda p: p.mkdir(), "is a folder, not a result file"),
        (lambda p: None, "No result file"),
    ],
    ids=["folder", "missing"],
)
def test_path_that_is_no_file_is_refused(tmp_path, make, piece):
    path = tmp_path / "r.npz"
    make(path)
    with pytest.raises(A.InvalidInputError, match=piece) as caught:
        A.TrackingResult.load(path)
    assert str(path) in str(caught.value)


def test_valid_file_round_trips_with_and_without_optional_members(tmp_path):
    for result in (small_result(), small_result(metrics=False), small_result(k=0)):
        result.saturated = None if result.run_metrics is None else result.saturated
        back = A.TrackingResult.load(result.save(tmp_path / "ok.npz"))
        for name in (*A.TrackingResult._ARRAYS, "saturated"):
            a, b = getattr(result, name), getattr(back, name)
            assert (a is None and b is None) or np.array_equal(a, b)
        assert back.info == result.info and back.run_metrics == result.run_metrics


def test_save_replaces_the_old_file_and_leaves_no_temporary_file(tmp_path):
    path = small_result(k=3).save(tmp_path / "r.npz")
    small_result(k=7).save(path)
    assert A.TrackingResult.load(path).t.size == 7
    assert sorted(os.listdir(tmp_path)) == ["r.npz"]


@pytest.mark.parametrize(
    ("make", "target", "error"),
    [
        (lambda tmp: (tmp / "d.npz").mkdir(), "d.npz", IsADirectoryError),
        (lambda tmp: (tmp / "f").write_text("x"), "f/r.npz", OSError),
    ],
    ids=["folder", "through-a-file"],
)
def test_save_to_an_impossible_path_is_an_os_error_naming_it(tmp_path, make, target, error):
    make(tmp_path)
    with pytest.raises(error) as caught:
        small_result().save(tmp_path / target)
    assert caught.value.filename == str(tmp_path / target)
    assert str(tmp_path / target) in str(caught.value)


def test_interrupted_save_keeps_the_old_file(tmp_path, monkeypatch):
    path = small_result(k=3).save(tmp_path / "r.npz")
    before = path.read_bytes()
    real_savez = np.savez

    def interrupted(file, **arrays):
        real_savez(file, **arrays)
        file.write(b"half")
        raise KeyboardInterrupt

    monkeypatch.setattr(np, "savez", interrupted)
    with pytest.raises(KeyboardInterrupt):
        small_result(k=9).save(path)
    assert path.read_bytes() == before
    assert sorted(os.listdir(tmp_path)) == ["r.npz"]


SAVE_UNDER_A_FILE_SIZE_LIMIT = textwrap.dedent(
    """
    import resource, signal, sys
    import numpy as np
    import afbdsc_nlink as A

    k = 200_000  # about 20 MB of log: far beyond the limit set below
    rows = np.ones((k, 2))
    long = A.TrackingResult(t=np.arange(k) * 1e-3, q=rows, dq=rows, q_d=rows, dq_d=rows,
                            tau=rows, theta_norm=np.ones(k), info={"n": 2})
    signal.signal(signal.SIGXFSZ, signal.SIG_IGN)  # the write fails, the process lives
    _, hard = resource.getrlimit(resource.RLIMIT_FSIZE)
    resource.setrlimit(resource.RLIMIT_FSIZE, (1_000_000, hard))
    try:
        long.save(sys.argv[1])
    except OSError as exc:
        print(type(exc).__name__, exc.errno, exc.filename, exc, sep="|")
        sys.exit(0)
    sys.exit("the save did not fail")
    """
)


@pytest.mark.skipif(not hasattr(os, "fork"), reason="needs resource limits (POSIX)")
def test_save_that_fails_half_way_leaves_the_old_file_intact(tmp_path):
    pytest.importorskip("resource")
    old = small_result(k=4)
    path = old.save(tmp_path / "r.npz")
    before = path.read_bytes()
    proc = subprocess.run(
        [sys.executable, "-c", SAVE_UNDER_A_FILE_SIZE_LIMIT, str(path)],
        capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    kind, errno_, filename, message = proc.stdout.strip().split("|")
    assert int(errno_) == 27 and filename == str(path)  # EFBIG: file too large
    assert str(path) in message and "left unchanged" in message
    assert path.read_bytes() == before
    back = A.TrackingResult.load(path)
    np.testing.assert_array_equal(back.q, old.q)
    assert back.info == old.info
    assert sorted(os.listdir(tmp_path)) == ["r.npz"]  # no temporary file left


def test_save_refuses_what_load_would_refuse(tmp_path):
    bad = small_result()
    bad.tau = np.array([[None, None]] * K, dtype=object)
    with pytest.raises(A.InvalidInputError, match="tau must hold real numbers, got dtype object"):
        bad.save(tmp_path / "r.npz")
    assert os.listdir(tmp_path) == []


def test_an_object_in_info_is_saved_as_its_description_not_its_address(tmp_path):
    class Probe:
        pass

    result = small_result()
    result.info["probe"] = Probe()
    back = A.TrackingResult.load(result.save(tmp_path / "r.npz"))
    assert back.info["probe"] == {"type": f"{__name__}.{Probe.__qualname__}"}
