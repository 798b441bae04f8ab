"""What the kernels pass by value stays small where it is passed often.

The CPU compiler keeps the closest-hit query out of line and copies its struct arguments at
every call (one per ray); the scene struct is several times larger, so the ray queries take
the geometry alone, with the mesh's arrays behind a one-element array.
"""

import ctypes
import inspect

import kernels.ray_query as RQ
from kernels import structs as K


def test_the_ray_queries_struct_is_a_fraction_of_the_scenes():
    geo, scene = ctypes.sizeof(K.GeometryK.ctype), ctypes.sizeof(K.SceneK.ctype)
    assert geo <= 160 and scene >= 4 * geo


def test_the_ray_queries_struct_is_copied_in_whole_64_byte_moves():
    assert ctypes.sizeof(K.GeometryK.ctype) % 64 == 0


def test_the_ray_queries_take_the_geometry_not_the_scene():
    for fn in (RQ.intersect_scene, RQ.occluded, RQ.mesh_hit):
        params = inspect.signature(fn.func).parameters
        assert list(params.values())[0].annotation is K.GeometryK
        assert all(p.annotation is not K.SceneK for p in params.values())
