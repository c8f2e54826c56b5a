"""Typed interface of gltf_pace (see __init__.py for the documentation)."""

import os
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union, overload

import numpy as np
import numpy.typing as npt
from typing_extensions import TypedDict, Unpack, final

from ._errors import GltfPaceError as GltfPaceError
from ._errors import InputError as InputError
from ._errors import UsageError as UsageError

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
__version__: str

_Source = Union[str, os.PathLike[str], bytes, bytearray, memoryview]
_Selector = Union[str, int, Sequence[Union[str, int]]]
_Array = npt.ArrayLike
_Floats = npt.NDArray[np.float64]

class _Options(TypedDict, total=False):
    """The ``gltf-pace reparam`` options; each absent one defaults as the
    command line does (see ``reparam``)."""

    spline: str
    tension: float
    continuity: float
    bias: float
    ease: str
    allow_backtrack: bool
    fps: float
    samples: int
    tolerance: Union[float, str]
    emit: str
    arc_length: str
    inverse: str
    siblings: str
    holds: str
    node: _Selector
    animation: _Selector
    joints: bool
    strict: bool
    max_keys: int
    speed: float
    duration: float
    orient: bool
    forward: str
    up: str
    bank: float
    space: str
    target: Union[str, Sequence[str]]

@final
class Result:
    """The result of ``reparam``: the re-timed asset in memory."""

    @property
    def report(self) -> Dict[str, Any]:
        """The file's entry in ``--report`` (a fresh dict each time)."""
    @property
    def summary(self) -> str:
        """The line ``gltf-pace reparam`` prints for this file."""
    def to_bytes(self) -> bytes:
        """The asset as GLB bytes."""
    def save(
        self,
        path: Union[str, os.PathLike[str]],
        *,
        embed: bool = False,
        external: bool = False,
        in_place: bool = False,
    ) -> List[str]:
        """Writes the asset; returns the files written, the main one last."""

def reparam(src: _Source, **options: Unpack[_Options]) -> Result: ...
def inspect(src: _Source) -> Dict[str, Any]: ...
def eases() -> List[Tuple[str, str]]: ...
@overload
def retime_track(
    times: _Array,
    values: _Array,
    interpolation: str = "LINEAR",
    *,
    move_with: None = None,
    **options: Unpack[_Options],
) -> Tuple[_Floats, _Floats, Dict[str, Any]]: ...
@overload
def retime_track(
    times: _Array,
    values: _Array,
    interpolation: str = "LINEAR",
    *,
    move_with: Sequence[Sequence[Any]],
    **options: Unpack[_Options],
) -> Tuple[_Floats, _Floats, Dict[str, Any], List[Tuple[_Floats, _Floats]]]: ...
