# The Blender add-on, judged by Blender: installs and enables the zip,
# keys empties with Blender's default Bezier handles, runs
# anim.gltf_pace_retime and plays the result with scene.frame_set.
#   blender -b --factory-startup --python-exit-code 1 --python addon.py -- ZIP [SEED [COUNT]]
# (scripts/test_blender.sh runs it with BLENDER_USER_SCRIPTS and
# BLENDER_USER_CONFIG in a temporary folder, so that the install leaves
# the user's Blender alone). Prints "figure CASE NAME VALUE" lines and
# fails (exit 1) on the first miss. At every frame:
#   - constant: the step within 2e-3 of the mean step (plus, where the
#     path turns by an angle a from frame to frame, a^2/8: the most a
#     chord with a key inside it loses; the dolly is held to 2e-3);
#   - an ease: the distance along the old path within 2e-3 of the
#     ease's, as a fraction of the length;
#   - the same first and last position, the position within 1e-3 of the
#     length from the path Blender played before;
#   - on a key of location and rotation (scale), the rotation (scale) the
#     object had where the old path was at the frame's point;
#   - a hold keeps its frames.
# And: refusals name the object and what is wrong, and change nothing;
# one undo restores every object's keys; keep_original keeps the action.
# SEED and COUNT: the random paths drawn (default: seed 30, 6 paths).
import math
import os
import random
import re
import sys
import tempfile

import bpy
import numpy as np

ARGS = sys.argv[sys.argv.index("--") + 1 :]
ZIP = ARGS[0]
# the random paths: a seed (default: a fixed one) and how many
SEED = int(ARGS[1]) if len(ARGS) > 1 else 30
COUNT = int(ARGS[2]) if len(ARGS) > 2 else 6
# where the old path is measured: every 1/DENSE frame, refined to 1e-6 frame
DENSE = 8


def smoothstep(u):
    return u * u * (3 - 2 * u)


def ease_in_out_sine(u):
    return (1 - math.cos(math.pi * u)) / 2


EASES = {
    "constant": lambda u: u,
    "smoothstep": smoothstep,
    "ease-in-out-sine": ease_in_out_sine,
    "ease-in-quad": lambda u: u * u,
    "ease-out-cubic": lambda u: 1 - (1 - u) ** 3,
}


def check(ok, what):
    if not ok:
        raise AssertionError(what)


FIGURES = {}


def figure(case, name, value):
    FIGURES.setdefault(case, {})[name] = value
    print(f"figure {case} {name} {value:.3e}", flush=True)


def fresh_scene(fps=24, start=1, end=60):
    """The scene emptied (reloading the file would drop the add-on)."""
    for collection in (bpy.data.objects, bpy.data.actions, bpy.data.curves, bpy.data.meshes):
        for item in list(collection):
            collection.remove(item)
    scene = bpy.context.scene
    scene.render.fps, scene.render.fps_base = fps, 1.0
    scene.frame_start, scene.frame_end = start, end
    return scene


def keyed_empty(scene, name, keys, rotations=(), quaternions=(), scales=()):
    """An empty keyed as a user keys it (Blender's default handles)."""
    obj = bpy.data.objects.new(name, None)
    scene.collection.objects.link(obj)
    for frame, location in keys:
        obj.location = location
        obj.keyframe_insert("location", frame=frame)
    for frame, euler in rotations:
        obj.rotation_euler = euler
        obj.keyframe_insert("rotation_euler", frame=frame)
    if quaternions:
        obj.rotation_mode = "QUATERNION"
    for frame, q in quaternions:
        obj.rotation_quaternion = q
        obj.keyframe_insert("rotation_quaternion", frame=frame)
    for frame, s in scales:
        obj.scale = s
        obj.keyframe_insert("scale", frame=frame)
    return obj


def ghost_of(scene, obj):
    """An unselected copy playing the original action: the old path and
    rotation at any time, next to the re-timed object."""
    ghost = bpy.data.objects.new(obj.name + ".ghost", None)
    scene.collection.objects.link(ghost)
    ghost.rotation_mode = obj.rotation_mode
    ghost.animation_data_create()
    ghost.animation_data.action = obj.animation_data.action.copy()
    return ghost


