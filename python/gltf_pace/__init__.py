"""gltf-pace for Python: re-time glTF 2.0 animation paths (cameras, lights,
objects) for constant speed or an ease curve, measured by arc length.

Every function runs the command line's own code: ``reparam(src).to_bytes()``
is the GLB that ``gltf-pace reparam SRC -o out.glb`` writes, ``inspect(src)``
what ``gltf-pace inspect SRC --json`` prints, and errors carry its messages.
Keyword options are the ``gltf-pace reparam`` flags with underscores
(``max_keys=`` for ``--max-keys``); a flag given more than once takes a list
(``node=["Camera", "Dolly"]``), a switch takes True. The GIL is released
while a file is computed, so threads run files at once.

    import gltf_pace
    result = gltf_pace.reparam("shot.glb", ease="ease-in-out", fps=60)
    print(result.summary)
    result.save("shot-retimed.glb")
"""

import json as _json
import os as _os
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

from . import _native
from ._errors import GltfPaceError, InputError, UsageError
from ._native import Result
from ._options import _pairs

__all__ = [
    "GltfPaceError",
    "InputError",
    "Result",
    "UsageError",
    "eases",
    "inspect",
    "reparam",
    "retime_track",
]

__version__ = "0.1.0"

Source = Union[str, "_os.PathLike[str]", bytes, bytearray, memoryview]


def _source(src: Source) -> Union[str, bytes]:
    if isinstance(src, (bytearray, memoryview)):
        return bytes(src)
    if isinstance(src, bytes):
        return src
    return _os.fspath(src)


def reparam(src: Source, **options: Any) -> Result:
    """Re-times the translation channels of one asset that are paths, as
    ``gltf-pace reparam SRC`` does, without writing anything.

    Args:
        src: a path (str or os.PathLike) to a .glb or .gltf, whose external
            buffers and images resolve beside it; or the bytes of a GLB or
            of glTF JSON with data: URIs.
        **options: the ``gltf-pace reparam`` options, named as its flags
            with underscores; each defaults as the command line does:
            spline="auto", tension=0, continuity=0, bias=0 (cardinal, tcb),
            ease="constant" (``eases()`` lists the names),
            allow_backtrack=False, fps (keys per second; default 30, raised
            or lowered per channel where that plays closer) or samples
            (keys per channel) or tolerance (scene units, or "P%" of the
            path's size), emit="linear" ("linear" or "cubic"),
            arc_length="adaptive-gauss", inverse="newton",
            siblings="warp" ("warp" or "keep"), holds="keep" ("keep" or
            "drop"), node and animation (a name or index, or a list of
            them; default all), joints=False, strict=False,
            max_keys=3000000 (keys per channel), speed (scene units per
            second) or duration (seconds), orient=False with forward="-Z",
            up="+Y" and bank=0 (degrees per unit of curvature),
            space="local" ("local" or "world"), target (quality targets,
            "NAME=VALUE" or a list of them, e.g. "linear-speed=1e-5").

    Returns:
        Result: ``to_bytes()`` the GLB, ``save(path)`` writes as the command
        line does, ``report`` the file's ``--report`` entry, ``summary`` the
        line the command line prints.

    Raises:
        UsageError: bad options, or a node or animation that matches
            nothing (with the closest names).
        InputError: the file cannot be read or re-timed (``--strict``
            faults included); ``.file`` and ``.place`` say where.
    """
    return _native.reparam(_source(src), _pairs(options))


def inspect(src: Source) -> Dict[str, Any]:
    """Every animation channel of an asset and, for translations, the
    played path length (scene units) and speed statistics (units per
    second): the dict ``gltf-pace inspect SRC --json`` prints.

    Args:
        src: a path, or the bytes of a GLB or self-contained glTF.

    Raises:
        InputError: the file cannot be read.
    """
    result: Dict[str, Any] = _json.loads(_native.inspect(_source(src)))
    return result


def eases() -> List[Tuple[str, str]]:
    """Every ease name and form ``ease=`` accepts, with its one-line
    description, as ``gltf-pace eases`` lists them."""
    return _native.eases()


