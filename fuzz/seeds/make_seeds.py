#!/usr/bin/env python3
"""Writes the fuzzer's seed corpus (gltf_import/): every glTF fixture of the tests also as a GLB
(JSON chunk plus binary chunk), and small GLBs that reach the paths the fixtures do not: an
image in a buffer view, a sparse accessor, lights of every kind, cameras of both projections
and a texture transform. Run from anywhere: python3 make_seeds.py"""
import base64, glob, json, os, struct, zlib

HERE = os.path.dirname(os.path.abspath(__file__))
FIXTURES = os.path.join(HERE, "..", "..", "tests", "fixtures")
OUT = os.path.join(HERE, "gltf_import")

def glb(root, blob):
    """A GLB container: header, JSON chunk (space-padded), BIN chunk (zero-padded)."""
    text = json.dumps(root, separators=(",", ":")).encode()
    text += b" " * (-len(text) % 4)
    blob = bytes(blob) + b"\0" * (-len(blob) % 4)
    chunks = struct.pack("<II", len(text), 0x4E4F534A) + text
    if blob:
        chunks += struct.pack("<II", len(blob), 0x004E4942) + blob
    return struct.pack("<4sII", b"glTF", 2, 12 + len(chunks)) + chunks

def as_glb(root):
    """The document with its first data-URI buffer moved into the binary chunk."""
    blob = b""
    buffers = root.get("buffers", [])
    if buffers and buffers[0].get("uri", "").startswith("data:"):
        blob = base64.b64decode(buffers[0]["uri"].split(",", 1)[1])
        del buffers[0]["uri"]
    return glb(root, blob)

def png(width, height, rgba):
    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))
    rows = b"".join(b"\0" + bytes(rgba[y * width * 4:(y + 1) * width * 4]) for y in range(height))
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 6, 0, 0, 0))
            + chunk(b"IDAT", zlib.compress(rows)) + chunk(b"IEND", b""))

def feature_scene():
    """One quad with an embedded texture, a sparse normal accessor, three lights, two cameras."""
    blob = bytearray()
    views, accessors = [], []
    def view(data, target=None):
        while len(blob) % 4:
            blob.append(0)
        v = {"buffer": 0, "byteOffset": len(blob), "byteLength": len(data)}
        if target:
            v["target"] = target
        blob.extend(data)
        views.append(v)
        return len(views) - 1
    def accessor(fmt, values, kind, component, count, **extra):
        a = {"bufferView": view(struct.pack("<" + fmt * len(values), *values)),
             "componentType": component, "count": count, "type": kind}
        a.update(extra)
        accessors.append(a)
        return len(accessors) - 1
    pos = accessor("f", [-1, -1, 0, 1, -1, 0, 1, 1, 0, -1, 1, 0], "VEC3", 5126, 4,
                   min=[-1, -1, 0], max=[1, 1, 0])
    normal = accessor("f", [0, 0, 1] * 4, "VEC3", 5126, 4)
    accessors[normal]["sparse"] = {
        "count": 1,
        "indices": {"bufferView": view(struct.pack("<H", 2)), "componentType": 5123},
        "values": {"bufferView": view(struct.pack("<3f", 0, 0.6, 0.8))},
    }
    uv = accessor("f", [0, 0, 1, 0, 1, 1, 0, 1], "VEC2", 5126, 4)
    indices = accessor("H", [0, 1, 2, 0, 2, 3], "SCALAR", 5123, 6)
    image = view(png(2, 2, [255, 0, 0, 255, 0, 255, 0, 255, 0, 0, 255, 255, 255, 255, 255, 128]))
    lights = [{"type": "point", "color": [1, 0.5, 0.2], "intensity": 4, "range": 5},
              {"type": "spot", "intensity": 8, "spot": {"innerConeAngle": 0.2, "outerConeAngle": 0.6}},
              {"type": "directional", "intensity": 1}]
    root = {
        "asset": {"version": "2.0"},
        "extensionsUsed": ["KHR_lights_punctual", "KHR_texture_transform"],
        "extensions": {"KHR_lights_punctual": {"lights": lights}},
        "scene": 0,
        "scenes": [{"nodes": [0, 1, 2, 3, 4, 5]}],
        "nodes": [{"mesh": 0, "scale": [2, 2, 1]},
                  {"translation": [0, 0, 1], "extensions": {"KHR_lights_punctual": {"light": 0}}},
                  {"translation": [0, 1, 2], "extensions": {"KHR_lights_punctual": {"light": 1}}},
                  {"rotation": [0.38, 0, 0, 0.92], "extensions": {"KHR_lights_punctual": {"light": 2}}},
                  {"camera": 0, "translation": [0, 0, 4]},
                  {"camera": 1, "translation": [0, 0, 4]}],
        "cameras": [{"type": "perspective", "perspective": {"yfov": 0.8, "znear": 0.1, "zfar": 50}},
                    {"type": "orthographic", "orthographic": {"xmag": 2, "ymag": 2, "znear": 0.1, "zfar": 50}}],
        "meshes": [{"name": "quad", "primitives": [{"attributes": {"POSITION": pos, "NORMAL": normal,
                   "TEXCOORD_0": uv}, "indices": indices, "material": 0}]}],
        "materials": [{"alphaMode": "MASK", "alphaCutoff": 0.3, "pbrMetallicRoughness": {
            "baseColorTexture": {"index": 0, "extensions": {"KHR_texture_transform": {
                "offset": [0.5, 0], "scale": [2, 2], "rotation": 0.3}}}, "roughnessFactor": 0.4}}],
        "samplers": [{"magFilter": 9729, "minFilter": 9987, "wrapS": 33648, "wrapT": 33071}],
        "textures": [{"source": 0, "sampler": 0}],
        "images": [{"bufferView": image, "mimeType": "image/png"}],
        "accessors": accessors,
        "bufferViews": views,
        "buffers": [{"byteLength": len(blob)}],
    }
    return root, blob

os.makedirs(OUT, exist_ok=True)
for path in sorted(glob.glob(os.path.join(FIXTURES, "*.gltf"))):
    try:
        root = json.load(open(path))
    except ValueError:
        continue  # the malformed fixtures are seeds as they are, through tests/fixtures
    name = os.path.splitext(os.path.basename(path))[0]
    with open(os.path.join(OUT, name + ".glb"), "wb") as f:
        f.write(as_glb(root))
root, blob = feature_scene()
with open(os.path.join(OUT, "features.glb"), "wb") as f:
    f.write(glb(root, blob))
print("wrote seeds to", OUT)
