"""DART shapes as MeshCat objects (three.js JSON, as meshcat-python lowers them).

MeshCat's viewer builds its scene with three.js' ``ObjectLoader``: a ``set_object``
command carries one object with its geometries and materials in the three.js JSON
format (version 4.5). This module maps each DART shape type to such an object:

============== ====================================================================
DART shape     MeshCat / three.js object
============== ====================================================================
BoxShape       ``BoxGeometry`` (width, height, depth = size x, y, z)
SphereShape    ``SphereGeometry`` (radius)
CylinderShape  ``CylinderGeometry`` rotated by :data:`Y_TO_Z` (three.js cylinders
               run along y, DART's along z)
ConeShape      ``CylinderGeometry`` with ``radiusTop = 0``, rotated by :data:`Y_TO_Z`
CapsuleShape   ``BufferGeometry``: a triangulated capsule along z built here
               (the bundled three.js has no ``CapsuleGeometry``)
EllipsoidShape unit ``SphereGeometry`` scaled by the radii (meshcat's own approach)
MeshShape      ``_meshfile_geometry`` (obj, stl or dae file), scaled
============== ====================================================================

The *intrinsic* matrix of an object (its ``object.matrix``, column-major) is applied by
the viewer below the node transform, so a node's ``set_transform`` can always be DART's
``ShapeNode.getWorldTransform()`` unchanged.
"""

from __future__ import annotations

import importlib.util
import os
import uuid
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import umsgpack

Json = dict[str, Any]

#: MeshCat's built viewer bundle, shipped inside meshcat-python (found without importing
#: meshcat, whose package import pulls in zmq, tornado and IPython).
VIEWER_JS = (
    Path(importlib.util.find_spec("meshcat").origin).parent / "viewer" / "dist" / "main.min.js"
)


def pack(cmd: Json) -> bytes:
    """Pack one command exactly as meshcat-python does (msgpack, floats as float64)."""
    return umsgpack.packb(cmd)


#: Rotation by +90 deg about x: maps three.js' cylinder axis (y) onto DART's (z).
Y_TO_Z = np.array(
    [[1.0, 0.0, 0.0, 0.0], [0.0, 0.0, -1.0, 0.0], [0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 0.0, 1.0]]
)

_UUID_NS = uuid.UUID("5b0c3f51-8f0e-4a5e-9a3e-1d2b3c4d5e6f")


def make_uuid(key: str | None = None) -> str:
    """Return a uuid string, deterministic when ``key`` is given (pages stay diffable)."""
    return str(uuid.uuid5(_UUID_NS, key) if key is not None else uuid.uuid4())


def column_major(matrix: np.ndarray) -> list[float]:
    """Flatten a 4x4 matrix in three.js' column-major order as plain Python floats."""
    return np.asarray(matrix, dtype=float).T.reshape(-1).tolist()


def rgb_to_int(rgb: Sequence[float]) -> int:
    """Pack an RGB triple in [0, 1] into three.js' ``0xRRGGBB`` integer colour."""
    r, g, b = (int(round(255 * min(max(float(c), 0.0), 1.0))) for c in rgb[:3])
    return (r << 16) | (g << 8) | b


def material(
    rgba: Sequence[float], kind: str = "MeshPhongMaterial", key: str | None = None, **extra: Any
) -> Json:
    """A three.js material from an RGBA colour (alpha < 1 makes it transparent)."""
    alpha = float(rgba[3]) if len(rgba) > 3 else 1.0
    data: Json = {
        "uuid": make_uuid(None if key is None else key + "#material"),
        "type": kind,
        "color": rgb_to_int(rgba),
        "transparent": alpha < 1.0,
        "opacity": alpha,
    }
    if kind.startswith("Mesh"):
        data["side"] = 2  # double-sided, so thin plates and open meshes show from below
    data.update(extra)
    return data


