"""SimulationResult: shape checks, derived errors, npz round trip, deterministic CSV and figures
(synthetic logs, pure Python)."""

import csv

import numpy as np
import pytest

from cdpr.sim.result import SimulationResult, coordinate_names

K, M, N = 50, 8, 6
FIELDS = ("time", "pose", "pose_desired", "pose_measured", "tensions", "tensions_cmd", "l0", "motor_torque",
          "slack", "tda_status")


def synthetic(k: int = K, m: int = M, n: int = N, **overrides) -> dict:
    rng = np.random.default_rng(7)
    t = np.arange(k) * 1e-3
    pose_d = np.c_[0.5 + 0.1 * np.sin(t)[:, None] * np.ones((1, 3)), 0.01 * np.cos(t)[:, None] * np.ones((1, 3))][:, :n]
    pose = pose_d + rng.normal(scale=1e-4, size=(k, n))
    tensions = 200 + 50 * rng.random((k, m))
    slack = np.zeros((k, m), bool)
    slack[10, 2] = slack[11, 2] = True
    status = np.array(["ok"] * k, dtype="<U16")
    status[[5, 6, 7]] = "infeasible"
    d = dict(time=t, pose=pose, pose_desired=pose_d, pose_measured=pose + 1e-5, tensions=tensions,
             tensions_cmd=tensions + rng.normal(size=(k, m)), l0=1.2 + 0.01 * rng.random((k, m)),
             motor_torque=0.02 * tensions, slack=slack, tda_status=status,
             events={"tda_infeasible": 3, "slack": 2},
             meta={"robot": "rowc", "method": "sotda", "nu": 0.5, "dt": 2.5e-4, "control_rate": 1000.0,
                   "feedback": "encoders", "cable_names": [f"c{i + 1}" for i in range(m)], "t_min": 10.0,
                   "t_max": [1000.0] * m, "motion_pattern": "3R3T" if n == 6 else None})
    if n != 6:
        del d["meta"]["motion_pattern"]
    d.update(overrides)
    return d


@pytest.fixture
def result() -> SimulationResult:
    return SimulationResult(**synthetic())


def test_construction_sizes_and_errors(result):
    assert (result.n_ticks, result.n_cables, result.dof) == (K, M, N)
    assert result.coordinates == ("x", "y", "z", "phi", "theta", "psi")
    assert result.cable_names == [f"c{i + 1}" for i in range(M)]
    np.testing.assert_array_equal(result.pose_error, result.pose_desired - result.pose)
    np.testing.assert_allclose(result.position_error_norm, np.linalg.norm(result.pose_error[:, :3], axis=1))
    assert result.position_error_norm.shape == (K,)
    assert result.slack.dtype == bool and result.tda_status.dtype.kind == "U"
    for name in FIELDS:
        assert getattr(result, name).flags.writeable is False
    with pytest.raises(AttributeError):
        result.time = np.zeros(K)


def test_result_is_independent_of_writable_inputs_and_shares_read_only_ones():
    d = synthetic()
    res = SimulationResult(**d)
    before = res.pose.copy(), res.time.copy(), res.tda_status.copy()
    d["pose"][0, 0] = 5.0
    d["time"][:] = 0.0
    d["tda_status"][0] = "singular"
    np.testing.assert_array_equal(res.pose, before[0])
    np.testing.assert_array_equal(res.time, before[1])
    np.testing.assert_array_equal(res.tda_status, before[2])
    shared = synthetic()
    shared["pose_measured"] = shared["pose"]  # one array for two fields: each gets its own copy
    res1 = SimulationResult(**shared)
    assert not np.shares_memory(res1.pose, shared["pose"]) and not np.shares_memory(res1.pose_measured, shared["pose"])
    # Read-only inputs (what simulate hands over) are kept without a copy.
    frozen = synthetic()
    for name in ("tensions", "l0"):
        frozen[name].setflags(write=False)
    res2 = SimulationResult(**frozen)
    assert np.shares_memory(res2.tensions, frozen["tensions"]) and np.shares_memory(res2.l0, frozen["l0"])
    assert not np.shares_memory(res2.pose, frozen["pose"])


