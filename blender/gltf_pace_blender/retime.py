"""One object's path re-timed in place: read as Blender plays it, re-timed
by gltf_pace, written back as LINEAR keys into the same action (rotation
and scale by the same clock)."""

import re

import numpy as np

from . import gltf_pace
from .fcurves import assign_copy, object_fcurves, write_linear
from .played import hermite_keys
from .refusals import why_not

# the groups of F-curves that move with the path, and their widths
_SIBLINGS = (
    ("rotation_euler", 3),
    ("rotation_quaternion", 4),
    ("rotation_axis_angle", 4),
    ("scale", 3),
)


class Refused(Exception):
    """The object cannot be re-timed; the message says why, naming it."""


def _short(x):
    """2 significant digits, below 1e-3 as a power of ten without padding:
    1.1e-6, 1e-5, 0.0042, 0.86."""
    text = f"{x:.2g}" if x == 0 or abs(x) >= 1e-3 else f"{x:.1e}".replace(".0e", "e")
    return re.sub(r"e([+-])0*(\d)", lambda m: "e" + m.group(1).replace("+", "") + m.group(2), text)


def _group(fcurves, path, width, static):
    """One F-curve per component of `path` (None where not animated), or
    None when no component is."""
    curves = [None] * width
    for c in fcurves:
        if c.data_path == path and c.array_index < width:
            curves[c.array_index] = c
    if all(c is None for c in curves):
        return None
    return curves, [float(v) for v in static]


def _played(curves, statics, start, fps, options):
    """gltf_pace's own measures of the LINEAR keys the curves hold, read
    back as Blender stores them: its report on them as input, with the
    path their polyline."""
    points = None
    frames = None
    for i, curve in enumerate(curves):
        if curve is None:
            continue
        co = np.empty(2 * len(curve.keyframe_points), dtype=np.float32)
        curve.keyframe_points.foreach_get("co", co)
        if points is None:
            frames = co[0::2].astype(np.float64)
            points = np.tile(np.asarray(statics, dtype=np.float64), (len(frames), 1))
        points[:, i] = co[1::2]
    measure = {k: v for k, v in options.items() if k in ("ease", "allow_backtrack")}
    _, _, report = gltf_pace.retime_track((frames - start) / fps, points, "LINEAR", spline="linear", **measure)
    return len(frames), report


def _frames(times, start, scene_fps, key_fps):
    """Output seconds back to frames; a time within 1e-4 of a key on the
    1/key_fps grid is put exactly on it (the f32 rounding of the time)."""
    steps = times * key_fps
    grid = np.round(steps)
    on_grid = np.abs(steps - grid) < 1e-4
    return start + np.where(on_grid, grid / key_fps, times) * scene_fps


def _as_stored(frames, values):
    """Keys as Blender stores them (f32 frames and values), with the keys
    inside a run of equal values left out (LINEAR plays the run without
    them) and every frame after the one before: a key whose frame rounds
    onto the last one's takes the next f32 frame, or is left out when it
    holds the same value."""
    frames = np.asarray(frames, dtype=np.float32)
    values = np.asarray(values, dtype=np.float32)
    n = len(frames)
    same_as_before = np.zeros(n, dtype=bool)
    same_as_before[1:] = np.all(values[1:] == values[:-1], axis=1)
    inside_run = np.zeros(n, dtype=bool)
    inside_run[1:-1] = same_as_before[1:-1] & same_as_before[2:]
    keep_f, keep_v = [frames[0]], [values[0]]
    for f, v, inside in zip(frames[1:], values[1:], inside_run[1:]):
        if inside:
            continue
        if f <= keep_f[-1]:
            if np.all(v == keep_v[-1]):
                continue
            f = np.nextafter(keep_f[-1], np.float32(np.inf))
        keep_f.append(f)
        keep_v.append(v)
    return np.array(keep_f, dtype=np.float64), np.array(keep_v, dtype=np.float64)