def scene_object(
    geometry: Json,
    mat: Json,
    matrix: np.ndarray | None = None,
    kind: str = "Mesh",
    key: str | None = None,
) -> Json:
    """Wrap a geometry and a material into a three.js JSON object for ``set_object``."""
    matrix = np.eye(4) if matrix is None else matrix
    return {
        "metadata": {"version": 4.5, "type": "Object"},
        "geometries": [geometry],
        "materials": [mat],
        "object": {
            "uuid": make_uuid(None if key is None else key + "#object"),
            "type": kind,
            "geometry": geometry["uuid"],
            "material": mat["uuid"],
            "matrix": column_major(matrix),
        },
    }


def box_geometry(size: Sequence[float], key: str | None = None) -> Json:
    """three.js ``BoxGeometry`` with edge lengths ``size`` along x, y, z."""
    return {
        "uuid": make_uuid(key),
        "type": "BoxGeometry",
        "width": float(size[0]),
        "height": float(size[1]),
        "depth": float(size[2]),
    }


def sphere_geometry(radius: float, segments: int = 20, key: str | None = None) -> Json:
    """three.js ``SphereGeometry``."""
    return {
        "uuid": make_uuid(key),
        "type": "SphereGeometry",
        "radius": float(radius),
        "widthSegments": int(segments),
        "heightSegments": int(segments),
    }


def cylinder_geometry(
    radius_top: float,
    radius_bottom: float,
    height: float,
    segments: int = 32,
    key: str | None = None,
) -> Json:
    """three.js ``CylinderGeometry`` (axis along y, centred on the origin)."""
    return {
        "uuid": make_uuid(key),
        "type": "CylinderGeometry",
        "radiusTop": float(radius_top),
        "radiusBottom": float(radius_bottom),
        "height": float(height),
        "radialSegments": int(segments),
    }


def _typed_array(array: np.ndarray, item_size: int) -> Json:
    """A three.js buffer attribute carried as a msgpack ext typed array (as meshcat does)."""
    if array.dtype == np.uint32:
        name, code = "Uint32Array", 0x16
    else:
        array = np.ascontiguousarray(array, dtype=np.float32)
        name, code = "Float32Array", 0x17
    return {
        "itemSize": item_size,
        "type": name,
        "array": umsgpack.Ext(code, np.ascontiguousarray(array).tobytes()),
        "normalized": False,
    }


def buffer_geometry(
    vertices: np.ndarray, faces: np.ndarray | None = None, key: str | None = None
) -> Json:
    """three.js ``BufferGeometry`` from an (n, 3) vertex array and optional (m, 3) faces.

    Without faces it describes points or a polyline (for ``Points`` / ``Line`` objects);
    the viewer computes vertex normals when none are given.
    """
    data: Json = {"attributes": {"position": _typed_array(np.asarray(vertices).reshape(-1), 3)}}
    if faces is not None:
        data["index"] = _typed_array(np.asarray(faces, dtype=np.uint32).reshape(-1), 1)
    return {"uuid": make_uuid(key), "type": "BufferGeometry", "data": data}


def capsule_mesh(
    radius: float, height: float, segments: int = 24, rings: int = 6
) -> tuple[np.ndarray, np.ndarray]:
    """Triangulate a capsule along z: a cylinder of length ``height`` with two hemispheres.

    Follows DART's ``CapsuleShape`` convention (``height`` is the cylindrical part, so the
    total length is ``height + 2 radius``). Returns ``(vertices (n, 3), faces (m, 3))``
    with outward-facing triangles; the seam is closed by index wrap-around so the viewer's
    computed normals are smooth.
    """
    top = np.linspace(np.pi / 2, 0.0, rings + 1)
    bottom = np.linspace(0.0, -np.pi / 2, rings + 1)
    rho = np.concatenate([radius * np.cos(top), radius * np.cos(bottom)])
    z = np.concatenate([height / 2 + radius * np.sin(top), -height / 2 + radius * np.sin(bottom)])
    theta = np.linspace(0.0, 2 * np.pi, segments, endpoint=False)
    ring_x = rho[:, None] * np.cos(theta)[None, :]
    ring_y = rho[:, None] * np.sin(theta)[None, :]
    ring_z = np.repeat(z[:, None], segments, axis=1)
    vertices = np.stack([ring_x, ring_y, ring_z], axis=-1).reshape(-1, 3)
    faces = []
    n_profile = len(rho)
    for i in range(n_profile - 1):
        for j in range(segments):
            a = i * segments + j
            b = i * segments + (j + 1) % segments
            c = (i + 1) * segments + j
            d = (i + 1) * segments + (j + 1) % segments
            faces.append((a, c, b))
            faces.append((b, c, d))
    return vertices, np.asarray(faces, dtype=np.uint32)


