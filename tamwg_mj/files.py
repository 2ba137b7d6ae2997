"""Writing files safely: atomically, never through a symlink, never over a stranger's file.

Commands that write a single file at a path the user gives (``build-assets --out``, the
``drive`` pictures, sweep figures, ``--record``) first ask ``check_target``: an existing file
is overwritten only when it is recognisably one tamwg wrote (an MJCF whose model is named
``tamwg_*``, a PNG carrying our ``Software`` mark, a PDF whose ``Creator`` is ours, a rerun
``.rrd``, a JSON file of our kind)
or when the user passed ``--force``. A symlink is never written through: with ``--force`` the
link itself is replaced.
"""

from __future__ import annotations

import errno
import json
import os
import re
import shutil
import stat
import struct
import tempfile
import zlib
from pathlib import Path
from typing import TYPE_CHECKING, BinaryIO, Callable

if TYPE_CHECKING:
    import numpy as np

from tamwg_mj.errors import UserError

# The temporary files of the atomic writers below: a killed writer's debris, removed on sight.
TEMP_NAME = re.compile(r"^\..+\.tmp$")


def remove_entry(path: Path) -> None:
    """Remove a file or folder a command owns; a symlink is unlinked, never followed."""
    if path.is_symlink() or not path.is_dir():
        path.unlink(missing_ok=True)
    else:
        shutil.rmtree(path)

MARK = "tamwg-mj"
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"
PDF_MAGIC = b"%PDF-"
_PDF_CREATOR = b"/Creator (" + MARK.encode() + b")"
_PDF_TAIL = 1 << 20     # matplotlib writes the document information just before the xref
RRD_MAGIC = b"RRF2"
_PNG_TEXT = b"tEXt" + b"Software\x00" + MARK.encode()


def atomic_write_bytes(path: Path, data: bytes, *, durable: bool = False) -> None:
    """Write ``data`` to ``path`` so that a reader sees the old file or the new, never half.

    The temporary file has a unique name (``.NAME.XXXX.tmp``, so two writers never share
    one) and is removed when the write fails. The rename is atomic, which is what a killed
    process needs; ``durable`` also syncs the data and the folder to disk, against power loss.
    A symlink at ``path`` is replaced, never written through.
    """
    atomic_write_with(path, lambda fh: fh.write(data), durable=durable)


def atomic_write_with(path: Path, write: Callable[[BinaryIO], object], *,
                      durable: bool = False) -> None:
    """``atomic_write_bytes`` of what ``write`` writes to the open temporary file (a large
    file streamed there, not built in memory first and copied)."""
    path = Path(path)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as fh:
            os.fchmod(fh.fileno(), 0o644)
            write(fh)
            if durable:
                fh.flush()
                os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    if durable:
        sync_folder(path.parent)


def sync_folder(folder: Path) -> None:
    """Make a rename or a new file in ``folder`` durable."""
    fd = os.open(folder, os.O_RDONLY | os.O_DIRECTORY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


class NotRegularFile(OSError):
    """A file a run reads is a symlink, FIFO, device or folder: never followed, never
    opened (a FIFO would block the reader for ever)."""


def read_regular(path: Path, max_bytes: int) -> bytes:
    """The bytes of the regular file at ``path``, read without following a symlink or
    blocking on a FIFO; NotRegularFile otherwise, or when it is larger than ``max_bytes``."""
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK | os.O_NOFOLLOW)
    except OSError as exc:
        if exc.errno == errno.ELOOP:
            raise NotRegularFile(errno.ELOOP, "a symbolic link", str(path)) from None
        raise
    try:
        st = os.fstat(fd)
        if not stat.S_ISREG(st.st_mode):
            raise NotRegularFile(errno.EINVAL, "not a regular file", str(path))
        if st.st_size > max_bytes:
            raise NotRegularFile(errno.EFBIG, f"larger than {max_bytes} bytes", str(path))
        chunks, total = [], 0
        while chunk := os.read(fd, 1 << 20):
            chunks.append(chunk)
            total += len(chunk)
            if total > max_bytes:
                raise NotRegularFile(errno.EFBIG, f"larger than {max_bytes} bytes", str(path))
        return b"".join(chunks)
    finally:
        os.close(fd)


def parse_json(data: bytes | str) -> object:
    """JSON from bytes or text; ValueError for anything that is not (also for nesting too
    deep for the parser and integers too long to convert)."""
    try:
        return json.loads(data)
    except RecursionError:
        raise ValueError("nested too deeply") from None


def mark_png(png: bytes) -> bytes:
    """``png`` with a ``Software: tamwg-mj`` text chunk after its header chunk."""
    if not png.startswith(PNG_MAGIC):
        raise ValueError("not a PNG")
    at = 8 + 8 + struct.unpack(">I", png[8:12])[0] + 4     # after IHDR: length, type, data, crc
    body = _PNG_TEXT
    chunk = struct.pack(">I", len(body) - 4) + body + struct.pack(">I", zlib.crc32(body))
    return png[:at] + chunk + png[at:]


def png_bytes(rgb: "np.ndarray") -> bytes:
    """An HxWx3 uint8 RGB image as marked PNG bytes."""
    import cv2

    ok, buf = cv2.imencode(".png", cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR))
    if not ok:
        raise ValueError(f"PNG encoding failed for an image of shape {rgb.shape}")
    return mark_png(buf.tobytes())


def _head(path: Path, n: int = 4096) -> bytes:
    try:
        with open(path, "rb") as fh:
            return fh.read(n)
    except OSError:
        return b""


def _tail(path: Path, n: int) -> bytes:
    try:
        with open(path, "rb") as fh:
            fh.seek(max(0, os.fstat(fh.fileno()).st_size - n))
            return fh.read(n)
    except OSError:
        return b""


def is_ours(path: Path, kind: str) -> bool:
    """Is the file at ``path`` one tamwg wrote, of ``kind`` (png, pdf, mjcf, rrd, json:KIND)?"""
    head = _head(path)
    if kind == "png":
        return head.startswith(PNG_MAGIC) and _PNG_TEXT in head
    if kind == "pdf":
        return head.startswith(PDF_MAGIC) and _PDF_CREATOR in _tail(path, _PDF_TAIL)
    if kind == "mjcf":
        return head.startswith(b'<mujoco model="tamwg_')
    if kind == "rrd":
        return head.startswith(RRD_MAGIC)
    if kind.startswith("json:"):
        try:
            data = json.loads(Path(path).read_bytes())
        except (OSError, ValueError):
            return False
        return isinstance(data, dict) and data.get("kind") == kind[5:]
    raise ValueError(f"unknown file kind {kind!r}")


def check_target(path: Path, kind: str, force: bool, what: str = "output") -> None:
    """May a command write its ``kind`` file at ``path``? Refuse, in one line, to overwrite a
    file tamwg did not write (without ``force``), a folder, or to write through a symlink."""
    path = Path(path)
    if path.is_symlink():
        if not force:
            raise UserError(f"{what} '{path}' is a symbolic link: give another path, or pass "
                            "--force to replace the link (never what it points to)")
        path.unlink()
        return
    if path.is_dir():
        raise UserError(f"{what} '{path}' is a folder: give a file path")
    if path.exists() and not force and path.stat().st_size > 0 and not is_ours(path, kind):
        raise UserError(f"{what} '{path}' exists and was not written by tamwg: pass --force "
                        "to overwrite it, or give another path")
