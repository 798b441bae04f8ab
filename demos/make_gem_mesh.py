"""Write scenes/meshes/gem.obj: a round brilliant cut as the convex hull of its corners.

Proportions after Tolkowsky (1919): table 53 % of the girdle diameter, crown angle 34.5°,
pavilion angle 40.75°. Run once; the OBJ is committed (a few KB).
"""

import math
from pathlib import Path

import numpy as np
import trimesh


def brilliant(radius: float = 1.0) -> trimesh.Trimesh:
    table_r = 0.53 * radius
    crown_h = (radius - table_r) * math.tan(math.radians(34.5))
    pavilion_h = radius * math.tan(math.radians(40.75))
    pts = [(table_r * math.cos(a), crown_h, table_r * math.sin(a))
           for a in np.arange(8) * math.pi / 4 + math.pi / 8]
    pts += [(radius * math.cos(a), y, radius * math.sin(a))
            for a in np.arange(16) * math.pi / 8 for y in (0.0, -0.03 * radius)]
    # star and upper-girdle facets: points half-way up the crown between table corners
    mid_r = 0.5 * (radius + table_r) * 1.02
    pts += [(mid_r * math.cos(a), 0.5 * crown_h, mid_r * math.sin(a))
            for a in np.arange(8) * math.pi / 4]
    pts += [(0.0, -pavilion_h, 0.0)]
    return trimesh.convex.convex_hull(np.array(pts))


if __name__ == "__main__":
    out = Path(__file__).resolve().parents[1] / "scenes" / "meshes" / "gem.obj"
    out.parent.mkdir(parents=True, exist_ok=True)
    mesh = brilliant()
    mesh.export(out)
    print(out, len(mesh.faces), "faces, watertight:", mesh.is_watertight)
