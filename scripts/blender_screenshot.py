# Renders docs/blender.png: the dolly of tests/blender/addon.py seen from
# above, a dot where Blender shows it at every frame, before and after
# the add-on's operator (constant speed), with the line the operator
# reported. Installs and enables the zip as a user does.
#   blender -b --factory-startup --python scripts/blender_screenshot.py -- ZIP OUT.png
# (with BLENDER_USER_SCRIPTS and BLENDER_USER_CONFIG in a temporary folder,
# as scripts/test_blender.sh runs Blender, so that the user's is left alone)
import os
import sys
import tempfile

import bpy

ZIP, OUT = sys.argv[sys.argv.index("--") + 1 :][:2]
KEYS = [(1, (0, 0, 0)), (8, (1, 0.2, 0.1)), (20, (5, 1.5, 0.4)), (42, (8, 4, 1.0)), (60, (12, 5, 1.5))]
SHIFT = 15.0  # the "after" dots, right of the "before" ones (scene units)


def material(name, rgb):
    m = bpy.data.materials.new(name)
    m.diffuse_color = (*rgb, 1.0)
    return m


def dot(name, at, radius, mat, collection):
    mesh = bpy.data.meshes.new(name)
    obj = bpy.data.objects.new(name, mesh)
    collection.objects.link(obj)
    import bmesh

    bm = bmesh.new()
    bmesh.ops.create_uvsphere(bm, u_segments=16, v_segments=8, radius=radius)
    bm.to_mesh(mesh)
    bm.free()
    obj.location = at
    obj.data.materials.append(mat)
    return obj


def label(text, at, size, mat, collection):
    curve = bpy.data.curves.new(text[:20], "FONT")
    curve.body = text.replace("\u2192", "->")  # not in Blender's own font
    curve.size = size
    obj = bpy.data.objects.new(text[:20], curve)
    obj.location = at
    obj.data.materials.append(mat)
    collection.objects.link(obj)


def played(scene, obj):
    """Where Blender shows `obj` at every frame of the scene."""
    out = []
    for f in range(scene.frame_start, scene.frame_end + 1):
        scene.frame_set(f)
        out.append(tuple(obj.matrix_world.translation))
    return out


def operator_line(obj):
    """Runs the operator on `obj`; returns the line it reported."""
    for o in bpy.context.scene.objects:
        o.select_set(o == obj)
    bpy.context.view_layer.objects.active = obj
    with tempfile.TemporaryFile() as out:
        sys.stdout.flush()
        saved = os.dup(1)
        os.dup2(out.fileno(), 1)
        try:
            bpy.ops.anim.gltf_pace_retime("EXEC_DEFAULT", ease="constant")
        finally:
            sys.stdout.flush()
            os.dup2(saved, 1)
            os.close(saved)
        out.seek(0)
        text = out.read().decode()
    return next(x.split(": ", 1)[1] for x in text.splitlines() if x.startswith("Info: Dolly"))


def main():
    bpy.ops.preferences.addon_install(filepath=ZIP, overwrite=True)
    bpy.ops.preferences.addon_enable(module="gltf_pace_blender")
    bpy.ops.wm.read_factory_settings(use_empty=True)
    bpy.ops.preferences.addon_enable(module="gltf_pace_blender")
    scene = bpy.context.scene
    scene.frame_start, scene.frame_end = 1, 60
    dolly = bpy.data.objects.new("Dolly", None)
    scene.collection.objects.link(dolly)
    for frame, location in KEYS:
        dolly.location = location
        dolly.keyframe_insert("location", frame=frame)
    before = played(scene, dolly)
    line = operator_line(dolly)
    after = played(scene, dolly)

    shown = bpy.data.collections.new("Shown")
    scene.collection.children.link(shown)
    ink = material("ink", (0.1, 0.1, 0.1))
    old = material("before", (0.85, 0.3, 0.2))
    new = material("after", (0.15, 0.5, 0.85))
    for i, p in enumerate(before):
        dot(f"b{i}", (p[0], p[1], 0), 0.09, old, shown)
    for frame, p in KEYS:
        dot(f"k{frame}", (p[0], p[1], 0), 0.2, ink, shown)
    for i, p in enumerate(after):
        dot(f"a{i}", (p[0] + SHIFT, p[1], 0), 0.09, new, shown)
    label("Before: 5 keys, frames 1, 8, 20, 42, 60", (-0.5, 6.6, 0), 0.6, ink, shown)
    label("(Blender's default handles)", (-0.5, 5.8, 0), 0.5, ink, shown)
    label("After: Object > Animation >", (SHIFT - 0.5, 6.6, 0), 0.6, ink, shown)
    label("Re-time Path (gltf-pace), ease constant", (SHIFT - 0.5, 5.8, 0), 0.5, ink, shown)
    label(f"Info: {line}", (SHIFT - 0.5, -1.4, 0), 0.5, ink, shown)
    label("a dot where Blender shows the empty at each frame, seen from above", (-0.5, -1.4, 0), 0.5, ink, shown)

    cam = bpy.data.cameras.new("Top")
    cam.type = "ORTHO"
    cam.ortho_scale = 29.6
    cam_obj = bpy.data.objects.new("Top", cam)
    cam_obj.location = (13.5, 2.75, 20)
    scene.collection.objects.link(cam_obj)
    scene.camera = cam_obj
    dolly.hide_render = True

    scene.render.engine = "BLENDER_WORKBENCH"
    scene.display.shading.light = "FLAT"
    scene.display.shading.color_type = "MATERIAL"
    scene.display.shading.background_type = "WORLD"
    world = bpy.data.worlds.new("Paper")
    world.color = (1, 1, 1)
    scene.world = world
    scene.view_settings.view_transform = "Standard"
    scene.render.resolution_x, scene.render.resolution_y = 1400, 540
    scene.render.resolution_percentage = 100
    scene.render.film_transparent = False
    scene.render.image_settings.file_format = "PNG"
    scene.render.image_settings.color_mode = "RGB"
    scene.render.image_settings.compression = 100
    scene.render.filepath = os.path.abspath(OUT)
    scene.frame_set(1)
    bpy.ops.render.render(write_still=True)
    print(f"{OUT}: {line}", flush=True)


main()