def at(scene, frame):
    whole = math.floor(frame)
    scene.frame_set(int(whole), subframe=frame - whole)


def pose(scene, obj, frame):
    """Location, rotation (a quaternion) and scale as Blender plays them."""
    at(scene, frame)
    m = obj.matrix_world
    return np.array(m.translation), m.to_quaternion(), np.array(m.to_scale())


def select_only(*objs):
    for o in bpy.context.scene.objects:
        o.select_set(o in objs)
    bpy.context.view_layer.objects.active = objs[0]


def retime(**props):
    """The operator as a menu runs it: with an undo step. The options not
    given are the defaults (Blender would take the last run's)."""
    given = {"ease": "constant", "spline": "auto", "siblings": True, "keep_original": False, **props}
    return bpy.ops.anim.gltf_pace_retime("EXEC_DEFAULT", True, **given)


def retime_reporting(**props):
    """retime(), and the lines it reported (what the info bar shows,
    which Blender prints in the background)."""
    with tempfile.TemporaryFile() as out:
        sys.stdout.flush()
        saved = os.dup(1)
        os.dup2(out.fileno(), 1)
        try:
            result = retime(**props)
        finally:
            sys.stdout.flush()
            os.dup2(saved, 1)
            os.close(saved)
        out.seek(0)
        text = out.read().decode()
    sys.stdout.write(text)
    return result, [x.split(": ", 1)[1] for x in text.splitlines() if x.startswith(("Info: ", "Warning: "))]


def keys_of(obj):
    """Every key of the object's action, as stored."""
    out = {}
    for c in obj.animation_data.action.fcurves:
        out[(c.data_path, c.array_index)] = [
            (tuple(k.co), tuple(k.handle_left), tuple(k.handle_right), k.interpolation) for k in c.keyframe_points
        ]
    return out


class OldPath:
    """The path the ghost plays, every 1/DENSE frame, with its arc length;
    `nearest(p)` finds the time and distance of the closest point,
    refined on Blender's own curve."""

    def __init__(self, scene, ghost, start, end):
        self.scene, self.ghost = scene, ghost
        self.frames = np.linspace(start, end, int(round((end - start) * DENSE)) + 1)
        self.points = np.array([pose(scene, ghost, f)[0] for f in self.frames])
        chords = np.linalg.norm(np.diff(self.points, axis=0), axis=1)
        self.s = np.concatenate([[0.0], np.cumsum(chords)])
        self.length = self.s[-1]

    def nearest(self, p):
        """(frame, distance, length along the path) of the old path's point
        nearest to `p`."""
        i = int(np.argmin(np.linalg.norm(self.points - p, axis=1)))
        lo = self.frames[max(i - 1, 0)]
        hi = self.frames[min(i + 1, len(self.frames) - 1)]
        f, d = minimum(lambda f: float(np.linalg.norm(pose(self.scene, self.ghost, f)[0] - p)), lo, hi)
        return f, d, self.at(f)

    def at(self, frame):
        """The length along the old path at `frame`."""
        return float(np.interp(frame, self.frames, self.s))


def minimum(f, a, b, tol=1e-6):
    """(x, f(x)) at the minimum of f on [a, b], by golden section."""
    g = (math.sqrt(5) - 1) / 2
    c, d = b - g * (b - a), a + g * (b - a)
    fc, fd = f(c), f(d)
    while b - a > tol:
        if fc < fd:
            b, d, fd = d, c, fc
            c = b - g * (b - a)
            fc = f(c)
        else:
            a, c, fc = c, d, fd
            d = a + g * (b - a)
            fd = f(d)
    x = (a + b) / 2
    return x, f(x)


def angle(q, r):
    """The angle between two rotations (quaternions w, x, y, z), radians,
    in f64: mathutils' own works in f32, blind below 7e-4."""
    q, r = np.array(q, dtype=float), np.array(r, dtype=float)
    q, r = q / np.linalg.norm(q), r / np.linalg.norm(r)
    w = q[0] * r[0] + np.dot(q[1:], r[1:])  # the real part of conj(q) r
    v = q[0] * r[1:] - r[0] * q[1:] - np.cross(q[1:], r[1:])
    return 2 * math.atan2(float(np.linalg.norm(v)), abs(float(w)))


