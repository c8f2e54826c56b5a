#!/usr/bin/env python3
"""Writes the small test assets in fixtures/ (run from the crate root).

camera_path.gltf + camera_path.bin
    A camera node with an unevenly keyed LINEAR translation (12 keys over
    4 s, speed jumps, one hold: two equal consecutive keys) and a rotation
    channel sharing the same time accessor; a mesh node (one triangle);
    extras and an unknown extension on the asset, a node and a channel.
cubic_path.glb
    A CUBICSPLINE translation (6 keys) in a GLB with a BIN chunk.
dolly.gltf
    A straight 10-unit dolly along x keyed unevenly (5 LINEAR keys over
    10 s), one data URI: at constant speed 2 keys play it exactly.
embedded.gltf
    Data URIs only; rotation output as normalized signed shorts; a sparse
    translation output; an interleaved vertex buffer with byteStride 24.
pixel.png
    A 1x1 PNG for image-reference tests.
"""
import base64
import json
import math
import struct
import zlib
from pathlib import Path

OUT = Path(__file__).resolve().parent.parent / "fixtures"


def f32(x):
    return struct.unpack("<f", struct.pack("<f", x))[0]


class Bin:
    def __init__(self):
        self.data = bytearray()
        self.views = []
        self.accessors = []

    def view(self, payload, stride=None, target=None):
        while len(self.data) % 4:
            self.data.append(0)
        v = {"buffer": 0, "byteOffset": len(self.data), "byteLength": len(payload)}
        if stride:
            v["byteStride"] = stride
        if target:
            v["target"] = target
        self.data += payload
        self.views.append(v)
        return len(self.views) - 1

    def floats(self, rows, ty, min_max=False, **kw):
        flat = [c for r in rows for c in r]
        idx = self.view(struct.pack("<%df" % len(flat), *flat), **kw)
        return self.accessor(idx, 5126, len(rows), ty, rows if min_max else None)

    def accessor(self, view, ctype, count, ty, rows=None, **extra):
        a = {"bufferView": view, "componentType": ctype, "count": count, "type": ty}
        if rows is not None:
            n = len(rows[0])
            a["min"] = [min(f32(r[i]) for r in rows) for i in range(n)]
            a["max"] = [max(f32(r[i]) for r in rows) for i in range(n)]
        a.update(extra)
        self.accessors.append(a)
        return len(self.accessors) - 1


def quat_y(angle):
    return [0.0, math.sin(angle / 2), 0.0, math.cos(angle / 2)]


def triangle(b):
    pos = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]
    p = b.floats(pos, "VEC3", min_max=True, target=34962)
    ind = b.view(struct.pack("<3H", 0, 1, 2) + b"\0\0", target=34963)
    b.views[ind]["byteLength"] = 6
    i = b.accessor(ind, 5123, 3, "SCALAR")
    return {"primitives": [{"attributes": {"POSITION": p}, "indices": i}], "name": "Marker"}


