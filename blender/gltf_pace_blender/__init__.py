"""gltf-pace for Blender: re-times the selected objects' location
animation in place, for constant speed or an ease, measured by arc
length along the path Blender plays; rotation and scale follow."""

bl_info = {
    "name": "gltf-pace: Re-time Path",
    "description": "Re-times the selected objects' paths for constant speed or an ease, in place",
    "version": (0, 1, 0),
    "blender": (3, 4, 0),
    "location": "3D Viewport > Object > Animation; Graph Editor > Key",
    "category": "Animation",
}

if "bpy" in locals():  # a reload from Blender's add-on list
    import importlib

    from . import fcurves, operator, played, refusals, retime

    for module in (fcurves, played, refusals, retime, operator):
        importlib.reload(module)

import bpy  # noqa: E402

from .operator import ANIM_OT_gltf_pace_retime  # noqa: E402


def _menu(self, context):
    self.layout.operator(ANIM_OT_gltf_pace_retime.bl_idname)


_MENUS = ("VIEW3D_MT_object_animation", "GRAPH_MT_key")


def register():
    bpy.utils.register_class(ANIM_OT_gltf_pace_retime)
    for menu in _MENUS:
        getattr(bpy.types, menu).append(_menu)


def unregister():
    for menu in _MENUS:
        getattr(bpy.types, menu).remove(_menu)
    bpy.utils.unregister_class(ANIM_OT_gltf_pace_retime)
