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
    """2 significant digits, exponent without padding: 1.1e-6, 0.86."""
    return re.sub(r"e([+-])0*(\d)", lambda m: "e" + m.group(1).replace("+", "") + m.group(2), f"{x:.2g}")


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


def _speed_dev(frames, points, fps):
    """max |v / v_mean - 1| over the intervals that move, as LINEAR keys
    play: the report's moving_speed_dev, measured on the keys as stored."""
    d = np.linalg.norm(np.diff(points, axis=0), axis=1)
    dt = np.diff(frames) / fps
    moving = d > 0
    if not moving.any():
        return 0.0
    v = d[moving] / dt[moving]
    return float(np.max(np.abs(v / (d[moving].sum() / dt[moving].sum()) - 1)))


def _frames(times, start, scene_fps, key_fps):
    """Output seconds back to frames; a time within 1e-4 of a key on the
    1/key_fps grid is put exactly on it (the f32 rounding of the time)."""
    steps = times * key_fps
    grid = np.round(steps)
    on_grid = np.abs(steps - grid) < 1e-4
    return start + np.where(on_grid, grid / key_fps, times) * scene_fps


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
        stored = np.tile(np.asarray(self.statics), (len(frames), 1))
        for axis, curve in enumerate(self.location):
            if curve is not None:
                curve = same(curve)
                write_linear(curve, frames, self.points[:, axis])
                co = np.empty(2 * len(curve.keyframe_points), dtype=np.float32)
                curve.keyframe_points.foreach_get("co", co)
                frames_stored, stored[:, axis] = co[0::2], co[1::2]
        for _, curves, (t, v) in self.siblings:
            f = _frames(t, self.start, self.scene_fps, self.key_fps)
            for i, curve in enumerate(curves):
                if curve is not None:
                    write_linear(same(curve), f, v[:, i])
        keys = f"{obj.name}: {self.keys_in} keys \u2192 {len(frames)}"
        if report["ease"] == "constant":
            played = _speed_dev(frames_stored.astype(np.float64), stored, self.scene_fps)
            return f"{keys}, speed even to {_short(played)} (was {_short(report['moving_speed_dev_before'])})"
        return (
            f"{keys}, follows {report['ease']} to {_short(report['ease_err'])} of its length "
            f"(was {_short(report['ease_err_before'])})"
        )