def camera_path():
    b = Bin()
    mesh = triangle(b)
    times = [0.0, 0.2, 0.3, 0.9, 1.0, 1.5, 1.8, 2.0, 2.6, 3.1, 3.5, 4.0]
    # Key 4 repeats key 3: a hold. Distances between keys vary widely.
    pts = [[0, 1, 0], [1, 1, 0], [1.5, 1, 0.5], [4, 1.5, 2], [4, 1.5, 2], [5, 2, 2],
           [5.2, 2, 3.5], [6, 2, 4], [6.5, 1.5, 4], [9, 1, 3], [9.5, 1, 1], [10, 1, 0]]
    t = b.floats([[x] for x in times], "SCALAR", min_max=True)
    tr = b.floats(pts, "VEC3")
    rot = b.floats([quat_y(0.3 * i) for i in range(len(times))], "VEC4")
    b.accessors[t]["name"] = "key times"
    doc = {
        "asset": {"version": "2.0", "generator": "gltf-pace fixtures", "extras": {"purpose": "uneven camera path"}},
        "extensionsUsed": ["VENDOR_fixture_note"],
        "scene": 0,
        "scenes": [{"nodes": [0, 1], "name": "Scene"}],
        "nodes": [
            {"name": "Camera", "camera": 0, "translation": [0, 1, 0],
             "extras": {"rig": "dolly"},
             "extensions": {"VENDOR_fixture_note": {"note": "kept verbatim", "weight": 1.50}}},
            {"name": "Marker", "mesh": 0, "translation": [5.0, 0.0, -2.0]},
        ],
        "cameras": [{"type": "perspective", "perspective": {"yfov": 0.8, "znear": 0.1, "zfar": 100.0}}],
        "meshes": [mesh],
        "animations": [{
            "name": "Dolly",
            "channels": [
                {"sampler": 0, "target": {"node": 0, "path": "translation"},
                 "extensions": {"VENDOR_fixture_note": {"channel": "move"}}},
                {"sampler": 1, "target": {"node": 0, "path": "rotation"}, "extras": {"turn": True}},
            ],
            "samplers": [
                {"input": t, "output": tr, "interpolation": "LINEAR"},
                {"input": t, "output": rot},
            ],
        }],
        "accessors": b.accessors,
        "bufferViews": b.views,
        "buffers": [{"uri": "camera_path.bin", "byteLength": len(b.data)}],
    }
    (OUT / "camera_path.bin").write_bytes(bytes(b.data))
    text = json.dumps(doc, indent=2) + "\n"
    # Number texts a float reformatter would change: they must survive.
    text = text.replace('"weight": 1.5', '"weight": 1.50, "precise": 0.1000000000000000055511151231257827, "big": 1E+2')
    (OUT / "camera_path.gltf").write_text(text)


def cubic_path():
    b = Bin()
    times = [0.0, 1.0, 1.5, 3.0, 3.25, 5.0]
    pts = [[0, 0, 0], [2, 0, 1], [3, 1, 1], [3, 1, 1], [5, 0, 0], [8, 0, 2]]
    rows = []
    for i, p in enumerate(pts):
        j0, j1 = max(i - 1, 0), min(i + 1, len(pts) - 1)
        dt = times[j1] - times[j0]
        m = [(pts[j1][k] - pts[j0][k]) / dt for k in range(3)]
        if i == 3:
            m = [0.0, 0.0, 0.0]  # a stop at the repeated point: a hold
        rows += [m, p, m]
    t = b.floats([[x] for x in times], "SCALAR", min_max=True)
    o = b.floats(rows, "VEC3")
    doc = {
        "asset": {"version": "2.0", "generator": "gltf-pace fixtures"},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [{"name": "Mover"}],
        "animations": [{"name": "Glide", "samplers": [{"input": t, "output": o, "interpolation": "CUBICSPLINE"}],
                        "channels": [{"sampler": 0, "target": {"node": 0, "path": "translation"}}]}],
        "accessors": b.accessors,
        "bufferViews": b.views,
        "buffers": [{"byteLength": len(b.data)}],
    }
    js = json.dumps(doc, separators=(",", ":")).encode()
    js += b" " * (-len(js) % 4)
    binc = bytes(b.data) + b"\0" * (-len(b.data) % 4)
    total = 12 + 8 + len(js) + 8 + len(binc)
    glb = struct.pack("<III", 0x46546C67, 2, total)
    glb += struct.pack("<II", len(js), 0x4E4F534A) + js
    glb += struct.pack("<II", len(binc), 0x004E4942) + binc
    (OUT / "cubic_path.glb").write_bytes(glb)


