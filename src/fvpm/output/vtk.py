"""VTK XML writers for particle snapshots (.vtp) and time-series collections (.pvd).

File layout written by :func:`write_vtp` (readable by ParaView / VTK >= 6 and meshio):

* ``<VTKFile type="PolyData" version="1.0" byte_order="LittleEndian" header_type="UInt64">``
* one point per particle (``Points``, Float64, 3 components) and one vertex cell per particle
  (``Verts``: Int64 ``connectivity`` 0..N-1 and ``offsets`` 1..N), so the particles render
  without a glyph filter;
* ``PointData``: one ``DataArray`` per entry: floats as Float64, signed integers as Int64,
  unsigned integers as UInt64, booleans as UInt8 (0/1); shape (N,) is a scalar, (N, 3) a
  vector (``NumberOfComponents="3"``);
* ``FieldData`` (inside ``PolyData``, before the ``Piece``): one Float64 tuple per entry, plus
  ``TimeValue`` when ``time`` is given (ParaView reads it as the dataset's time).

Encodings: ``binary=True`` (default) writes ``format="binary"``, i.e. inline base64 of
*one* stream holding a little-endian **UInt64** byte count followed by the little-endian raw
data (uncompressed; this is what VTK's own writer and meshio produce). ``binary=False`` writes
``format="ascii"`` with each float in Python ``repr`` (shortest string that round-trips
exactly); NaN/inf appear there as ``nan``/``inf``, which VTK's ASCII parser rejects (the
array is then dropped on reading; a warning is logged), so use binary when fields may be
non-finite.

Every file is written atomically (:func:`atomic_write`): temp file in the same folder, fsync,
then :func:`os.replace`, so a crash never leaves a half-written file under the final name.

Why this writer and not VTKHDF through h5py: measured, a snapshot of 10⁵ particles with the
eleven fields of a run takes 0.7 s (7 µs per particle, 21 MB), against about 140 µs per
particle for one time step on two cores; with a snapshot every few tens of steps the writer
costs well under 1 % of a run, so a second format would buy nothing at the sizes fvpm runs
today, and every ParaView and VTK reads .vtp/.pvd.
"""

from __future__ import annotations

import base64
import logging
import math
import os
import secrets
import xml.etree.ElementTree as ET
from collections.abc import Mapping, Sequence
from pathlib import Path, PurePath

import numpy as np

__all__ = ["write_vtp", "write_pvd", "atomic_write", "read_vtp", "read_pvd"]

logger = logging.getLogger(__name__)

#: dtype of the per-array byte-count header of inline binary data (``header_type`` attribute).
HEADER_DTYPE = np.dtype("<u8")
_VTK_TYPE = {np.dtype("<f8"): "Float64", np.dtype("<i8"): "Int64", np.dtype("<u8"): "UInt64",
             np.dtype("u1"): "UInt8"}
_NUMPY_TYPE = {name: dtype for dtype, name in _VTK_TYPE.items()}


# --------------------------------------------------------------------------- atomic writes


def atomic_write(path: str | os.PathLike, data: bytes | str) -> Path:
    """Write ``data`` to ``path`` atomically and return the path.

    The bytes go to a hidden temp file in the same folder (``.NAME.RANDOM.tmp``, created with
    mode 0o666 less the umask, like a plain ``open``), are fsync'ed, and the temp file is then
    renamed over ``path`` with :func:`os.replace`. On any error the temp file is removed and
    the previous content of ``path`` (if any) is left untouched. ``str`` is encoded as UTF-8.
    """
    path = Path(path)
    if isinstance(data, str):
        data = data.encode("utf-8")
    tmp = path.with_name(f".{path.name}.{secrets.token_hex(6)}.tmp")
    fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_BINARY", 0), 0o666)
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:  # pragma: no cover - already gone
            pass
        raise
    return path


# --------------------------------------------------------------------------- helpers


