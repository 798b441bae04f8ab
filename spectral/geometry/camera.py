"""Camera geometry shared by the tracer and the rasterizer (numpy, no Warp).

The camera looks from ``eye`` to ``look_at``; image x runs right, image y runs down (row 0 at
the top). For a perspective camera a pixel centre (i + 0.5, j + 0.5) maps to the direction
``forward + sx·tan(fov/2)·aspect·right − sy·tan(fov/2)·up`` with sx, sy in [−1, 1], fov
vertical.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from kernels.codes import CAMERA_ORTHOGRAPHIC, CAMERAS


@dataclass(frozen=True)
class CameraFrame:
    kind: int                # kernels.codes.CAMERAS[camera.type]
    eye: np.ndarray
    forward: np.ndarray
    right: np.ndarray
    up: np.ndarray
    tan_half_fov: float      # perspective / thin lens
    half_height_m: float     # orthographic
    aspect: float            # width / height
    aperture_radius_m: float
    focus_distance_m: float
    width: int
    height: int


def camera_frame(camera, width: int, height: int) -> CameraFrame:
    """An orthonormal camera frame from a :class:`spectral.scene.Camera`."""
    eye = np.asarray(camera.eye, float)
    f = np.asarray(camera.look_at, float) - eye
    dist = float(np.linalg.norm(f))
    f /= dist
    r = np.cross(f, np.asarray(camera.up, float))
    r /= np.linalg.norm(r)
    u = np.cross(r, f)
    focus = camera.focus_distance_m if camera.focus_distance_m is not None else dist
    return CameraFrame(CAMERAS[camera.type], eye, f, r, u, float(np.tan(np.radians(camera.fov_deg) / 2)),
                       camera.height_m / 2, width / height, camera.aperture_radius_m
                       if camera.type == "thin_lens" else 0.0, float(focus), width, height)


def view_matrix(frame: CameraFrame) -> np.ndarray:
    """World → camera (OpenGL convention: camera looks down −z, y up)."""
    m = np.eye(4)
    m[0, :3], m[1, :3], m[2, :3] = frame.right, frame.up, -frame.forward
    m[:3, 3] = -m[:3, :3] @ frame.eye
    return m


def projection_matrix(frame: CameraFrame, near: float, far: float) -> np.ndarray:
    """Camera → clip space (OpenGL convention, NDC z in [−1, 1])."""
    p = np.zeros((4, 4))
    if frame.kind == CAMERA_ORTHOGRAPHIC:
        h = frame.half_height_m
        w = h * frame.aspect
        p[0, 0], p[1, 1] = 1 / w, 1 / h
        p[2, 2], p[2, 3], p[3, 3] = -2 / (far - near), -(far + near) / (far - near), 1
    else:
        t = frame.tan_half_fov
        p[0, 0], p[1, 1] = 1 / (t * frame.aspect), 1 / t
        p[2, 2], p[2, 3] = -(far + near) / (far - near), -2 * far * near / (far - near)
        p[3, 2] = -1
    return p


def primary_ray(frame: CameraFrame, px: float, py: float) -> tuple[np.ndarray, np.ndarray]:
    """Origin and unit direction through image position (px, py) in pixels (pinhole/ortho).

    The numpy twin of the kernel's camera function, for tests and the optics bench.
    """
    sx = 2.0 * px / frame.width - 1.0
    sy = 1.0 - 2.0 * py / frame.height
    if frame.kind == CAMERA_ORTHOGRAPHIC:
        o = frame.eye + sx * frame.half_height_m * frame.aspect * frame.right \
            + sy * frame.half_height_m * frame.up
        return o, frame.forward.copy()
    d = frame.forward + sx * frame.tan_half_fov * frame.aspect * frame.right \
        + sy * frame.tan_half_fov * frame.up
    return frame.eye.copy(), d / np.linalg.norm(d)


def project(frame: CameraFrame, points: np.ndarray) -> np.ndarray:
    """World points (N, 3) → pixel coordinates (N, 2) (perspective or orthographic)."""
    rel = np.asarray(points, float) - frame.eye
    x, y, z = rel @ frame.right, rel @ frame.up, rel @ frame.forward
    if frame.kind == CAMERA_ORTHOGRAPHIC:
        sx, sy = x / (frame.half_height_m * frame.aspect), y / frame.half_height_m
    else:
        sx, sy = x / (z * frame.tan_half_fov * frame.aspect), y / (z * frame.tan_half_fov)
    return np.stack([(sx + 1) * 0.5 * frame.width, (1 - sy) * 0.5 * frame.height], axis=-1)