def exact_frames(old, fractions, skip=None):
    """The steps and the turns (radians) from frame to frame of the old
    path at the `fractions` of its length: a chord is shorter than its
    arc by (turn)^2 / 24, and a chord with a key inside it where the keys'
    polyline turns by an angle is shorter than its two pieces by up to
    (angle)^2 / 8. `skip`: a length along the path whose corner (a hold's)
    is no turn of the path between frames."""
    at_s = np.asarray(fractions) * old.length
    points = np.array([np.interp(at_s, old.s, old.points[:, i]) for i in range(3)]).T
    chords = np.diff(points, axis=0)
    steps = np.linalg.norm(chords, axis=1)
    unit = chords / np.maximum(steps, 1e-300)[:, None]
    turns = np.arccos(np.clip(np.sum(unit[1:] * unit[:-1], axis=1), -1.0, 1.0))
    if skip is not None:
        turns = turns[np.abs(at_s[1:-1] - skip) > 1.5 * steps.mean()]
    return steps, turns


def judge(case, scene, obj, ghost, ease, start, end, rotation=True, hold=None, path_tol=1e-3):
    """Plays the re-timed object at every frame against the old path.
    `hold`: the point where the path stands still, whose frames and the
    steps into and out of it are left out of the speed."""
    old = OldPath(scene, ghost, start, end)
    frames = list(range(int(start), int(end) + 1))
    poses = [pose(scene, obj, f) for f in frames]
    points = np.array([p for p, _, _ in poses])
    steps = np.linalg.norm(np.diff(points, axis=0), axis=1)
    figure(case, "length", old.length)
    first_off = float(np.linalg.norm(points[0] - pose(scene, ghost, start)[0]))
    last_off = float(np.linalg.norm(points[-1] - pose(scene, ghost, end)[0]))
    figure(case, "ends_off", max(first_off, last_off))
    check(first_off <= 1e-5, f"{case}: the start moved by {first_off:.2e}")
    check(last_off <= 1e-5, f"{case}: the end moved by {last_off:.2e}")
    found = [old.nearest(p) for p in points]
    off = max(d for _, d, _ in found) / old.length
    figure(case, "path_off", off)
    check(off <= path_tol, f"{case}: a frame is {off:.2e} of the length off the old path")
    if hold is not None:
        still = np.linalg.norm(points - np.asarray(hold), axis=1) <= 1e-6
        held_before = sum(1 for f in frames if np.linalg.norm(pose(scene, ghost, f)[0] - hold) <= 1e-6)
        figure(case, "hold_frames", float(still.sum()))
        check(abs(int(still.sum()) - held_before) <= 1, f"{case}: held {still.sum()} frames, was {held_before}")
        moving = ~(still[:-1] | still[1:])
        dev = float(np.max(np.abs(steps[moving] / steps[moving].mean() - 1)))
        n = int(round(old.length / steps[moving].mean())) + 1
        _, turns = exact_frames(old, np.linspace(0, 1, n), skip=old.nearest(np.asarray(hold, dtype=float))[2])
        bend = float(turns.max()) ** 2 / 8
        figure(case, "step_dev", dev)
        figure(case, "turn_per_frame_rad", float(turns.max()))
        check(dev <= 2e-3 + bend, f"{case}: steps off constant by {dev:.2e} (turn^2/8: {bend:.2e})")
        return
    curve = EASES[ease]
    err = max(abs(s / old.length - curve((f - start) / (end - start))) for f, (_, _, s) in zip(frames, found))
    figure(case, "distance_err", err)
    check(err <= 2e-3, f"{case}: distance off {ease} by {err:.2e} of the length")
    if ease == "constant":
        # a frame's step against the mean step; where the path turns fast
        # no keys can keep both the length per frame and the chord per
        # frame: the chord may lose the bound of `exact_frames` more
        dev = float(np.max(np.abs(steps / steps.mean() - 1)))
        exact, turns = exact_frames(old, np.linspace(0, 1, len(frames)))
        figure(case, "step_dev", dev)
        figure(case, "step_dev_exact_speed", float(np.max(np.abs(exact / exact.mean() - 1))))
        figure(case, "turn_per_frame_rad", float(turns.max()))
        bend = float(turns.max()) ** 2 / 8
        check(dev <= 2e-3 + bend, f"{case}: steps off constant by {dev:.2e} (turn^2/8: {bend:.2e})")
    if rotation:
        follows(case, scene, obj, ghost, old, frames, found, poses)


