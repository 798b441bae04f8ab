"""The scene's triangle query: one entry point over the two mesh structures.

:data:`kernels.codes.MESH_BVH_WIDE` (the 4-wide BVH of :mod:`kernels.wide_bvh`) or
``MESH_BVH_WARP`` (Warp's binary BVH, ``wp.mesh_query_ray``), chosen per scene by
``render.mesh_bvh`` (``MeshK.bvh_kind``); the answer has one shape either way.
"""

import warp as wp

from kernels.codes import MESH_BVH_WIDE
from kernels.structs import MeshK
from kernels.wide_bvh import WideHit, wide_closest


@wp.func
def mesh_query(m: MeshK, o: wp.vec3f, d: wp.vec3f, tmax: wp.float32) -> WideHit:
    """The closest triangle hit from the scene's mesh structure (face −1 if none): the
    4-wide BVH, or Warp's binary BVH; both run the watertight test of Woop et al. 2013."""
    if m.bvh_kind == MESH_BVH_WIDE:
        return wide_closest(m.bvh, o, d, tmax)
    q = wp.mesh_query_ray(m.mesh, o, d, tmax)
    h = WideHit()
    h.face = -1
    if q.result:
        h.face = q.face
        h.t = q.t
        h.u = q.u
        h.v = q.v
        h.normal = q.normal
    return h
