"""Why an object's path cannot be re-timed in place: whatever makes the
path Blender plays something other than its location keys."""

# constraints that turn or scale an object but never move it
_KEEP_LOCATION = {
    "COPY_ROTATION",
    "LIMIT_ROTATION",
    "TRACK_TO",
    "DAMPED_TRACK",
    "LOCKED_TRACK",
    "COPY_SCALE",
    "LIMIT_SCALE",
    "MAINTAIN_VOLUME",
    "STRETCH_TO",
}
_AXES = "XYZ"


def _title(identifier):
    return identifier.replace("_", " ").title()


def _channel(curve):
    axis = _AXES[curve.array_index] if curve.array_index < 3 else str(curve.array_index)
    return f"{_title(curve.data_path)} {axis}"


def _modifier(m):
    return getattr(m, "name", "") or _title(m.type)


def _moves(obj):
    """What animates `obj` itself (keys, drivers, constraints), or None."""
    anim = obj.animation_data
    if anim is not None:
        curves = getattr(anim.action, "fcurves", None)  # none in Blender 5: any action moves it
        if anim.action is not None and (curves is None or len(curves)):
            return "keys"
        if len(anim.drivers):
            return "drivers"
        if anim.use_nla and any(not t.mute and len(t.strips) for t in anim.nla_tracks):
            return "NLA tracks"
    if any(not c.mute and c.influence > 0 for c in obj.constraints):
        return "constraints"
    return None


def why_not(obj, fcurves):
    """A sentence naming what keeps `obj` (with its action's `fcurves`)
    from being re-timed, or None."""
    name = obj.name
    anim = obj.animation_data
    location = [c for c in fcurves if c.data_path == "location"]
    if anim is None or not location:
        return f"{name}: no location keys to re-time"
    driven = [c for c in anim.drivers if c.data_path in ("location", "delta_location")]
    if driven:
        return f"{name}: drivers set its location ({', '.join(_channel(c) for c in driven)})"
    moving = [
        c
        for c in obj.constraints
        if not c.mute and c.influence > 0 and c.type not in _KEEP_LOCATION
    ]
    if moving:
        named = [c.name if c.name == _title(c.type) else f"{c.name} ({_title(c.type)})" for c in moving]
        return f"{name}: constraints move it ({', '.join(named)}); the keys are not the path it plays"
    parent = obj.parent
    while parent is not None:
        how = _moves(parent)
        if how:
            return (
                f"{name}: its parent {parent.name} moves ({how}), so its keys are not the path it plays; "
                "re-time the parent, or clear the parent keeping the transform"
            )
        parent = parent.parent
    if anim.use_tweak_mode:
        return f"{name}: its action is being tweaked in the NLA editor; leave tweak mode first"
    nla = [t.name for t in anim.nla_tracks if not t.mute and len(t.strips)]
    if nla and anim.use_nla:
        return f"{name}: NLA tracks play with its action ({', '.join(nla)})"
    action = anim.action
    if action.library is not None:
        return f"{name}: its action {action.name} is linked from {action.library.filepath}; make it local first"
    if any(c.data_path == "delta_location" for c in fcurves):
        return f"{name}: its delta location is animated too, so the keys are not the path it plays"
    muted = [_channel(c) for c in location if c.mute]
    if muted:
        return f"{name}: muted location curves ({', '.join(muted)})"
    modified = [
        f"{_channel(c)}: {', '.join(_modifier(m) for m in c.modifiers)}" for c in location if len(c.modifiers)
    ]
    if modified:
        return f"{name}: location curve modifiers ({'; '.join(modified)}); apply or remove them first"
    for c in location:
        points = c.keyframe_points
        for p in list(points)[:-1]:
            if p.interpolation == "CONSTANT":
                return (
                    f"{name}: {_channel(c)} steps (Constant interpolation at frame {p.co[0]:g}); "
                    "a stepped path has no speed to even out"
                )
    return None
