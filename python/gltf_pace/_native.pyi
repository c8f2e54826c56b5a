"""The compiled half of gltf_pace (see gltf_pace/__init__.py)."""

__all__ = [
    "Result",
    "check_options",
    "eases",
    "inspect",
    "matched_nowhere",
    "option_flags",
    "plan",
    "reparam",
    "report_schema",
    "retime_track",
    "run_job",
]

from typing import Any, List, Optional, Tuple, Union

from typing_extensions import final

_Pairs = List[Tuple[str, Optional[str]]]
_TrackBytes = Tuple[bytes, bytes, int, str]
_TrackOut = Tuple[bytes, bytes, str]

@final
class Result:
    """The result of ``gltf_pace.reparam``: the re-timed asset in memory."""

    @property
    def report(self) -> Any: ...
    @property
    def summary(self) -> str: ...
    def to_bytes(self) -> bytes: ...
    def save(
        self, path: Any, *, embed: bool = False, external: bool = False, in_place: bool = False
    ) -> List[str]: ...

def option_flags() -> List[Tuple[str, str, Optional[str], bool, str]]: ...
def check_options(pairs: _Pairs) -> None: ...
def reparam(src: Union[str, bytes], pairs: _Pairs) -> Result: ...
def inspect(src: Union[str, bytes]) -> str: ...
def eases() -> List[Tuple[str, str]]: ...
def report_schema() -> int: ...
def retime_track(
    main: _TrackBytes, siblings: List[Tuple[_TrackBytes, bool]], pairs: _Pairs
) -> Tuple[Optional[_TrackOut], List[_TrackOut], str]: ...
def plan(inputs: List[str], out_dir: str, external: bool) -> Tuple[List[Tuple[str, str]], List[str]]: ...
def run_job(
    input: str,
    output: str,
    pairs: _Pairs,
    *,
    data: Optional[bytes] = None,
    base: Optional[str] = None,
    named: Optional[str] = None,
    embed: bool = False,
    external: bool = False,
    single: bool = False,
    threads: int = 0,
) -> Tuple[str, str, bool, List[List[Optional[str]]]]: ...
def matched_nowhere(
    pairs: _Pairs, files: List[Tuple[List[str], List[Optional[str]], List[Optional[str]]]]
) -> List[str]: ...