def _track_arrays(
    what: str, times: Any, values: Any, interpolation: str
) -> Tuple[Tuple[bytes, bytes, int, str], Tuple[Any, Any]]:
    """A track's arrays as float64 bytes for the compiled module, and as
    float64 arrays."""
    import numpy as np

    t = np.ascontiguousarray(times, dtype=np.float64)
    v = np.ascontiguousarray(values, dtype=np.float64)
    if t.ndim != 1:
        raise UsageError(f"{what}: times must be a 1-D array of seconds, got shape {t.shape}")
    n = t.shape[0]
    cubic = interpolation == "CUBICSPLINE"
    if v.ndim == 1 and n and v.size == (9 if cubic else 3) * n:
        # a translation's values flat, as an accessor holds them
        v = v.reshape((3 * n, 3) if cubic else (n, 3))
    if cubic and v.ndim == 3 and v.shape[:2] == (n, 3):
        width = v.shape[2]
    elif cubic and v.ndim == 2 and v.shape[0] == 3 * n:
        width = v.shape[1]
    elif not cubic and v.ndim == 2 and v.shape[0] == n:
        width = v.shape[1]
    else:
        want = "(n, 3, width) or (3n, width)" if cubic else "(n, width)"
        raise UsageError(
            f"{what}: values of {n} keys must have shape {want}, got {v.shape}"
        )
    return (t.tobytes(), v.tobytes(), int(width), interpolation), (t, v)


def _arrays(out: Tuple[bytes, bytes, str], width: int) -> Tuple[Any, Any]:
    import numpy as np

    times = np.frombuffer(out[0], dtype=np.float64).copy()
    values = np.frombuffer(out[1], dtype=np.float64).copy()
    shape = (times.shape[0], 3, width) if out[2] == "CUBICSPLINE" else (times.shape[0], width)
    return times, values.reshape(shape)


def retime_track(
    times: Any,
    values: Any,
    interpolation: str = "LINEAR",
    *,
    move_with: Optional[Sequence[Sequence[Any]]] = None,
    **options: Any,
) -> Tuple[Any, ...]:
    """Re-times one translation track for constant speed or an ease, with
    no glTF around it: the same fit, checks, measures and rule of never
    playing worse as ``reparam`` applies to each channel.

    Args:
        times: key times in seconds, shape (n,), increasing (a repeated
            time is a jump).
        values: positions in scene units, shape (n, 3) (or flat, 3n); for
            CUBICSPLINE (n, 3, 3) or (3n, 3) (or flat, 9n): in-tangent,
            value, out-tangent per key, tangents in units per second, as
            glTF stores them.
        interpolation: "LINEAR" (default), "STEP" or "CUBICSPLINE" (any
            case), as a glTF player plays the keys.
        move_with: other tracks of the same object to re-time by the same
            clock, as rotation and scale follow a path: each a tuple
            (times, values[, interpolation[, rotation]]), values of shape
            (k, width) (CUBICSPLINE: (k, 3, width)), rotation True for unit
            quaternions (x, y, z, w) played by slerp (default
            interpolation "LINEAR", rotation False).
        **options: as for ``reparam`` (spline, ease, fps, samples,
            tolerance, emit, holds, max_keys, ...); node, animation and
            joints do not apply.

    Returns:
        (times, values, report), or with move_with (times, values, report,
        moved): the new keys as float64 arrays holding f32 values (what a
        glTF file stores): times (m,), values (m, 3), or (m, 3, 3) for
        emit="cubic"; report the channel's entry as ``--report`` writes it
        (status, reason, speed_dev and ease_err before and after, keys in
        and out, notes); moved a list of (times, values) per move_with
        track. When the track is left (report["status"] == "left",
        report["reason"] says why) the input arrays come back as given.

    Raises:
        UsageError: bad options or arrays.
        InputError: keys the spline cannot be fitted through.
    """
    interpolation = interpolation.upper()
    main, given = _track_arrays("track", times, values, interpolation)
    others = []
    others_given = []
    for i, item in enumerate(move_with or ()):
        if not 2 <= len(item) <= 4:
            raise UsageError(
                f"move_with[{i}]: expected (times, values[, interpolation[, rotation]])"
            )
        interp = str(item[2]).upper() if len(item) > 2 else "LINEAR"
        rotation = bool(item[3]) if len(item) > 3 else False
        arrays, arrays_given = _track_arrays(f"move_with[{i}]", item[0], item[1], interp)
        others.append((arrays, rotation))
        others_given.append(arrays_given)
    out, moved, report_json = _native.retime_track(main, others, _pairs(options))
    report = _json.loads(report_json)
    if out is None:
        new_times, new_values = given[0].copy(), given[1].copy()
        moved_arrays = [(t.copy(), v.copy()) for t, v in others_given]
    else:
        new_times, new_values = _arrays(out, main[2])
        moved_arrays = [_arrays(m, o[0][2]) for m, o in zip(moved, others)]
    if move_with is None:
        return new_times, new_values, report
    return new_times, new_values, report, moved_arrays
