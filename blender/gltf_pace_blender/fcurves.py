"""The F-curves an object's action plays for it, in every Blender this
add-on knows: `action.fcurves` up to 4.3, the channelbag of the object's
action slot from 4.4 on (where `action.fcurves` is only the first slot's,
and is gone in 5.0)."""

import bpy


class Unsupported(Exception):
    """This Blender stores actions in a way the add-on does not know."""


def object_fcurves(anim_data):
    """The F-curves of `anim_data.action` that animate its owner: a list,
    empty when the action has none for it (or no slot is assigned)."""
    action = anim_data.action
    if action is None:
        return []
    if hasattr(anim_data, "action_slot"):  # Blender 4.4+: layered actions
        slot = anim_data.action_slot
        if slot is None:
            return []
        try:
            from bpy_extras.anim_utils import action_get_channelbag_for_slot
        except ImportError:
            action_get_channelbag_for_slot = None
        if action_get_channelbag_for_slot is not None:
            bag = action_get_channelbag_for_slot(action, slot)
            return list(bag.fcurves) if bag is not None else []
    if hasattr(action, "fcurves"):
        return list(action.fcurves)
    raise Unsupported(
        f"Blender {bpy.app.version_string}: its actions hold F-curves in a way "
        "this add-on does not know (tested: 3.4; written for the slotted actions of 4.4 to 5.x)"
    )


def assign_copy(anim_data):
    """Gives the owner a copy of its action (the original kept with a fake
    user, so it is saved), in the same slot; returns the copy."""
    original = anim_data.action
    slot = getattr(anim_data, "action_slot", None)
    identifier = slot.identifier if slot is not None else None
    copy = original.copy()
    copy.name = f"{original.name} (re-timed)"
    original.use_fake_user = True
    anim_data.action = copy
    if identifier is not None and getattr(anim_data, "action_slot", None) is None:
        for candidate in copy.slots:
            if candidate.identifier == identifier:
                anim_data.action_slot = candidate
                break
    return copy


def write_linear(curve, frames, values):
    """Replaces the curve's keys with LINEAR keys at `frames` (f32 as
    Blender stores them) holding `values`."""
    points = curve.keyframe_points
    points.clear()
    points.add(len(frames))
    co = [0.0] * (2 * len(frames))
    co[0::2] = [float(f) for f in frames]
    co[1::2] = [float(v) for v in values]
    points.foreach_set("co", co)
    points.foreach_set("handle_left", co)
    points.foreach_set("handle_right", co)
    for point in points:
        point.interpolation = "LINEAR"
        point.handle_left_type = "VECTOR"
        point.handle_right_type = "VECTOR"
    curve.update()
