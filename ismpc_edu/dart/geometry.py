"""Small rotation and pose helpers (numpy only) shared by the DART modules."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

__all__ = ["Pose", "rot_x", "rot_y", "rot_z", "rpy_matrix", "log_rot", "exp_rot",
           "rotation_error"]


def rot_x(a: float) -> np.ndarray:
    """Rotation matrix about x by ``a`` rad."""
    c, s = np.cos(a), np.sin(a)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def rot_y(a: float) -> np.ndarray:
    """Rotation matrix about y by ``a`` rad."""
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def rot_z(a: float) -> np.ndarray:
    """Rotation matrix about z by ``a`` rad."""
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def rpy_matrix(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """``Rz(yaw) Ry(pitch) Rx(roll)`` (the URDF convention)."""
    return rot_z(yaw) @ rot_y(pitch) @ rot_x(roll)


def log_rot(r: np.ndarray) -> np.ndarray:
    """Rotation vector ``w`` with ``exp([w]) = r`` (angle below pi)."""
    c = np.clip((np.trace(r) - 1.0) / 2.0, -1.0, 1.0)
    ang = float(np.arccos(c))
    v = np.array([r[2, 1] - r[1, 2], r[0, 2] - r[2, 0], r[1, 0] - r[0, 1]])
    if ang < 1e-9:
        return 0.5 * v
    return ang / (2.0 * np.sin(ang)) * v


def exp_rot(w: np.ndarray) -> np.ndarray:
    """Rodrigues' formula: rotation matrix of the rotation vector ``w``."""
    ang = float(np.linalg.norm(w))
    k = np.array([[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]])
    if ang < 1e-12:
        return np.eye(3) + k
    k /= ang
    return np.eye(3) + np.sin(ang) * k + (1.0 - np.cos(ang)) * (k @ k)


def rotation_error(r_des: np.ndarray, r: np.ndarray) -> np.ndarray:
    """World-frame rotation vector ``e`` such that ``exp([e]) r = r_des``."""
    return log_rot(r_des @ r.T)


@dataclass
class Pose:
    """A rigid pose in the world frame: ``position`` (3,) and ``rotation`` (3, 3)."""

    position: np.ndarray
    rotation: np.ndarray = field(default_factory=lambda: np.eye(3))

    @classmethod
    def from_xyz_rpy(cls, xyz, rpy=(0.0, 0.0, 0.0)) -> Pose:
        """Pose from a position and roll-pitch-yaw angles."""
        return cls(np.asarray(xyz, dtype=float), rpy_matrix(*rpy))

    @classmethod
    def from_transform(cls, tf) -> Pose:
        """Pose of a ``dartpy.math.Isometry3``."""
        return cls(np.array(tf.translation()), np.array(tf.rotation()))
