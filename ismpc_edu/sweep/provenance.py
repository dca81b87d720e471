"""What wrote a sweep table: the specs' fingerprints and the package version, kept in the
Parquet file's metadata, and the checks that keep one table from mixing sweeps.

A table's metadata (key :data:`KEY` of the Parquet schema) holds :class:`TableInfo`: the
format, the package version that last wrote it, and per spec fingerprint
(:func:`fingerprint`: a hash of every field's values, without the name, metrics and
batching) the spec's name and values. Every row also has the ``version`` column (the
package version that ran it).

:func:`check_resume` decides whether a sweep may add its runs to an existing table:

* rows that are not runs of this spec (another spec wrote them): refused, unless
  ``force`` (add to it anyway; the table then holds several specs) -- or ``new`` (the
  CLI's ``--new``: start the table anew);
* rows of another package version: refused unless ``force`` (the code that made them
  differs; their results may too).

:func:`check_single` is the check of a map: one spec and one version, unless ``force``.
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Collection, Iterable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

from ismpc_edu.core.exceptions import ParameterError

if TYPE_CHECKING:
    from ismpc_edu.sweep.spec import SweepSpec

#: Key of the table's metadata in the Parquet schema.
KEY = b"ismpc_edu.sweep"
FORMAT = 1


def fingerprint(spec: SweepSpec) -> str:
    """Hash (16 hex digits) of what the spec runs: every field with its values."""
    doc = {k: list(v) for k, v in spec.axis_values.items()}
    text = json.dumps(doc, sort_keys=True, separators=(",", ":"), default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def describe_spec(spec: SweepSpec) -> dict[str, Any]:
    """What the metadata keeps of a spec: its name and the fields with several values."""
    return {"name": spec.name, "axes": {k: v for k, v in spec.axis_values.items()
                                        if len(v) > 1},
            "fixed": {k: v[0] for k, v in spec.axis_values.items() if len(v) == 1}}


@dataclass
class TableInfo:
    """The metadata of a sweep table."""

    specs: dict[str, dict[str, Any]] = field(default_factory=dict)
    #: the ismpc_edu version that last wrote the table (each row has its own ``version``)
    package_version: str = ""
    format: int = FORMAT

    def to_bytes(self) -> bytes:
        return json.dumps({"format": self.format, "package_version": self.package_version,
                           "specs": self.specs}, default=str).encode()

    @classmethod
    def from_bytes(cls, data: bytes | None) -> TableInfo | None:
        if not data:
            return None
        try:
            doc = json.loads(data)
            return cls(specs=dict(doc.get("specs", {})),
                       package_version=str(doc.get("package_version", "")),
                       format=int(doc.get("format", 0)))
        except (ValueError, TypeError, AttributeError):
            return None

    def label(self, fp: str) -> str:
        name = self.specs.get(fp, {}).get("name")
        return f"{fp} ({name!r})" if name else fp


def _versions(rows_versions: Iterable[Any]) -> set[str]:
    return {str(v) for v in rows_versions if v is not None and v == v}


def check_resume(path: str, info: TableInfo | None, table_hashes: Collection[str],
                 row_versions: Iterable[Any], spec: SweepSpec, spec_hashes: Collection[str],
                 version: str, force: bool = False) -> None:
    """Refuse to add ``spec``'s runs to the table at ``path`` when it holds other runs or
    rows of another package version (unless ``force``).

    Raises
    ------
    ParameterError
        Naming the table, what differs and the options (``--force``, ``--new``).
    """
    if force or not table_hashes:
        return
    others = [h for h in table_hashes if h not in spec_hashes]
    if others:
        fp = fingerprint(spec)
        written = [info.label(f) for f in info.specs if f != fp] if info else []
        by = f" (written by spec {', '.join(written)})" if written else ""
        raise ParameterError(
            f"sweep table {path!r} holds {len(others)} runs that are not runs of this "
            f"spec{by}: a map of it would mix both sweeps; pass --force to add this spec's "
            f"runs to it anyway, --new to start the table anew, or choose another --out")
    old = _versions(row_versions) - {version}
    if old:
        raise ParameterError(
            f"sweep table {path!r} has rows made by ismpc_edu {', '.join(sorted(old))}, "
            f"this is {version}: their results may differ; pass --force to add to it "
            f"anyway, --new to start it anew, or choose another --out")


def check_single(path: str, info: TableInfo | None, row_versions: Iterable[Any],
                 force: bool = False) -> None:
    """Refuse a map of a table that mixes specs or package versions (unless ``force``)."""
    if force:
        return
    if info is not None and len(info.specs) > 1:
        raise ParameterError(
            f"sweep table {path!r} holds the runs of {len(info.specs)} specs "
            f"({', '.join(info.label(f) for f in info.specs)}): a map would average them "
            f"together; pass --force to map them anyway")
    versions = _versions(row_versions)
    if len(versions) > 1:
        raise ParameterError(
            f"sweep table {path!r} has rows of ismpc_edu {', '.join(sorted(versions))}: a "
            f"map would average them together; pass --force to map them anyway")
