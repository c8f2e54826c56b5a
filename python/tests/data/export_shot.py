# blender -b --factory-startup --python export_shot.py -- OUT.glb
# An empty keyed at five uneven frames (Blender's default Bezier keys),
# exported as a GLB with its animation sampled at the scene's rate.
import sys
import bpy

out = sys.argv[sys.argv.index("--") + 1]
scene = bpy.context.scene
scene.frame_start, scene.frame_end = 1, 60
dolly = bpy.data.objects.new("Dolly", None)
scene.collection.objects.link(dolly)
for frame, x, y in [(1, 0, 0), (8, 1, 0), (20, 6, 1), (42, 7, 5), (60, 12, 5)]:
    dolly.location = (x, y, 0)
    dolly.keyframe_insert("location", frame=frame)
bpy.ops.export_scene.gltf(filepath=out, export_format="GLB", export_animations=True)
