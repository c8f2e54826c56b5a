"""The exceptions gltf_pace raises: every one is a GltfPaceError."""

from typing import Optional


class GltfPaceError(Exception):
    """Base of every error gltf_pace raises (an internal error, a bug,
    is raised as this class itself)."""


class UsageError(GltfPaceError, ValueError):
    """Bad options or arguments, with the command line's message and its
    closest-name hint ("--ease ease-in-ot: unknown ease; did you mean
    ease-in-out?"); the command line's exit status 2."""


class InputError(GltfPaceError):
    """An input that cannot be read, re-timed or written, with the
    command line's message; the command line's exit status 1.

    Attributes:
        file: the file the message names (None for arrays or bytes
            without a name).
        place: where inside it, as a glTF JSON path such as
            ``animations[0].samplers[2].output`` (None when the file as
            a whole is at fault).
    """

    def __init__(
        self, message: str, file: Optional[str] = None, place: Optional[str] = None
    ) -> None:
        super().__init__(message)
        self.file = file
        self.place = place

    def __reduce__(self):  # type: ignore[no-untyped-def]
        # keeps .file and .place through pickling (a Dask task's error)
        return (type(self), (str(self), self.file, self.place))
