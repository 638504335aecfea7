#!/usr/bin/env python3
"""Closest approach of fluid particles to the plate in a run's ParaView snapshots.

usage: python3 docs/scripts/plate_gap.py RUN DX FIRST LAST

For the snapshots RUN/vtk/{fluid,walls}_FIRST..LAST-1.vtp prints, per snapshot, how many fluid
particles lie within DX of the plate's bounding box, the three smallest distances from a fluid
particle to a plate particle (body 2 of walls_*.vtp) in units of DX, and how many are closer
than 0.6 DX. With the plate's outer dummy layer Δx/2 inside its surface, a fluid particle that
stays outside the plate is at least about 0.8 Δx from every plate particle; one that leaked
into or through the plate comes closer. Standard library only (reads the raw appended VTK XML
the project writes).
"""
import math
import re
import struct
import sys

FORMATS = {"Float64": "d", "Float32": "f", "Int32": "i", "Int64": "q", "UInt8": "B"}


def read_vtp(path):
    """Arrays of a raw-appended .vtp file by name ("Points" for the coordinates)."""
    data = open(path, "rb").read()
    start = data.index(b'<AppendedData encoding="raw">')
    base = data.index(b"_", start) + 1
    head = data[:start].decode()
    out = {}
    for m in re.finditer(r"<DataArray ([^>]*)/>", head):
        attr = dict(re.findall(r'(\w+)="([^"]*)"', m.group(1)))
        off = base + int(attr["offset"])
        (length,) = struct.unpack("<Q", data[off : off + 8])
        fmt = FORMATS[attr["type"]]
        n = length // struct.calcsize(fmt)
        values = struct.unpack(f"<{n}{fmt}", data[off + 8 : off + 8 + length])
        comps = int(attr.get("NumberOfComponents", "1"))
        name = attr.get("Name", "Points")
        out[name] = (
            [values[k * comps : (k + 1) * comps] for k in range(n // comps)]
            if comps > 1
            else list(values)
        )
    return out


def main():
    run, dx, first, last = sys.argv[1], float(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4])
    for k in range(first, last):
        walls = read_vtp(f"{run}/vtk/walls_{k:06d}.vtp")
        fluid = read_vtp(f"{run}/vtk/fluid_{k:06d}.vtp")
        plate = [p[:2] for p, b in zip(walls["Points"], walls["body"]) if b == 2]
        xs = [p[0] for p in plate]
        ys = [p[1] for p in plate]
        x0, x1, y0, y1 = min(xs) - dx, max(xs) + dx, min(ys) - dx, max(ys) + dx
        gaps = []
        for q, kind in zip(fluid["Points"], fluid["kind"]):
            if kind != 0 or not (x0 < q[0] < x1 and y0 < q[1] < y1):
                continue
            gaps.append(min(math.hypot(q[0] - p[0], q[1] - p[1]) for p in plate) / dx)
        gaps.sort()
        close = sum(1 for g in gaps if g < 0.6)
        print(
            f"snapshot {k}: {len(gaps)} fluid particles near the plate, closest "
            + " ".join(f"{g:.3f}" for g in gaps[:3])
            + f" dx, {close} closer than 0.6 dx"
        )


if __name__ == "__main__":
    main()
