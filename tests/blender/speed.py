# Plays glTF files with Blender's own importer and prints, per file, the
# speed_dev of one object's location as Blender's F-curves play it:
#   blender -b --python speed.py -- OBJECT FILE...
# prints one line per file: "speed_dev FILE KEYS INTERPOLATION VALUE".
# Speeds are chords between four samples inside each keyframe interval
# (none across a key, each long enough that Blender's f32 positions do not
# blur it), against their mean.
import math
import sys

import numpy

numpy.bool = bool  # Blender 3.4's importer uses the alias Debian's numpy dropped
import bpy  # noqa: E402

args = sys.argv[sys.argv.index("--") + 1 :]
name, files = args[0], args[1:]
for f in files:
    bpy.ops.wm.read_factory_settings(use_empty=True)
    bpy.ops.import_scene.gltf(filepath=f)
    obj = bpy.data.objects[name]
    action = obj.animation_data.action
    fps = bpy.context.scene.render.fps / bpy.context.scene.render.fps_base
    curves = sorted(
        (c for c in action.fcurves if c.data_path == "location"),
        key=lambda c: c.array_index,
    )
    keys = sorted({k.co[0] for c in curves for k in c.keyframe_points})
    speeds = []
    for a, b in zip(keys, keys[1:]):
        frames = [a + (b - a) * q for q in (0.125, 0.375, 0.625, 0.875)]
        points = [[c.evaluate(fr) for c in curves] for fr in frames]
        for i in range(3):
            dt = (frames[i + 1] - frames[i]) / fps
            speeds.append(math.dist(points[i], points[i + 1]) / dt)
    mean = sum(speeds) / len(speeds)
    dev = max(abs(v / mean - 1) for v in speeds)
    interpolation = curves[0].keyframe_points[0].interpolation
    print(f"speed_dev {f} {len(keys)} {interpolation} {dev:.6e}", flush=True)