def test_planar_result_uses_the_position_coordinates():
    res = SimulationResult(**synthetic(n=3, meta={"motion_pattern": "1R2T"}))
    assert res.coordinates == ("x", "z", "theta")
    np.testing.assert_allclose(res.position_error_norm, np.linalg.norm(res.pose_error[:, :2], axis=1))
    assert coordinate_names(3) == ("x", "y", "z") and coordinate_names(4) == ("q1", "q2", "q3", "q4")


def test_npz_round_trip_is_exact(result, tmp_path):
    path = tmp_path / "run.npz"
    result.to_npz(path)
    back = SimulationResult.from_npz(path)
    for name in FIELDS:
        a, b = getattr(result, name), getattr(back, name)
        assert a.dtype == b.dtype and a.shape == b.shape, name
        np.testing.assert_array_equal(a, b)
    assert back.events == result.events and back.meta == result.meta
    # numpy arrays in meta come back as arrays of the same dtype and values.
    res = SimulationResult(**synthetic(meta={"t_max": np.arange(M, dtype=np.float32), "nu": np.float64(0.3)}))
    res.to_npz(path)
    meta = SimulationResult.from_npz(path).meta
    assert meta["t_max"].dtype == np.float32
    np.testing.assert_array_equal(meta["t_max"], np.arange(M))
    assert meta["nu"] == 0.3


def test_from_npz_rejects_other_files(tmp_path):
    path = tmp_path / "other.npz"
    np.savez(path, time=np.zeros(3))
    with pytest.raises(ValueError, match="^path: not a SimulationResult file"):
        SimulationResult.from_npz(path)


def test_csv_header_and_rows(result, tmp_path):
    path = tmp_path / "run.csv"
    result.to_csv(path)
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    header = rows[0]
    c = ["x", "y", "z", "phi", "theta", "psi"]
    r = range(1, M + 1)
    expected = (["time", *c, *(q + "_d" for q in c), *(q + "_m" for q in c)] + [f"t_{i}" for i in r]
                + [f"t_cmd_{i}" for i in r] + [f"l0_{i}" for i in r] + [f"l0_m_{i}" for i in r] + [f"tau_{i}" for i in r]
                + [f"slack_{i}" for i in r] + ["tda_status"])
    assert header == expected == result.csv_header()
    assert len(rows) == K + 1 and all(len(row) == len(header) for row in rows)
    row = dict(zip(header, rows[1 + 10]))  # tick 10: cable 3 slack
    tick = 10
    assert float(row["time"]) == pytest.approx(result.time[tick], rel=1e-9, abs=1e-15)
    for i, q in enumerate(c):
        assert float(row[q]) == pytest.approx(result.pose[tick, i], rel=1e-8)
        assert float(row[q + "_d"]) == pytest.approx(result.pose_desired[tick, i], rel=1e-8)
        assert float(row[q + "_m"]) == pytest.approx(result.pose_measured[tick, i], rel=1e-8)
    for i in range(M):
        assert row[f"t_{i + 1}"] == "%.9g" % result.tensions[tick, i]
        assert float(row[f"t_cmd_{i + 1}"]) == pytest.approx(result.tensions_cmd[tick, i], rel=1e-8)
        assert float(row[f"l0_{i + 1}"]) == pytest.approx(result.l0[tick, i], rel=1e-8)
        assert float(row[f"l0_m_{i + 1}"]) == pytest.approx(result.l0_measured[tick, i], rel=1e-8)
        assert float(row[f"tau_{i + 1}"]) == pytest.approx(result.motor_torque[tick, i], rel=1e-8)
        assert row[f"slack_{i + 1}"] == ("1" if i == 2 else "0")
    assert row["tda_status"] == "ok"
    assert dict(zip(header, rows[1 + 5]))["tda_status"] == "infeasible"


def test_csv_is_byte_identical(result, tmp_path):
    a, b = tmp_path / "a.csv", tmp_path / "b.csv"
    result.to_csv(a)
    SimulationResult(**synthetic()).to_csv(b)
    data = a.read_bytes()
    assert data == b.read_bytes()
    assert b"\r" not in data and data.endswith(b"\n")


