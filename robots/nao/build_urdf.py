"""Write ``robots/nao/nao.urdf`` from the figures in ``ismpc_edu/dart/nao_description.py``.

Run from the repository root::

    .venv/bin/python robots/nao/build_urdf.py
"""

from __future__ import annotations

from pathlib import Path

from ismpc_edu.dart.nao_description import nao_urdf

if __name__ == "__main__":
    out = Path(__file__).with_name("nao.urdf")
    out.write_text(nao_urdf())
    print(f"wrote {out}")
