"""`gltf_pace.retime_track` on numpy arrays: the LINEAR speed target held as
measured here with numpy, f32-exact output, tracks that move with it, and
bad arrays refused with an error (never a crash)."""

import numpy as np
import pytest

import gltf_pace


def uneven_helix(n: int = 40, seed: int = 3) -> "tuple[np.ndarray, np.ndarray]":
    """A helix keyed at uneven times and uneven steps along it."""
    rng = np.random.default_rng(seed)
    u = np.cumsum(rng.uniform(0.2, 1.8, n))
    u = (u - u[0]) / (u[-1] - u[0]) * 4 * np.pi
    t = np.cumsum(rng.uniform(0.02, 0.3, n))
    t -= t[0]
    p = np.stack([3 * np.cos(u), 3 * np.sin(u), 0.5 * u], axis=1)
    return t, p


def moving_speed_dev(t: np.ndarray, p: np.ndarray) -> float:
    """max |v / v_mean - 1| over the key intervals that move, v_mean the
    length over the moving time: the speed a player plays LINEAR keys at."""
    d = np.linalg.norm(np.diff(p, axis=0), axis=1)
    dt = np.diff(t)
    moving = d > 0
    v = d[moving] / dt[moving]
    v_mean = d[moving].sum() / dt[moving].sum()
    return float(np.max(np.abs(v / v_mean - 1)))


def f32_exact(a: np.ndarray) -> bool:
    return bool(np.all(a.astype(np.float32).astype(np.float64) == a))


def test_linear_holds_the_speed_target() -> None:
    t, p = uneven_helix()
    assert moving_speed_dev(t, p) > 0.5
    times, values, report = gltf_pace.retime_track(t, p)
    assert report["status"] == "retimed", report
    assert values.shape == (times.shape[0], 3) and values.dtype == np.float64
    assert f32_exact(times) and f32_exact(values)
    dev = moving_speed_dev(times, values)
    assert dev <= 1e-4, dev
    assert report["moving_speed_dev_after"] == pytest.approx(dev, rel=1e-6, abs=1e-12)
    # the same start and end, in f32
    assert times[0] == np.float32(t[0]) and times[-1] == np.float32(t[-1])
    assert np.allclose(values[[0, -1]], p[[0, -1]], rtol=0, atol=1e-6)


def test_options_apply_as_for_a_file() -> None:
    t, p = uneven_helix(seed=5)
    times, _, report = gltf_pace.retime_track(t, p, fps=60)
    assert report["status"] == "retimed"
    assert np.allclose(np.diff(times)[:-1], 1 / 60, atol=1e-6)
    _, _, eased = gltf_pace.retime_track(t, p, ease="smoothstep")
    assert eased["ease"] == "smoothstep" and eased["ease_err"] <= 1e-3
    with pytest.raises(gltf_pace.UsageError, match="unknown ease; did you mean"):
        gltf_pace.retime_track(t, p, ease="smoothstp")
    with pytest.raises(gltf_pace.UsageError, match="--node does not apply"):
        gltf_pace.retime_track(t, p, node="Camera")


def test_cubicspline_in_and_out() -> None:
    t, p = uneven_helix(n=12, seed=8)
    tangents = np.gradient(p, t, axis=0)
    values = np.stack([tangents, p, tangents], axis=1)  # (n, 3, 3)
    times, out, report = gltf_pace.retime_track(t, values, "CUBICSPLINE", emit="cubic")
    assert report["status"] == "retimed", report
    assert out.shape == (times.shape[0], 3, 3) and f32_exact(out)
    assert report["moving_speed_dev_after"] <= 3e-4
    for same in (values.reshape(-1, 3), values.reshape(-1)):  # as an accessor holds them
        again = gltf_pace.retime_track(t, same, "cubicspline", emit="cubic")
        assert np.array_equal(again[1], out)


def test_rotation_moves_with_the_path() -> None:
    t, p = uneven_helix(seed=11)
    angle = np.linspace(0, np.pi, t.shape[0])
    quat = np.stack([np.zeros_like(angle), np.sin(angle / 2), np.zeros_like(angle), np.cos(angle / 2)], axis=1)
    times, values, report, moved = gltf_pace.retime_track(
        t, p, move_with=[(t, quat, "LINEAR", True), (t, p[:, :1] * 0 + 1.0)]
    )
    assert report["status"] == "retimed"
    (rt, rv), (st, sv) = moved
    assert rv.shape == (rt.shape[0], 4) and sv.shape == (st.shape[0], 1)
    assert np.allclose(np.linalg.norm(rv, axis=1), 1, atol=1e-6)
    assert rt[0] == times[0] and rt[-1] == times[-1]
    assert np.all(sv == 1.0)


def test_a_track_left_comes_back_as_given() -> None:
    t = np.array([0.0, 1.0, 2.0])
    p = np.ones((3, 3))
    times, values, report = gltf_pace.retime_track(t, p)
    assert report["status"] == "left" and report["reason"] == "zero_length"
    assert np.array_equal(times, t) and np.array_equal(values, p)


@pytest.mark.parametrize(
    "times, values, interpolation, match",
    [
        ([0, 1, 2], np.zeros((2, 3)), "LINEAR", "values of 3 keys must have shape"),
        ([[0, 1]], np.zeros((2, 3)), "LINEAR", "times must be a 1-D array"),
        ([0, 2, 1], np.zeros((3, 3)), "LINEAR", "time 2 .* is before the one before it"),
        ([0, np.nan], np.zeros((2, 3)), "LINEAR", "time 1 is not finite"),
        ([0, 1], np.zeros((2, 2)), "LINEAR", "a translation has 3 values a key"),
        ([0, 1], np.zeros((2, 3)), "SMOOTH", "interpolation \"SMOOTH\""),
        ([], np.zeros((0, 3)), "LINEAR", "0 key times"),
    ],
)
def test_bad_arrays_are_usage_errors(times: object, values: object, interpolation: str, match: str) -> None:
    with pytest.raises(gltf_pace.UsageError, match=match):
        gltf_pace.retime_track(times, values, interpolation)


def test_no_input_crashes_it() -> None:
    rng = np.random.default_rng(29)
    specials = np.array([np.nan, np.inf, -np.inf, 0.0, 1e30, -1e-300, 5e-324])
    outcomes = {"retimed": 0, "left": 0, "error": 0}
    for _ in range(300):
        n = int(rng.integers(1, 9))
        t = np.sort(rng.uniform(0, 3, n)).round(int(rng.integers(0, 4)))
        p = rng.normal(size=(n, 3)) * 10.0 ** rng.integers(-30, 30)
        if rng.random() < 0.3:
            p.flat[rng.integers(0, p.size)] = rng.choice(specials)
        interp = str(rng.choice(["LINEAR", "STEP", "CUBICSPLINE"]))
        if interp == "CUBICSPLINE":
            p = np.repeat(p[:, None, :], 3, axis=1)
        opts = {"spline": str(rng.choice(["auto", "linear", "natural", "bspline"]))}
        try:
            _, _, report = gltf_pace.retime_track(t, p, interp, **opts)
            outcomes[report["status"]] += 1
        except (gltf_pace.UsageError, gltf_pace.InputError) as e:
            assert "internal error" not in str(e)
            outcomes["error"] += 1
    assert outcomes["retimed"] > 50 and outcomes["left"] > 10, outcomes
