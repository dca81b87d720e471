"""Full-body NAO simulation in DART: model, world and terrain, measurements, kinematic control.

The public entry points are re-exported here; see the submodules for the details.
"""

from __future__ import annotations

from ismpc_edu.dart.model import NAO_URDF, load_nao

__all__ = ["NAO_URDF", "load_nao"]