@pytest.mark.parametrize("kind", ["tensions", "pose_error", "displacement"])
@pytest.mark.parametrize("n", [6, 2])
def test_plots_save_to_png(kind, n, tmp_path):
    import matplotlib.pyplot as plt

    res = SimulationResult(**synthetic(n=n))
    fig = res.plot(kind)
    path = tmp_path / f"{kind}.png"
    fig.savefig(path, dpi=60)
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    ax = fig.axes[0]
    if kind == "tensions":
        labels = ax.get_legend_handles_labels()[1]
        assert labels[:M] == res.cable_names and "t_min" in labels and "t_max" in labels
        dashed = [ln for ln in ax.get_lines() if ln.get_linestyle() == "--"]
        assert sorted({float(ln.get_ydata()[0]) for ln in dashed}) == [10.0, 1000.0]
    elif kind == "pose_error":
        first = ax.get_lines()[0]
        np.testing.assert_allclose(first.get_ydata(), res.pose_error[:, 0] * 1e3)
        assert "mm" in ax.get_ylabel() and (n == 2 or "mrad" in fig.axes[1].get_ylabel())
    else:
        lines = ax.get_lines()
        assert len(lines) == min(n, 3)
        np.testing.assert_allclose(lines[0].get_ydata(), (res.pose - res.pose_desired)[:, 0] * 1e3)
    plt.close(fig)
    # Into a given axes.
    fig, ax = plt.subplots()
    assert res.plot(kind, ax=ax) is fig
    plt.close(fig)


def test_unknown_plot_kind(result):
    with pytest.raises(ValueError, match="^kind: expected one of tensions, pose_error, displacement"):
        result.plot("spectrum")


@pytest.mark.parametrize("name, value, match", [
    ("time", np.zeros((K, 1)), r"^time: expected shape \(\?,\)"),
    ("time", np.zeros(0), "^time: expected at least one tick"),
    ("time", np.r_[0.0, np.zeros(K - 1)], "^time: expected finite, strictly increasing"),
    ("time", ["a"] * K, "^time: expected an array of numbers"),
    ("pose", np.zeros((K - 1, N)), rf"^pose: expected shape \({K}, \?\), got \({K - 1}, {N}\)"),
    ("pose", np.zeros(K), rf"^pose: expected shape \({K}, \?\)"),
    ("pose_desired", np.zeros((K, N + 1)), rf"^pose_desired: expected shape \({K}, {N}\)"),
    ("pose_measured", np.zeros((K, N - 1)), rf"^pose_measured: expected shape \({K}, {N}\)"),
    ("tensions", np.zeros((K + 1, M)), rf"^tensions: expected shape \({K}, \?\)"),
    ("tensions_cmd", np.zeros((K, M - 1)), rf"^tensions_cmd: expected shape \({K}, {M}\)"),
    ("l0", np.zeros((M, K)), rf"^l0: expected shape \({K}, {M}\)"),
    ("motor_torque", np.zeros((K, M, 1)), rf"^motor_torque: expected shape \({K}, {M}\)"),
    ("slack", np.zeros((K, M + 1), bool), rf"^slack: expected shape \({K}, {M}\)"),
    ("slack", np.full((K, M), 2), "^slack: expected an array of booleans"),
    ("tda_status", ["ok"] * (K - 1), rf"^tda_status: expected shape \({K},\)"),
    ("tda_status", np.zeros(K), "^tda_status: expected an array of strings"),
    ("events", {"slack": 1.5}, "^events: expected str -> int items"),
    ("events", [("slack", 1)], "^events: expected a dict"),
    ("meta", {"cable_names": ["a", "b"]}, f"^meta: 'cable_names' has 2 names for {M} cables"),
    ("meta", {"t_min": [1.0, 2.0]}, f"^meta: 't_min' must be a scalar or {M} values"),
    ("meta", {"motion_pattern": "1R2T"}, "^meta: motion_pattern: 1R2T has 3 coordinates, the logs have 6"),
    ("meta", {"callback": print}, "^meta: not serialisable"),
])
def test_inconsistent_fields_raise_naming_the_field(name, value, match):
    with pytest.raises(ValueError, match=match):
        SimulationResult(**synthetic(**{name: value}))


def test_csv_every_kth_tick(result, tmp_path):
    full, every = tmp_path / "full.csv", tmp_path / "every.csv"
    result.to_csv(full)
    result.to_csv(every, every=3)
    rows = full.read_text().splitlines()
    assert every.read_text().splitlines() == [rows[0], *rows[1::3]]
    with pytest.raises(ValueError, match="every: expected a whole number"):
        result.to_csv(every, every=0)