class Plan:
    """The new keys of one object, computed before anything is written."""

    def __init__(self, obj, scene, options, siblings):
        self.obj = obj
        anim = obj.animation_data
        try:
            fcurves = object_fcurves(anim) if anim is not None else []
        except Exception as e:  # fcurves.Unsupported
            raise Refused(f"{obj.name}: {e}") from None
        reason = why_not(obj, fcurves)
        if reason:
            raise Refused(reason)
        self.action = anim.action
        render = scene.render
        self.scene_fps = render.fps / render.fps_base
        self.key_fps = float(options["fps"])
        location = _group(fcurves, "location", 3, obj.location)
        groups = [(path, _group(fcurves, path, width, getattr(obj, path))) for path, width in _SIBLINGS]
        groups = [(path, g) for path, g in groups if g is not None] if siblings else []
        keyed = [c for c in location[0] if c is not None]
        self.key = tuple(sorted(c.as_pointer() for c in keyed))  # F-curves shared by objects
        self.keys_in = len({round(k.co[0], 4) for c in keyed for k in c.keyframe_points})
        frames = [k.co[0] for c in fcurves for k in c.keyframe_points if c.data_path in {"location"} | {p for p, _ in groups}]
        start, end = self.action.frame_range
        self.start, self.end = min([start] + frames), max([end] + frames)
        if self.end <= self.start:
            raise Refused(f"{obj.name}: its keys are all on frame {self.start:g}; there is no path in time")
        times, values, _ = hermite_keys(*location, self.start, self.end, self.scene_fps)
        move_with = []
        for _, (curves, statics) in groups:
            t, v, _ = hermite_keys(curves, statics, self.start, self.end, self.scene_fps)
            move_with.append((t, v, "CUBICSPLINE", False))
        try:
            out = gltf_pace.retime_track(times, values, "CUBICSPLINE", move_with=move_with, **options)
        except gltf_pace.GltfPaceError as e:
            raise Refused(f"{obj.name}: {e}") from None
        self.times, self.points, self.report, moved = out
        self.options = options
        self.location, self.statics = location
        self.siblings = [(path, curves, m) for (path, (curves, _)), m in zip(groups, moved)]

    def apply(self, keep_original):
        """Writes the keys; returns the line for the info bar."""
        obj, report = self.obj, self.report
        if report["status"] != "retimed":
            return f"{obj.name}: left as it was ({report['reason'].replace('_', ' ')})"
        index = None
        if keep_original:
            assign_copy(obj.animation_data)
            index = {(c.data_path, c.array_index): c for c in object_fcurves(obj.animation_data)}

        def same(curve):
            return curve if index is None else index[(curve.data_path, curve.array_index)]

        frames = _frames(self.times, self.start, self.scene_fps, self.key_fps)
        values = np.tile(np.asarray(self.statics), (len(frames), 1))
        for axis, curve in enumerate(self.location):
            if curve is not None:
                values[:, axis] = self.points[:, axis]
        frames, values = _as_stored(frames, values)
        for axis, curve in enumerate(self.location):
            if curve is not None:
                write_linear(same(curve), frames, values[:, axis])
        for _, curves, (t, v) in self.siblings:
            f, v = _as_stored(_frames(t, self.start, self.scene_fps, self.key_fps), v)
            for i, curve in enumerate(curves):
                if curve is not None:
                    write_linear(same(curve), f, v[:, i])
        written = [same(c) if c is not None else None for c in self.location]
        count, played = _played(written, self.statics, self.start, self.scene_fps, self.options)
        keys = f"{obj.name}: {self.keys_in} keys \u2192 {count}"
        if report["ease"] == "constant":
            was, now = report["moving_speed_dev_before"], played["moving_speed_dev_before"]
            return f"{keys}, speed even to {_short(now)} (was {_short(was)})"
        was, now = report["ease_err_before"], played["ease_err_before"]
        return f"{keys}, follows {report['ease']} to {_short(now)} of its length (was {_short(was)})"
