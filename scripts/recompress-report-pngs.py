#!/usr/bin/env python3
"""Recompresses the PNG figures of reports written before verify wrote them
at the best deflate level (verify/src/plot.rs, `write_png`).

Each file's image data (the filtered scanlines in its IDAT chunks) is
deflated again at zlib level 9 and written as one IDAT chunk; every other
chunk is kept as it was. The scanlines, hence the pixels, are unchanged: the
script checks that the new data inflate to the same bytes as the old before
it writes, and it leaves a file alone unless that makes it smaller, so a
second run changes nothing.

Usage: scripts/recompress-report-pngs.py [--dry-run] FOLDER...
"""

import os
import struct
import sys
import zlib

SIGNATURE = b"\x89PNG\r\n\x1a\n"


def chunks(data):
    pos = len(SIGNATURE)
    while pos < len(data):
        (n,) = struct.unpack(">I", data[pos : pos + 4])
        yield data[pos + 4 : pos + 8], data[pos + 8 : pos + 8 + n]
        pos += 12 + n


def chunk(kind, body):
    crc = zlib.crc32(kind + body) & 0xFFFFFFFF
    return struct.pack(">I", len(body)) + kind + body + struct.pack(">I", crc)


def recompress(data):
    """The smaller file, or None when recompressing gains nothing."""
    if not data.startswith(SIGNATURE):
        return None
    parts = list(chunks(data))
    idat = b"".join(body for kind, body in parts if kind == b"IDAT")
    scanlines = zlib.decompress(idat)
    packed = zlib.compress(scanlines, 9)
    if zlib.decompress(packed) != scanlines:
        raise SystemExit("zlib round trip failed")
    out = [SIGNATURE]
    written = False
    for kind, body in parts:
        if kind != b"IDAT":
            out.append(chunk(kind, body))
        elif not written:
            out.append(chunk(b"IDAT", packed))
            written = True
    new = b"".join(out)
    return new if len(new) < len(data) else None


def main(args):
    dry = "--dry-run" in args
    folders = [a for a in args if a != "--dry-run"]
    if not folders:
        raise SystemExit(__doc__)
    before = after = 0
    for top in folders:
        for dirpath, dirnames, filenames in os.walk(top):
            dirnames[:] = sorted(d for d in dirnames if d not in ("checkpoints", "vtu"))
            for name in sorted(filenames):
                if not name.endswith(".png"):
                    continue
                path = os.path.join(dirpath, name)
                data = open(path, "rb").read()
                new = recompress(data)
                before += len(data)
                after += len(new) if new else len(data)
                if new and not dry:
                    with open(path, "wb") as fh:
                        fh.write(new)
    print(f"{before} -> {after} bytes")


if __name__ == "__main__":
    main(sys.argv[1:])