def dolly():
    b = Bin()
    times = [0.0, 0.4, 1.9, 2.2, 10.0]
    pts = [[0, 1, 0], [1, 1, 0], [5, 1, 0], [6, 1, 0], [10, 1, 0]]
    t = b.floats([[x] for x in times], "SCALAR", min_max=True)
    tr = b.floats(pts, "VEC3")
    uri = "data:application/octet-stream;base64," + base64.b64encode(bytes(b.data)).decode()
    doc = {
        "asset": {"version": "2.0", "generator": "gltf-pace fixtures"},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [{"name": "Camera", "camera": 0}],
        "cameras": [{"type": "perspective", "perspective": {"yfov": 0.8, "znear": 0.1}}],
        "animations": [{
            "name": "Dolly",
            "channels": [{"sampler": 0, "target": {"node": 0, "path": "translation"}}],
            "samplers": [{"input": t, "output": tr, "interpolation": "LINEAR"}],
        }],
        "accessors": b.accessors,
        "bufferViews": b.views,
        "buffers": [{"uri": uri, "byteLength": len(b.data)}],
    }
    (OUT / "dolly.gltf").write_text(json.dumps(doc, indent=2) + "\n")


def embedded():
    b = Bin()
    # Interleaved POSITION + NORMAL, byteStride 24.
    verts = [([0, 0, 0], [0, 0, 1]), ([1, 0, 0], [0, 0, 1]), ([0, 1, 0], [0, 0, 1])]
    inter = b"".join(struct.pack("<6f", *p, *n) for p, n in verts)
    v = b.view(inter, stride=24, target=34962)
    pos = b.accessor(v, 5126, 3, "VEC3", [p for p, _ in verts])
    nrm = b.accessor(v, 5126, 3, "VEC3", byteOffset=12)
    times = [0.0, 0.5, 1.0, 2.0, 2.5]
    t = b.floats([[x] for x in times], "SCALAR", min_max=True)
    # Normalized signed-short rotation output (glTF 2.0 §3.11).
    q = [quat_y(0.4 * i) for i in range(len(times))]
    qs = [max(-32767, min(32767, round(c * 32767))) for r in q for c in r]
    rv = b.view(struct.pack("<%dh" % len(qs), *qs))
    rot = b.accessor(rv, 5122, len(times), "VEC4", normalized=True)
    # Sparse translation: a base line, keys 2 and 3 replaced.
    base = [[float(i), 0.0, 0.0] for i in range(len(times))]
    bv = b.view(struct.pack("<15f", *[c for r in base for c in r]))
    iv = b.view(struct.pack("<2H", 2, 3))
    vv = b.view(struct.pack("<6f", 2.0, 1.0, 0.0, 3.0, 1.0, 0.0))
    tr = b.accessor(bv, 5126, len(times), "VEC3",
                    sparse={"count": 2, "indices": {"bufferView": iv, "componentType": 5123},
                            "values": {"bufferView": vv}})
    data = "data:application/octet-stream;base64," + base64.b64encode(bytes(b.data)).decode()
    doc = {
        "asset": {"version": "2.0", "generator": "gltf-pace fixtures", "copyright": "CC0"},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [{"name": "Spinner", "mesh": 0}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": pos, "NORMAL": nrm}}]}],
        "animations": [{"samplers": [{"input": t, "output": rot}, {"input": t, "output": tr, "interpolation": "STEP"}],
                        "channels": [{"sampler": 0, "target": {"node": 0, "path": "rotation"}},
                                     {"sampler": 1, "target": {"node": 0, "path": "translation"}}]}],
        "accessors": b.accessors,
        "bufferViews": b.views,
        "buffers": [{"uri": data, "byteLength": len(b.data), "name": "everything"}],
    }
    (OUT / "embedded.gltf").write_text(json.dumps(doc, indent=2) + "\n")


def pixel_png():
    """A 1x1 RGBA PNG (PNG spec: signature, IHDR, IDAT, IEND)."""
    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)
    png = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", 1, 1, 8, 6, 0, 0, 0))
    png += chunk(b"IDAT", zlib.compress(b"\x00\xff\x80\x00\xff")) + chunk(b"IEND", b"")
    (OUT / "pixel.png").write_bytes(png)


if __name__ == "__main__":
    OUT.mkdir(exist_ok=True)
    camera_path()
    cubic_path()
    dolly()
    embedded()
    pixel_png()
