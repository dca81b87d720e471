"""Views of ismpc_edu results: matplotlib plots, widgets, MeshCat scene and animation.

Importing this package is cheap and safe: submodules (and their heavier dependencies:
dartpy, meshcat, anywidget) load on first attribute access, e.g.
``ismpc_edu.viz.MeshcatScene`` or ``from ismpc_edu.viz import meshcat_scene``.
"""

from __future__ import annotations

import importlib
from typing import Any

from ismpc_edu.core.exceptions import require_installed

require_installed(("anywidget", "umsgpack", "meshcat"), "lab", "the views (ismpc_edu.viz)")

_LAZY = {
    "MeshcatScene": "meshcat_scene",
    "SceneState": "meshcat_scene",
    "MeshcatWidget": "meshcat_widget",
    "LiveFigure": "live_figure",
    "Rect": "meshcat_overlays",
    "TerrainBox": "meshcat_overlays",
    "RecordedRun": "recording",
    "RunRecorder": "recording",
    "record_skeleton_frame": "recording",
    "recorded_scene": "recording",
    "animation_html": "recording",
}

__all__ = sorted(_LAZY)


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        return getattr(importlib.import_module(f"{__name__}.{_LAZY[name]}"), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
