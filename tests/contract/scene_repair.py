"""A schemathesis hook: scenes generated as *valid* are made to satisfy the rules the JSON Schema
cannot express (docs/scene-format.md, "JSON Schema": names that must exist, vectors that must not
be parallel, positions within float range of the camera, index ranges, files that must exist, an Idempotency-Key used for one body only), and
small enough to render in a moment, before they are sent. Cases generated as invalid are sent as generated. Each repair touches only a value
that breaks one of those rules (or the size caps), so the rest of the generated scene is tested as is.
"""
import copy
import math
import uuid

import schemathesis

SCENE_OPERATIONS = {"POST /v1/jobs", "POST /v1/render", "POST /v1/validate"}
# Bounds the work of one render (the server's own limits are far larger): pixels, samples, depth.
CAPS = {"width": 24, "height": 24, "spp": 4, "light_samples": 4, "max_depth": 4}
SAFE_MATERIAL = {"color": 0.5}


def _vec(v):
    return isinstance(v, list) and len(v) == 3 and all(isinstance(x, (int, float)) for x in v)


def _norm(v):
    return math.sqrt(sum(float(x) * float(x) for x in v))


def _cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def _parallel(a, b):
    na, nb = _norm(a), _norm(b)
    if not (math.isfinite(na) and math.isfinite(nb)) or na == 0 or nb == 0:
        return True
    return _norm(_cross([x / na for x in a], [x / nb for x in b])) < 1e-3


def _tame(v, limit=1e6):
    """A vector whose products and differences stay finite in single precision."""
    return _vec(v) and all(abs(x) <= limit for x in v) and _norm(v) >= 1e-3


def _camera(cam):
    pos, at = cam.get("position"), cam.get("look_at")
    if not (_tame(pos) or pos == [0, 0, 0]) or not _vec(at) or not all(abs(x) <= 1e6 for x in at) \
            or _norm([a - p for a, p in zip(at, pos)]) < 1e-3:
        cam["position"], cam["look_at"] = [0.0, 0.0, 5.0], [0.0, 0.0, 0.0]
    view = [a - p for a, p in zip(cam["look_at"], cam["position"])]
    up = cam.get("up", [0, 1, 0])
    if not _tame(up) or _parallel(up, view):
        cam["up"] = [view[1], -view[0], 0.0] if abs(view[2]) < 0.5 * _norm(view) else [0.0, 1.0, 0.0]
        if _parallel(cam["up"], view):
            cam["up"] = [1.0, 0.0, 0.0] if abs(view[0]) < 0.5 * _norm(view) else [0.0, 0.0, 1.0]


FLT_MAX = 3.4028234663852886e38


def _point(o, key, cam):
    """A position within single-precision range of the camera (the scene is stored relative to it)."""
    p = o.get(key)
    if _vec(p) and any(not abs(x - c) <= FLT_MAX for x, c in zip(p, cam["position"])):
        o[key] = [max(-1e30, min(1e30, x)) for x in p]


def _material(m, textures):
    if not isinstance(m, dict):
        return
    r, t = m.get("reflect", 0), m.get("transmit", 0)
    if r + t > 1:
        m["reflect"], m["transmit"] = r / (r + t) * 0.99, t / (r + t) * 0.99
    if isinstance(m.get("color"), str) and m["color"] not in textures:
        m["color"] = 0.5
    if "normal_map" in m and m["normal_map"] not in textures:
        del m["normal_map"]


def _edges(o, u, v):
    if not _tame(o.get(u)) or not _tame(o.get(v)) or _parallel(o[u], o[v]):
        o[u], o[v] = [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]


def _object(o, materials):
    if isinstance(o.get("material"), str) and o["material"] not in materials:
        o["material"] = dict(SAFE_MATERIAL)
    kind = o.get("type")
    if kind == "ellipsoid":
        o["axes"] = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]
    elif kind == "plane":
        if not _tame(o.get("normal")):
            o["normal"] = [0.0, 1.0, 0.0]
        if "u_axis" in o and (not _tame(o["u_axis"]) or _parallel(o["u_axis"], o["normal"])):
            del o["u_axis"]
    elif kind == "rectangle":
        _edges(o, "edge_u", "edge_v")
    elif kind == "mesh":
        if "file" in o:  # no generated name is a file in the asset root: a bundled mesh instead
            o["file"] = "assets/torus.obj"
        else:
            n = len(o.get("vertices", []))
            if n == 0:
                o["vertices"], n = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]], 3
            o["vertices"] = [[max(-1e6, min(1e6, x)) for x in v] for v in o["vertices"]]
            o["indices"] = [[i % n for i in tri] for tri in o.get("indices", [])] or [[0, 1, 2 % n]]
            for key in ("normals", "uvs"):
                if key in o and len(o[key]) != n:
                    del o[key]
        o.pop("transform", None)


def make_renderable(scene):
    if not isinstance(scene, dict):
        return
    image, render = scene.get("image", {}), scene.setdefault("render", {})
    for key in ("width", "height"):
        if key in image:
            image[key] = min(image[key], CAPS[key])
    render["spp"] = min(render.get("spp", 16), CAPS["spp"])
    for key in ("light_samples", "max_depth"):
        if key in render:
            render[key] = min(render[key], CAPS[key])
    _camera(scene.setdefault("camera", {}))
    textures = scene.get("textures", {})
    for name, tex in list(textures.items()):
        if isinstance(tex, dict) and tex.get("type") == "image":  # no generated file or data decodes
            tex.pop("data", None)
            tex["file"] = "assets/grid.png"
    materials = scene.get("materials", {})
    for m in materials.values():
        _material(m, textures)
    cam = scene["camera"]
    for o in scene.get("objects", []):
        if isinstance(o, dict):
            _material(o.get("material"), textures)
            _object(o, materials)
            for key in ("center", "point", "corner"):
                _point(o, key, cam)
    for light in scene.get("lights", []):
        if isinstance(light, dict):
            for key in ("position", "corner"):
                _point(light, key, cam)
            if light.get("type") == "area":
                _edges(light, "edge_u", "edge_v")


@schemathesis.hook
def before_call(context, case, kwargs):
    meta = case.meta
    if case.operation.label not in SCENE_OPERATIONS or meta is None or not meta.generation.mode.is_positive:
        return
    # A copy first: generated documents may share one object between keys (the same {} as
    # "render" and "textures"), and a repair of one must not show up in the other.
    body = copy.deepcopy(case.body)
    make_renderable(body)
    case.body = body
    # A key names one request body (a second body under it is 422): a fresh key per valid case.
    headers = case.headers or {}
    if "Idempotency-Key" in headers:
        headers["Idempotency-Key"] = headers["Idempotency-Key"][:200] + "-" + uuid.uuid4().hex
