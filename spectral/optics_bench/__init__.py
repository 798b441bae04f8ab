"""The optics bench: single rays traced by the renderer's own kernels (:mod:`.trace`, in
float32 or the float64 twin of :mod:`.float64`), the closed-form physics checks
(:mod:`.check`) and ray diagrams (:mod:`.diagram`)."""

from spectral.optics_bench.trace import (BRANCHES, EVENT_KINDS, PRECISIONS, PathEvent,
                                         PathTracer, RayPath, trace_path, trace_paths)

__all__ = ["trace_path", "trace_paths", "PathTracer", "RayPath", "PathEvent", "EVENT_KINDS",
           "PRECISIONS", "BRANCHES"]