def _data_array(parent: ET.Element, values: np.ndarray, binary: bool, **attrs: str) -> None:
    """Append a ``DataArray`` holding ``values`` (already one of the dtypes of _VTK_TYPE)."""
    dtype = values.dtype
    el = ET.SubElement(parent, "DataArray", type=_VTK_TYPE[dtype], **attrs)
    flat = np.ascontiguousarray(values).reshape(-1)
    if binary:
        el.set("format", "binary")
        raw = flat.tobytes()
        header = np.array([len(raw)], dtype=HEADER_DTYPE).tobytes()
        el.text = base64.b64encode(header + raw).decode("ascii")
    else:
        el.set("format", "ascii")
        if flat.dtype.kind == "f" and not np.isfinite(flat).all():
            logger.warning("DataArray %r has NaN/inf in ASCII mode; VTK's ASCII reader rejects "
                           "them (use binary=True)", attrs.get("Name"))
        el.text = " ".join(map(repr, flat.tolist()))


def _as_real(name: str, value, shape_msg: str, keep_int: bool = False) -> np.ndarray:
    """``value`` as little-endian float64, or (keep_int) integers as int64/uint64 and booleans
    as uint8, so that ids, counts and flags reach ParaView as integers."""
    arr = np.asarray(value)
    if np.iscomplexobj(arr) or not (np.issubdtype(arr.dtype, np.number)
                                    or arr.dtype == np.bool_):
        raise ValueError(f"{name}: expected real numbers, got dtype {arr.dtype} ({shape_msg})")
    if keep_int and arr.dtype == np.bool_:
        return arr.astype("u1")
    if keep_int and arr.dtype.kind == "i":
        return arr.astype("<i8")
    if keep_int and arr.dtype.kind == "u":
        return arr.astype("<u8")
    return arr.astype("<f8")


def _xml_bytes(root: ET.Element) -> bytes:
    ET.indent(root, space="  ")
    return ET.tostring(root, encoding="utf-8", xml_declaration=True) + b"\n"


# --------------------------------------------------------------------------- .vtp


def write_vtp(path: str | os.PathLike,
              positions,
              point_data: Mapping[str, np.ndarray] | None = None,
              field_data: Mapping[str, float] | None = None,
              *,
              time: float | None = None,
              binary: bool = True) -> Path:
    """Write particles as a VTK XML PolyData file (one vertex per particle); return the path.

    Parameters
    ----------
    path : destination ``.vtp`` file (its folder must exist).
    positions : (N, 3) array of particle centres (stored as Float64).
    point_data : name -> array of shape (N,) (scalar) or (N, 3) (vector); floats are stored
        as Float64, integers as Int64/UInt64, booleans as UInt8.
    field_data : name -> real scalar, stored as one-tuple Float64 field data.
    time : if given, stored as field data ``TimeValue`` (may not also be in ``field_data``).
    binary : inline base64 (UInt64 header, little-endian) if True, else ASCII.

    Raises ``ValueError`` on wrong shapes, non-real data, empty/non-str names or a clash with
    ``TimeValue``. Nothing is written unless all inputs are valid.
    """
    pos = _as_real("positions", positions, "shape (N, 3)")
    if pos.ndim != 2 or pos.shape[1] != 3:
        raise ValueError(f"positions: expected shape (N, 3), got {pos.shape}")
    n = pos.shape[0]

    arrays: list[tuple[str, np.ndarray]] = []
    for name, value in (point_data or {}).items():
        if not isinstance(name, str) or not name:
            raise ValueError(f"point_data names must be non-empty strings, got {name!r}")
        arr = _as_real(f"point_data[{name!r}]", value, f"shape ({n},) or ({n}, 3)",
                       keep_int=True)
        if arr.shape not in ((n,), (n, 3)):
            raise ValueError(f"point_data[{name!r}]: expected shape ({n},) or ({n}, 3), "
                             f"got {arr.shape}")
        arrays.append((name, arr))

    fields: dict[str, float] = {}
    for name, value in (field_data or {}).items():
        if not isinstance(name, str) or not name:
            raise ValueError(f"field_data names must be non-empty strings, got {name!r}")
        arr = _as_real(f"field_data[{name!r}]", value, "a scalar")
        if arr.size != 1:
            raise ValueError(f"field_data[{name!r}]: expected a scalar, got shape {arr.shape}")
        fields[name] = float(arr.reshape(()))
    if time is not None:
        if "TimeValue" in fields:
            raise ValueError("field_data['TimeValue'] clashes with time=; give only one")
        fields["TimeValue"] = float(time)

    root = ET.Element("VTKFile", type="PolyData", version="1.0", byte_order="LittleEndian",
                      header_type="UInt64")
    poly = ET.SubElement(root, "PolyData")
    if fields:
        fd_el = ET.SubElement(poly, "FieldData")
        for name, value in fields.items():
            _data_array(fd_el, np.array([value], dtype="<f8"), binary, Name=name,
                        NumberOfTuples="1")
    piece = ET.SubElement(poly, "Piece", NumberOfPoints=str(n), NumberOfVerts=str(n),
                          NumberOfLines="0", NumberOfStrips="0", NumberOfPolys="0")
    pd_el = ET.SubElement(piece, "PointData")
    for name, arr in arrays:
        attrs = {"Name": name}
        if arr.ndim == 2:
            attrs["NumberOfComponents"] = str(arr.shape[1])
        _data_array(pd_el, arr, binary, **attrs)
    pts = ET.SubElement(piece, "Points")
    _data_array(pts, pos, binary, Name="Points", NumberOfComponents="3")
    verts = ET.SubElement(piece, "Verts")
    _data_array(verts, np.arange(n, dtype="<i8"), binary, Name="connectivity")
    _data_array(verts, np.arange(1, n + 1, dtype="<i8"), binary, Name="offsets")

    out = atomic_write(path, _xml_bytes(root))
    logger.debug("wrote %s (%d particles, %d point arrays)", out, n, len(arrays))
    return out


