"""Reading an instance file: the study's HDF5 layouts or atmexp's JSON, by content or suffix."""

from __future__ import annotations

from pathlib import Path

from atmexp.errors import UserError, not_allowed
from atmexp.instances.instance import Instance, read_instance_json

HDF5_MAGIC = b"\x89HDF\r\n\x1a\n"


def detect_format(path: Path) -> str:
    try:
        head = path.read_bytes()[:8] if path.stat().st_size < 1 << 16 else path.open("rb").read(8)
    except OSError as exc:
        raise UserError(f"{path}: cannot read instance file ({exc.strerror})") from None
    if head == HDF5_MAGIC:
        return "hdf5"
    if head.lstrip()[:1] == b"{":
        return "json"
    raise UserError(f"{path}: not an instance file; instance.format: auto detects hdf5 (study layout) or json")


def _read_hdf5(path: Path) -> Instance:
    from atmexp.instances.hdf5 import read_instance_hdf5

    instance, _delays = read_instance_hdf5(path)
    return instance


READERS = {"hdf5": _read_hdf5, "json": read_instance_json}
#: ``instance.format``: auto (by content) or one of the readers.
FILE_FORMATS: tuple[str, ...] = ("auto", *READERS)


def load_instance(path: str | Path, *, format: str = "auto") -> Instance:
    """The instance in ``path``; ``format`` is one of :data:`FILE_FORMATS`."""
    path = Path(path)
    fmt = detect_format(path) if format == "auto" else format
    if fmt not in READERS:
        raise UserError(not_allowed("instance.format", format, FILE_FORMATS))
    return READERS[fmt](path)