def follows(case, scene, obj, ghost, old, frames, found, poses):
    """Rotation and scale at every frame against the old ones at the time
    the old path was where the frame's point is (that time is well
    defined where the old path moves at 5% of its mean speed or more).
    A frame on a key of location and of rotation (or scale) must have
    the old value; one between keys plays their LINEAR blend."""
    keys = {}
    for c in obj.animation_data.action.fcurves:
        group = "rotation" if c.data_path.startswith("rotation") else c.data_path
        keys.setdefault(group, set()).update(round(k.co[0], 3) for k in c.keyframe_points)
    speed = np.gradient(old.s, old.frames)
    fast = speed.mean() * 0.05
    worst = {"rotation": [0.0, 0.0], "scale": [0.0, 0.0]}
    on_keys = slow = 0
    for f, (f_old, _, _), (_, q, scale) in zip(frames, found, poses):
        if np.interp(f_old, old.frames, speed) < fast:
            slow += 1
            continue
        _, q_old, scale_old = pose(scene, ghost, f_old)
        off = {"rotation": angle(q, q_old), "scale": float(np.max(np.abs(scale / scale_old - 1)))}
        for group, value in off.items():
            keyed = round(f, 3) in keys["location"] and round(f, 3) in keys.get(group, ())
            on_keys += keyed and group == "rotation"
            slot = worst[group]
            slot[0 if keyed else 1] = max(slot[0 if keyed else 1], value)
    figure(case, "rotation_off_rad_on_keys", worst["rotation"][0])
    figure(case, "rotation_off_rad_between", worst["rotation"][1])
    figure(case, "scale_off_on_keys", worst["scale"][0])
    figure(case, "scale_off_between", worst["scale"][1])
    figure(case, "frames_on_rotation_keys", float(on_keys))
    figure(case, "frames_slow", float(slow))
    if len(keys.get("rotation", ())) > 2:  # it turns: a check on a few keys at least
        enough = min(3, len(frames) // 2)
        check(on_keys >= enough, f"{case}: only {on_keys} frames on rotation keys to check")
    check(worst["rotation"][0] <= 1e-4, f"{case}: a rotation key is {worst['rotation'][0]:.2e} rad off the warp")
    check(worst["scale"][0] <= 1e-4, f"{case}: a scale key is {worst['scale'][0]:.2e} off the warp")


def dolly(scene, name="Dolly"):
    """5 keys at uneven frames along a gentle path; Blender's default
    handles start and end it at rest, so its speed was off by 1 (all of
    its mean)."""
    return keyed_empty(
        scene,
        name,
        [(1, (0, 0, 0)), (8, (1, 0.2, 0.1)), (20, (5, 1.5, 0.4)), (42, (8, 4, 1.0)), (60, (12, 5, 1.5))],
        rotations=[(1, (0, 0, 0)), (15, (0.2, 0, 0.9)), (33, (0, 0.3, 1.4)), (60, (0.1, 0, 3.0))],
        scales=[(1, (1, 1, 1)), (30, (1.5, 1.5, 1)), (60, (1, 1, 2))],
    )


def corner(scene, name="Corner"):
    """5 uneven keys whose path turns through a right angle in a few
    frames: a chord a frame long cuts the turn."""
    return keyed_empty(
        scene,
        name,
        [(1, (0, 0, 0)), (8, (1, 0.5, 0.2)), (20, (6, 1, 1)), (42, (7, 5, 0.5)), (60, (12, 5, 2))],
        rotations=[(1, (0, 0, 0)), (15, (0.2, 0, 0.9)), (33, (0, 0.3, 1.4)), (60, (0.1, 0, 3.0))],
    )


def run(case, scene, obj, ease, start, end, rotation=True, hold=None, path_tol=1e-3, **props):
    """Runs the operator on `obj` alone and judges it; a path that already
    plays as asked (two keys with Blender's handles are smoothstep) is
    left as it was, and says so."""
    ghost = ghost_of(scene, obj)
    select_only(obj)
    before = keys_of(obj)
    result, lines = retime_reporting(ease=ease, **props)
    check(result == {"FINISHED"}, f"{case}: the operator did not finish ({lines})")
    line = next((x for x in lines if x.startswith(f"{obj.name}: ")), None)
    check(line is not None, f"{case}: no report naming {obj.name} in {lines}")
    print(f"report {case} {line}", flush=True)
    if "left as it was" in line:
        check(keys_of(obj) == before, f"{case}: left as it was, but its keys changed")
    else:
        loc = [c for c in obj.animation_data.action.fcurves if c.data_path == "location"]
        check(all(k.interpolation == "LINEAR" for c in loc for k in c.keyframe_points), f"{case}: keys not LINEAR")
    judge(case, scene, obj, ghost, ease, start, end, rotation=rotation, hold=hold, path_tol=path_tol)
    return line


def test_eases():
    for ease in ("constant", "smoothstep"):
        scene = fresh_scene()
        line = run(ease, scene, dolly(scene), ease, 1, 60)
        if ease == "constant":
            check(
                re.fullmatch(r"Dolly: 5 keys \u2192 60, speed even to [0-9.e-]+ \(was 1\)", line),
                f"the report reads {line!r}",
            )
            speed = float(re.search(r"even to ([0-9.e-]+)", line).group(1))
            check(speed <= 1e-4, f"the report says the speed is even to {speed}")
            dev = FIGURES[ease]["step_dev"]
            check(dev <= 2e-3, f"the dolly's steps are off constant by {dev:.2e}")


def test_a_tight_turn():
    scene = fresh_scene()
    run("corner", scene, corner(scene), "constant", 1, 60)


def test_quaternions_and_an_ease_at_30_fps():
    scene = fresh_scene(fps=30, start=10, end=100)
    q = [(10, (1, 0, 0, 0)), (40, (0.8, 0.2, 0.5, 0.2)), (100, (0.3, 0.6, 0.2, 0.7))]
    keys = [(10, (0, 0, 5)), (25, (3, -2, 6)), (70, (8, 2, 3)), (77, (9, 3, 3)), (100, (10, 8, 4))]
    run("crane", scene, keyed_empty(scene, "Crane", keys, quaternions=q), "ease-in-out-sine", 10, 100)


def test_moved_handles():
    """A segment whose handles are not a third of the way along in time:
    no cubic in time, so the add-on splits it until it plays as Blender."""
    scene = fresh_scene()
    obj = keyed_empty(scene, "Swoop", [(1, (0, 0, 0)), (30, (5, 2, 0)), (60, (8, -3, 1))])
    for c in obj.animation_data.action.fcurves:
        k = c.keyframe_points[1]
        k.handle_left_type = k.handle_right_type = "FREE"
        k.handle_right = (k.co[0] + 20, k.co[1] + 3)
        k.handle_left = (k.co[0] - 4, k.co[1] - 1)
    run("moved_handles", scene, obj, "constant", 1, 60, rotation=False)


def test_a_hold():
    """The path stops for 12 frames: the hold keeps its frames, the speed
    is even before and after it."""
    scene = fresh_scene(start=1, end=80)
    keys = [(1, (0, 0, 0)), (9, (2, 1, 0)), (30, (5, 3, 1)), (42, (5, 3, 1)), (55, (9, 3, 2)), (80, (10, 6, 2))]
    run("hold", scene, keyed_empty(scene, "Pause", keys), "constant", 1, 80, rotation=False, hold=(5, 3, 1))


def test_a_stop():
    """A slow leg (frames 58 to 79) between fast ones: Blender clamps each
    of its handles to the other key's value, so the path stops for an
    instant in its middle, every axis at once; gltf_pace left that path
    as it was until the add-on put a key at rest there. It ends in a
    hold."""
    scene = fresh_scene(fps=30, start=10, end=95)
    keys = [  # as a random draw made them: the failure needed the exact values
        (10, (0.0, 0.0, 0.0)),
        (30, (2.545598193707391, 0.7204573974561105, -0.25871134030901644)),
        (46, (5.417201836081441, 1.3658614005815133, -0.702260895511549)),
        (51, (7.1365282302322885, 1.6532102445096122, -0.8189313547505188)),
        (58, (8.44935666810067, 2.215451420175076, -0.5837455101227454)),
        (79, (9.057497974204075, 2.485299653846576, -0.47077730293575987)),
        (88, (11.09462923500175, 3.6607530009928446, 0.4439213253421052)),
        (95, (11.09462923500175, 3.6607530009928446, 0.4439213253421052)),
    ]
    obj = keyed_empty(scene, "Stop", keys)
    line = run("stop", scene, obj, "constant", 10, 95, rotation=False, hold=keys[-1][1])
    check("left as it was" not in line, f"stop: {line}")


def test_a_helix():
    """A path that turns in three dimensions all along: 9 keys on a helix
    at uneven frames, keyed with a 2-turn roll."""
    scene = fresh_scene(fps=25, start=1, end=120)
    frames = [1, 6, 20, 31, 50, 58, 80, 101, 120]
    keys = [(f, (4 * math.cos(i * 0.7), 4 * math.sin(i * 0.7), 0.6 * i)) for i, f in enumerate(frames)]
    rolls = [(f, (0, 0, 1.5 * i)) for i, f in enumerate(frames[::2])]
    run("helix", scene, keyed_empty(scene, "Helix", keys, rotations=rolls), "constant", 1, 120)


def random_path(rng, n):
    """n keys at uneven frames (4 to 24 apart), each leg 0.5 to 3 long and
    turning up to 35 degrees from the one before."""
    frame, point = rng.randint(-5, 10), np.zeros(3)
    direction = np.array([1.0, 0.0, 0.0])
    keys = [(frame, tuple(point))]
    for _ in range(n - 1):
        axis = np.cross(direction, rng_unit(rng))
        axis /= np.linalg.norm(axis)
        angle = math.radians(rng.uniform(0, 35))
        direction = direction * math.cos(angle) + np.cross(axis, direction) * math.sin(angle)
        point = point + direction * rng.uniform(0.5, 3.0)
        frame += rng.randint(4, 24)
        keys.append((frame, tuple(point)))
    return keys


def rng_unit(rng):
    v = np.array([rng.gauss(0, 1) for _ in range(3)])
    return v / np.linalg.norm(v)


def turn_per_frame(scene, keys, ease, fps):
    """The largest turn (radians) of a path keyed at `keys` from frame to
    frame, played with `ease`."""
    start, end = keys[0][0], keys[-1][0]
    probe = keyed_empty(fresh_scene(fps=fps, start=start, end=end), "Probe", keys)
    old = OldPath(bpy.context.scene, probe, start, end)
    u = np.linspace(0, 1, end - start + 1)
    _, turns = exact_frames(old, [EASES[ease](x) for x in u])
    bpy.data.objects.remove(probe)
    return float(turns.max())


def test_random_paths(seed, count, max_turn=0.15):
    """`count` paths of 2 to 9 keys at 24, 25 or 30 fps, each with a
    random ease (or constant speed and a hold) and a random roll; a path
    is drawn again while, as eased, it turns by more than `max_turn`
    radians from one frame to the next: a frame between two keys lies on
    their chord, which cuts a tighter turn by more than the test allows
    (the corner case is such a path)."""
    rng = random.Random(seed)
    print(f"random paths: seed {seed}", flush=True)
    for i in range(count):
        n, fps, held = rng.randint(2, 9), rng.choice([24, 25, 30]), rng.random() < 0.25
        ease = "constant" if held else rng.choice(sorted(EASES))
        for drawn in range(1, 201):
            keys = random_path(rng, n)
            if held:  # the path stops at a key for 5 to 15 frames
                k = rng.randrange(len(keys))
                pause = rng.randint(5, 15)
                keys = keys[: k + 1] + [(keys[k][0] + pause, keys[k][1])] + [(f + pause, p) for f, p in keys[k + 1 :]]
            turn = turn_per_frame(bpy.context.scene, keys, ease, fps)
            if turn <= max_turn:
                break
        else:
            raise AssertionError(f"random{i}: no path of {n} keys turning less than {max_turn} rad a frame")
        start, end = keys[0][0], keys[-1][0]
        rolls = [(f, tuple(rng.uniform(-0.5, 0.5) for _ in range(3))) for f, _ in keys[:: rng.randint(1, 3)]]
        scene = fresh_scene(fps=fps, start=start, end=end)
        case = f"random{i}"
        hold = keys[k][1] if held else None
        print(
            f"case {case}: {len(keys)} keys, frames {start}..{end} at {fps} fps, {ease}"
            f"{f', holding {pause} frames at key {k}' if held else ''}, "
            f"turning {turn:.3f} rad a frame at most (draw {drawn})",
            flush=True,
        )
        obj = keyed_empty(scene, f"Path{i}", keys, rotations=rolls)
        run(case, scene, obj, ease, start, end, rotation=not held, hold=hold)


def refused(obj, *words):
    select_only(obj)
    before = keys_of(obj) if obj.animation_data and obj.animation_data.action else None
    try:
        retime()
    except RuntimeError as e:
        message = str(e)
    else:
        raise AssertionError(f"{obj.name} was not refused")
    print(f"refused {message.strip()}", flush=True)
    for w in (obj.name,) + words:
        check(w in message, f"{obj.name}: {w!r} not in {message!r}")
    if before is not None:
        check(keys_of(obj) == before, f"{obj.name}: keys changed by a refusal")


def test_refusals():
    scene = fresh_scene()
    still = keyed_empty(scene, "Still", [], rotations=[(1, (0, 0, 0)), (20, (0, 0, 1))])
    refused(still, "no location keys")
    plain = bpy.data.objects.new("Plain", None)
    scene.collection.objects.link(plain)
    refused(plain, "no location keys")
    driven = dolly(scene, "Driven")
    d = driven.driver_add("location", 2).driver
    d.expression = "frame / 10"
    refused(driven, "drivers", "Location Z")
    curve = bpy.data.curves.new("Rail", "CURVE")
    rail = bpy.data.objects.new("Rail", curve)
    scene.collection.objects.link(rail)
    follower = dolly(scene, "Follower")
    follow = follower.constraints.new("FOLLOW_PATH")
    follow.target = rail
    refused(follower, "Follow Path")
    child = dolly(scene, "Child")
    child.constraints.new("CHILD_OF").name = "Hold"
    refused(child, "Hold (Child Of)")
    carrier = dolly(scene, "Carrier")
    rider = dolly(scene, "Rider")
    rider.parent = carrier
    refused(rider, "parent Carrier moves")
    # all refused at once: one message names each
    select_only(still, plain, driven)
    try:
        retime()
    except RuntimeError as e:
        for name in ("Still", "Plain", "Driven"):
            check(name in str(e), f"{name} not named in {e}")
    else:
        raise AssertionError("three objects to refuse were not refused")
    # a constraint that only turns it is no reason
    tracked = dolly(scene, "Tracked")
    tracked.constraints.new("TRACK_TO").target = rail
    select_only(tracked)
    check(retime() == {"FINISHED"}, "a Track To constraint was refused")


def test_menus_and_options():
    """The menu entries, the ease field's list, a misspelt ease, the
    options siblings and fps, and two objects playing one action."""
    for menu in ("VIEW3D_MT_object_animation", "GRAPH_MT_key"):
        drawn = getattr(bpy.types, menu)._dyn_ui_initialize()
        check(any(getattr(f, "__module__", "") == "gltf_pace_blender" for f in drawn), f"{menu}: no entry")
    from gltf_pace_blender import gltf_pace, operator

    listed = [n for n, _ in operator._ease_search(None, None, "")]
    check(listed == [n for n, _ in gltf_pace.eases()], "the ease field does not list every ease")
    sine = [n for n, _ in operator._ease_search(None, None, "SINE")]
    check(sine and all("sine" in n for n in sine), f"searching 'SINE' lists {sine}")
    scene = fresh_scene()
    d = dolly(scene)
    select_only(d)
    before = keys_of(d)
    try:
        retime(ease="smoothstp")
    except RuntimeError as e:
        check("did you mean smoothstep" in str(e), f"a misspelt ease reads {e}")
    else:
        raise AssertionError("a misspelt ease was taken")
    check(keys_of(d) == before, "a misspelt ease changed the keys")
    turns = {k: v for k, v in before.items() if k[0] != "location"}
    check(retime(siblings=False) == {"FINISHED"}, "siblings=False: the operator did not finish")
    check({k: v for k, v in keys_of(d).items() if k[0] != "location"} == turns, "siblings=False moved rotation keys")
    scene = fresh_scene()
    obj = dolly(scene)
    # a key every other frame: a frame between two lies on a chord twice
    # as long, which cuts a turn by four times as much
    line = run("fps12", scene, obj, "constant", 1, 60, path_tol=4e-3, fps=12.0)
    count = int(re.search(r"\u2192 (\d+)", line).group(1))
    check(30 <= count <= 34, f"fps=12 over 59 frames at 24 fps wrote {count} keys")
    scene = fresh_scene()
    a = keyed_empty(scene, "Lead", [(1, (0, 0, 0)), (9, (3, 1, 0)), (40, (6, 4, 1))])
    b = bpy.data.objects.new("Twin", None)
    scene.collection.objects.link(b)
    b.animation_data_create()
    b.animation_data.action = a.animation_data.action
    select_only(a, b)
    result, lines = retime_reporting()
    check(result == {"FINISHED"}, "one action, two objects: the operator did not finish")
    check(any(x.startswith("Twin: shares its keys with Lead") for x in lines), f"one action, two objects: {lines}")
    print(f"shared action: {lines}", flush=True)


def test_undo_and_keep_original():
    scene = fresh_scene()
    a = dolly(scene, "A")
    b = keyed_empty(scene, "B", [(1, (0, 0, 0)), (5, (0, 1, 0)), (60, (2, 9, 0))])
    select_only(a, b)
    before = {o.name: keys_of(o) for o in (a, b)}
    bpy.ops.ed.undo_push(message="keyed")
    check(retime(ease="smoothstep") == {"FINISHED"}, "undo case: the operator did not finish")
    check(all(keys_of(bpy.data.objects[n]) != k for n, k in before.items()), "an object was not re-timed")
    bpy.ops.ed.undo()
    after = {n: keys_of(bpy.data.objects[n]) for n in before}
    check(after == before, "one undo did not restore every key")
    print("undo restores every key of 2 objects in one step", flush=True)
    a = bpy.data.objects["A"]
    original = a.animation_data.action
    name = original.name
    select_only(a)
    check(retime(keep_original=True) == {"FINISHED"}, "keep_original: the operator did not finish")
    kept = bpy.data.actions[name]
    check(a.animation_data.action != kept and kept.use_fake_user, "keep_original: the action was not kept")
    check(keys_of_action(kept) == before["A"], "keep_original: the original action changed")
    print(f"keep_original: {a.name} plays {a.animation_data.action.name}; {name} kept", flush=True)


def keys_of_action(action):
    holder = bpy.data.objects.new("holder", None)
    holder.animation_data_create()
    holder.animation_data.action = action
    out = keys_of(holder)
    bpy.data.objects.remove(holder)
    return out


def main():
    bpy.ops.preferences.addon_install(filepath=ZIP, overwrite=True)
    bpy.ops.preferences.addon_enable(module="gltf_pace_blender")
    print(f"blender {bpy.app.version_string}: add-on installed and enabled from {ZIP}", flush=True)
    tests = [
        test_eases,
        test_a_tight_turn,
        test_quaternions_and_an_ease_at_30_fps,
        test_moved_handles,
        test_a_hold,
        test_a_stop,
        test_a_helix,
        lambda: test_random_paths(SEED, COUNT),
        test_refusals,
        test_menus_and_options,
        test_undo_and_keep_original,
    ]
    for test in tests:
        test()
        print(f"ok {getattr(test, '__name__', 'test_random_paths')}", flush=True)
    print("all ok", flush=True)


main()
