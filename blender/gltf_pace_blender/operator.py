"""The operator `anim.gltf_pace_retime`: every selected object's path
re-timed in place, in one undo step."""

import bpy
from bpy.props import BoolProperty, EnumProperty, FloatProperty, StringProperty

from . import gltf_pace
from .retime import Plan, Refused

_SPLINES = [
    ("auto", "Auto", "The curve Blender plays (its Bezier segments, read as they play)"),
    ("hermite", "Hermite", "The same: the curve Blender plays"),
    ("shape-preserving", "Shape-preserving", "Centripetal Catmull-Rom through the keys, straight runs and corners kept"),
    ("centripetal", "Centripetal", "Centripetal Catmull-Rom through the keys"),
    ("catmull-rom", "Catmull-Rom", "Uniform Catmull-Rom through the keys"),
    ("chordal", "Chordal", "Chordal Catmull-Rom through the keys"),
    ("cardinal", "Cardinal", "Cardinal spline through the keys (tension 0)"),
    ("tcb", "TCB", "Kochanek-Bartels through the keys (0, 0, 0)"),
    ("four-point", "Four-point", "The cubic through the four nearest keys"),
    ("blended-parabolas", "Blended parabolas", "Overhauser: blended parabolas through the keys"),
    ("bezier", "Bezier", "Bernstein segments through the keys"),
    ("bspline", "B-spline", "Uniform cubic B-spline, the keys as control points"),
    ("natural", "Natural", "Natural cubic spline through the keys"),
    ("linear", "Linear", "Straight lines between the keys"),
]


def _ease_search(self, context, edit_text):
    """Every ease name and form gltf_pace knows, with its description."""
    text = edit_text.lower()
    return [(n, d) for n, d in gltf_pace.eases() if text in n.lower() or text in d.lower()]


def _scene_fps(scene):
    return scene.render.fps / scene.render.fps_base


class ANIM_OT_gltf_pace_retime(bpy.types.Operator):
    """Re-time the selected objects' location keys for constant speed or an ease, \
measured along the path Blender plays; rotation and scale follow"""

    bl_idname = "anim.gltf_pace_retime"
    bl_label = "Re-time Path (gltf-pace)"
    bl_options = {"REGISTER", "UNDO"}

    ease: StringProperty(
        name="Ease",
        description="Distance along the path over time: a name, or a form such as cubic-bezier(0.4,0,0.2,1)",
        default="constant",
        search=_ease_search,
    )
    spline: EnumProperty(name="Spline", description="The path between the keys", items=_SPLINES, default="auto")
    fps: FloatProperty(
        name="Keys per Second",
        description="New keys a second (default: the scene's frame rate, a key on every frame)",
        min=0.01,
        soft_max=240.0,
        default=24.0,
        options={"SKIP_SAVE"},
    )
    siblings: BoolProperty(
        name="Rotation and Scale Follow",
        description="Re-time rotation and scale keys by the same clock, so the object turns where it turned",
        default=True,
    )
    keep_original: BoolProperty(
        name="Keep Original Action",
        description="Work on a copy of the action; the original is kept (with a fake user)",
        default=False,
    )
    allow_backtrack: BoolProperty(
        name="Allow Backing Up",
        description="Accept eases that move back along the path (back, elastic, bounce)",
        default=False,
    )

    @classmethod
    def poll(cls, context):
        if getattr(context, "selected_objects", None):
            return True
        cls.poll_message_set("Select the objects whose paths to re-time")
        return False

    def invoke(self, context, event):
        if not self.properties.is_property_set("fps"):
            self.fps = _scene_fps(context.scene)
        return self.execute(context)

    def execute(self, context):
        scene = context.scene
        fps = self.fps if self.properties.is_property_set("fps") else _scene_fps(scene)
        options = {"ease": self.ease.strip(), "spline": self.spline, "fps": fps}
        if self.allow_backtrack:
            options["allow_backtrack"] = True
        try:  # the options alone, before any object is read
            gltf_pace.retime_track([0.0, 1.0], [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]], **options)
        except gltf_pace.GltfPaceError as e:
            self.report({"ERROR"}, str(e))
            return {"CANCELLED"}
        plans, refused, seen = [], [], {}
        for obj in sorted(context.selected_objects, key=lambda o: o.name):
            try:
                plan = Plan(obj, scene, options, self.siblings)
            except Refused as e:
                refused.append(str(e))
                continue
            shared = seen.setdefault(plan.key, obj.name)
            if shared != obj.name and not self.keep_original:
                refused.append(f"{obj.name}: shares its keys with {shared}, re-timed with it")
                continue
            plans.append(plan)
        if not plans:
            self.report({"ERROR"}, "; ".join(refused) or "nothing selected to re-time")
            return {"CANCELLED"}
        for line in refused:
            self.report({"WARNING"}, line)
        for plan in plans:
            self.report({"INFO"}, plan.apply(self.keep_original))
        scene.frame_set(scene.frame_current)
        return {"FINISHED"}
