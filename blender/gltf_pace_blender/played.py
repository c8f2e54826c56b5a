"""A group of F-curves (location, rotation or scale) as Blender plays it,
as glTF CUBICSPLINE keys whose every value Blender evaluated.

Between two keys a Bezier F-curve is a cubic in time when its handles sit
a third of the way along in time, as Blender's automatic handles do: four
evaluations give that cubic exactly, and five more confirm it. A segment
that is not one (handles moved, elastic or bounce easing) is split in
halves until each piece's cubic plays within `tolerance` of Blender. An
instant inside a piece where the path stops (every component's slope
zero, as where clamped handles reach each other's keys) becomes a key at
rest."""

import numpy as np

# p(u) = c0 + c1 u + c2 u^2 + c3 u^3 through p(0), p(1/3), p(2/3), p(1)
_NODES = np.array([0.0, 1.0 / 3.0, 2.0 / 3.0, 1.0])
_FIT = np.linalg.inv(np.vander(_NODES, 4, increasing=True))
_CHECKS = np.array([1.0 / 12.0, 1.0 / 6.0, 0.5, 5.0 / 6.0, 11.0 / 12.0])
_CHECK_POWERS = np.vander(_CHECKS, 4, increasing=True)
# a piece no shorter than this many frames, and no more pieces than this
_MIN_PIECE = 1.0 / 64.0
_MAX_PIECES = 200_000
_MERGE = 1e-4


def _player(curves, statics):
    """f(frames) -> (len(frames), width) values as Blender plays them."""

    def play(frames):
        out = np.empty((len(frames), len(curves)))
        for i, curve in enumerate(curves):
            if curve is None:
                out[:, i] = statics[i]
            else:
                out[:, i] = [curve.evaluate(f) for f in frames]
        return out

    return play


def _stop(coef, flat):
    """The u in (0, 1) at which every component's slope across the piece
    (coefficients `coef`, shape (4, width)) is within twice `flat` of
    zero: the path stops there for an instant, as where Blender's clamped
    handles reach each other's keys. None when there is none, when the
    piece holds still throughout, or when it starts or ends at rest."""
    slopes = np.stack([coef[1], 2 * coef[2], 3 * coef[3]])  # slope(u) = s0 + s1 u + s2 u^2
    moving = np.abs(slopes).max(axis=0) > flat
    at_ends = [slopes[0], slopes.sum(axis=0)]
    # a piece that ends at rest has its stop at the key (its slope only
    # creeps up from zero near there)
    if not moving.any() or any(np.all(np.abs(s) <= 2 * flat) for s in at_ends):
        return None
    candidates = []
    for i in np.flatnonzero(moving):
        s0, s1, s2 = slopes[:, i]
        candidates += [r.real for r in np.roots([s2, s1, s0])]
        if s2 != 0:
            candidates.append(-s1 / (2 * s2))  # a double root blurred to a pair
    for u in sorted(candidates):
        if 1e-3 < u < 1 - 1e-3 and np.all(np.abs(slopes[0] + slopes[1] * u + slopes[2] * u * u) <= 2 * flat):
            return float(u)
    return None


def hermite_keys(curves, statics, start, end, fps, tolerance_rel=1e-6):
    """CUBICSPLINE keys of the curves over frames [start, end]: times in
    seconds from `start` (fps: the scene's frames per second), values
    (n, 3, width) as in-tangent, value, out-tangent per key (per second).

    `curves` holds one F-curve per component, None where a component is
    not animated (its value is then `statics[i]`). Keys are at every key
    frame of the curves inside the range, the range's ends, and where a
    segment had to be split; a piece plays within `tolerance_rel` of the
    values' extent of Blender, or within a few f32 steps of the values
    where those are coarser. Returns (times, values, worst) with `worst`
    the largest misfit found at the check points."""
    play = _player(curves, statics)
    frames = {float(start), float(end)}
    for curve in curves:
        if curve is not None:
            frames.update(k.co[0] for k in curve.keyframe_points if start < k.co[0] < end)
    knots = [f for f in sorted(frames)]
    # keys of different axes a hair apart are one knot (the end stays)
    knots = [f for f, g in zip(knots, knots[1:]) if g - f > _MERGE] + [knots[-1]]
    knots = np.array(knots)
    probe = play(np.linspace(start, end, 8 * len(knots) + 1))
    extent = float(np.linalg.norm(probe.max(axis=0) - probe.min(axis=0)))
    eps = float(np.finfo(np.float32).eps)
    scale = float(np.abs(probe).max())
    tolerance = max(tolerance_rel * extent, 16 * eps * scale)
    # a slope across a piece below what f32 values can tell is none: the
    # flat handles of a start, an end or a hold stay flat (f32 noise there
    # would turn the path back by a hair)
    flat = 64 * eps * np.abs(probe).max(axis=0)
    pieces = []  # (a, b, p(a), dp/dframe at a, p(b), dp/dframe at b), in order
    worst = 0.0
    todo = [(float(a), float(b)) for a, b in zip(knots[:-1], knots[1:])][::-1]
    while todo:
        a, b = todo.pop()
        h = b - a
        at_nodes = play(a + h * _NODES)
        coef = _FIT @ at_nodes
        miss = float(np.abs(_CHECK_POWERS @ coef - play(a + h * _CHECKS)).max())
        if miss > tolerance and h / 2 >= _MIN_PIECE and len(pieces) + len(todo) < _MAX_PIECES:
            middle = a + h / 2
            todo += [(middle, b), (a, middle)]
            continue
        worst = max(worst, miss)
        rise0 = coef[1]
        rise1 = coef[1] + 2 * coef[2] + 3 * coef[3]
        d0 = np.where(np.abs(rise0) <= flat, 0.0, rise0) / h
        d1 = np.where(np.abs(rise1) <= flat, 0.0, rise1) / h
        stop = _stop(coef, flat)
        if stop is None:
            pieces.append((a, b, at_nodes[0], d0, at_nodes[3], d1))
            continue
        # a key there, at rest: gltf_pace times a stop at a key
        at = a + h * stop
        p_stop, still = play(np.array([at]))[0], np.zeros(len(curves))
        pieces.append((a, at, at_nodes[0], d0, p_stop, still))
        pieces.append((at, b, p_stop, still, at_nodes[3], d1))
    n = len(pieces) + 1
    width = len(curves)
    times = np.empty(n)
    values = np.empty((n, 3, width))
    for i, (a, b, pa, da, pb, db) in enumerate(pieces):
        times[i] = a
        values[i, 1] = pa
        values[i, 2] = da * fps
        if i == 0:
            values[i, 0] = da * fps
        values[i + 1, 0] = db * fps
        values[i + 1, 1] = pb
    times[-1] = pieces[-1][1]
    values[-1, 2] = values[-1, 0]
    return (times - start) / fps, values, worst