# --------------------------------------------------------------------------- .pvd


def write_pvd(path: str | os.PathLike,
              entries: Sequence[tuple[float, str | os.PathLike]]) -> Path:
    """Write a ParaView collection (.pvd) listing ``(time, file)`` entries; return the path.

    ``file`` should be relative to the folder of the .pvd (ParaView resolves it from there);
    it is written with forward slashes. Times must be finite. Entries are written in the
    order given. Raises ``ValueError`` on a non-finite time.
    """
    root = ET.Element("VTKFile", type="Collection", version="0.1", byte_order="LittleEndian")
    coll = ET.SubElement(root, "Collection")
    for time, file in entries:
        t = float(time)
        if not math.isfinite(t):
            raise ValueError(f"write_pvd: non-finite time {t!r} for {file!s}")
        ET.SubElement(coll, "DataSet", timestep=repr(t), group="", part="0",
                      file=PurePath(file).as_posix())
    return atomic_write(path, _xml_bytes(root))


# --------------------------------------------------------------------------- readers


def read_pvd(path: str | os.PathLike) -> list[tuple[float, Path]]:
    """The (time, file) entries of a .pvd collection, files resolved from its folder."""
    path = Path(path)
    root = ET.parse(path).getroot()
    return [(float(ds.get("timestep")), path.parent / ds.get("file"))
            for ds in root.iter("DataSet")]


def read_vtp(path: str | os.PathLike) -> tuple[np.ndarray, dict]:
    """Positions (N, 3) and point data {name: (N,) or (N, 3)} of a .vtp written by
    :func:`write_vtp` (either encoding); for reports, which must not need VTK installed."""
    root = ET.parse(path).getroot()
    piece = root.find("PolyData/Piece")
    n = int(piece.get("NumberOfPoints"))

    def values(el):
        dtype = _NUMPY_TYPE[el.get("type")]
        if el.get("format") == "binary":
            raw = base64.b64decode((el.text or "").strip())
            data = np.frombuffer(raw[HEADER_DTYPE.itemsize:], dtype=dtype)
        else:
            data = np.array((el.text or "").split(), dtype=dtype)
        comps = int(el.get("NumberOfComponents", "1"))
        return data.reshape(n, comps) if comps > 1 else data

    positions = values(piece.find("Points/DataArray")).reshape(n, 3)
    point_data = {el.get("Name"): values(el) for el in piece.findall("PointData/DataArray")}
    return positions, point_data