_MESH_FORMATS = {".obj": "obj", ".dae": "dae", ".stl": "stl"}


def mesh_file_geometry(path: str, key: str | None = None) -> Json | None:
    """MeshCat ``_meshfile_geometry`` from an obj/dae/stl file, or ``None`` if unreadable."""
    fmt = _MESH_FORMATS.get(os.path.splitext(path)[1].lower())
    if fmt is None or not os.path.isfile(path):
        return None
    if fmt == "stl":
        with open(path, "rb") as f:
            data: Any = umsgpack.Ext(0x12, f.read())
    else:
        with open(path, encoding="utf-8", errors="replace") as f:
            data = f.read()
    return {"uuid": make_uuid(key), "type": "_meshfile_geometry", "format": fmt, "data": data}


def shape_geometry(shape: Any, key: str | None = None) -> tuple[Json, np.ndarray] | None:
    """Map a dartpy shape to ``(three.js geometry, intrinsic 4x4 matrix)``.

    Parameters
    ----------
    shape : dartpy.dynamics.Shape
        A Box, Sphere, Cylinder, Cone, Capsule, Ellipsoid or Mesh shape.
    key : str, optional
        Seed for deterministic uuids.

    Returns
    -------
    tuple or None
        ``None`` for shapes that have no visual counterpart here (planes, point clouds,
        unreadable meshes).
    """
    from dartpy import dynamics as dyn

    eye = np.eye(4)
    if isinstance(shape, dyn.BoxShape):
        return box_geometry(np.asarray(shape.getSize()), key), eye
    if isinstance(shape, dyn.SphereShape):
        return sphere_geometry(shape.getRadius(), key=key), eye
    if isinstance(shape, dyn.CylinderShape):
        r = shape.getRadius()
        return cylinder_geometry(r, r, shape.getHeight(), key=key), Y_TO_Z.copy()
    if isinstance(shape, dyn.ConeShape):
        return cylinder_geometry(0.0, shape.getRadius(), shape.getHeight(), key=key), Y_TO_Z.copy()
    if isinstance(shape, dyn.CapsuleShape):
        v, f = capsule_mesh(shape.getRadius(), shape.getHeight())
        return buffer_geometry(v, f, key), eye
    if isinstance(shape, dyn.EllipsoidShape):
        radii = np.asarray(shape.getRadii(), dtype=float)
        return sphere_geometry(1.0, key=key), np.diag(np.append(radii, 1.0))
    if isinstance(shape, dyn.MeshShape):
        geometry = mesh_file_geometry(shape.getMeshPath(), key)
        if geometry is None:
            return None
        scale = np.asarray(shape.getScale(), dtype=float)
        return geometry, np.diag(np.append(scale, 1.0))
    return None


def shape_node_object(shape_node: Any, key: str | None = None, rgba: Sequence[float] | None = None):
    """The MeshCat object for a dartpy ``ShapeNode`` with a ``VisualAspect``.

    The colour comes from the visual aspect unless ``rgba`` overrides it. Returns ``None``
    when the shape cannot be shown (see :func:`shape_geometry`).
    """
    mapped = shape_geometry(shape_node.getShape(), key)
    if mapped is None:
        return None
    geometry, intrinsic = mapped
    if rgba is None:
        rgba = np.asarray(shape_node.getVisualAspect().getRGBA(), dtype=float)
    return scene_object(geometry, material(rgba, key=key), intrinsic, key=key)
