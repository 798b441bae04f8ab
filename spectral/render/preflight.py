"""What a render is checked against before any work: its settings, its size, its integrator.

Every rule reads the integrator's declaration (:mod:`spectral.integrators`): which tracks it
has (the photons' 32-bit counts, the units and films they need), whether it follows
polarised light, whether it honours ``shadows_through_transparent``, and whether its camera
track's kernel keeps a fixed-size branch stack that a deep tree would overflow. A mistake
is one :class:`~spectral.errors.UserError` line naming the parameter or the scene's field.
"""

from __future__ import annotations

from spectral import integrators, limits
from spectral.errors import ParameterError, UserError
from spectral.integrators import CAMERA, PASS, PHOTON, Integrator
from spectral.render.plan import TILE, default_photons, passes
from spectral.scene import LoadedScene

MAX_SIDE = 16384
MAX_UNITS = 10_000_000   # units of work a plan may hold (each costs a few hundred bytes)
_int = limits.integer


def _size(size) -> tuple[int, int]:
    try:
        w, h = size
    except (TypeError, ValueError):
        raise ParameterError("size", size, "a (width, height) pair") from None
    return (_int("size", w, 1, MAX_SIDE), _int("size", h, 1, MAX_SIDE))


def settings(loaded: LoadedScene, integrator, spp, photons, size, seed) -> dict:
    """The effective settings: the arguments over the scene's ``[render]`` table."""
    r = loaded.model.render
    integ = r.integrator if integrator is None else integrator
    spec = integrators.integrator(integ)
    width, height = _size(size) if size is not None else (r.width, r.height)
    spp_ = r.spp if spp is None else _int("spp", spp, 1, limits.INT32_LIMIT - 1)
    seed_ = r.seed if seed is None else _int("seed", seed, 0, 2 ** 63)
    if photons is not None:
        photons = _int("photons", photons, 1, limits.INT32_LIMIT - 1)
    photons_ = photons or r.photons or default_photons(width, height)
    if spec.track(PHOTON) and photons_ >= limits.INT32_LIMIT:
        # the scene's or the default (8 per pixel): the kernels count photons in 32 bits
        raise ParameterError("photons", photons_, f"< 2**31 = {limits.INT32_LIMIT} (the "
                             "default is 8 per pixel: give photons for so large an image)")
    if spec.track(PASS) and photons_ * spp_ >= limits.INT32_LIMIT:
        # each pass traces photons [pass·photons, (pass + 1)·photons) of one 32-bit count
        raise ParameterError("photons", photons_, f"< 2**31 / spp = "
                             f"{limits.INT32_LIMIT // spp_} photons per pass at {spp_} passes")
    return {"integrator": integ, "width": width, "height": height, "spp": spp_,
            "photons": photons_, "seed": seed_, "size_given": size is not None}


def _units(s: dict, spec: Integrator, tile, spp_per_pass, photon_batch) -> int:
    """An upper bound on the plan's units (the smallest default tile), refusing too many."""
    w, h = s["width"], s["height"]
    side = tile or TILE
    units = 0
    for kind in spec.tracks:
        if kind.cut == CAMERA:
            steps = -(-s["spp"] // spp_per_pass) if spp_per_pass else len(passes(s["spp"]))
            units += -(-w // side) * -(-h // side) * steps
        elif kind.cut == PHOTON:
            batches = -(-s["photons"] // photon_batch)
            units += batches
            if batches > MAX_UNITS:
                raise ParameterError("photon_batch", photon_batch,
                                     f">= {s['photons'] // MAX_UNITS + 1} for {s['photons']} "
                                     f"photons (at most {MAX_UNITS:,} batches)")
        else:
            units += s["spp"]     # PASS: one unit a pass
    if units > MAX_UNITS:
        raise ParameterError("spp_per_pass", spp_per_pass, f"larger: {units:,} units of work "
                             f"(at most {MAX_UNITS:,})")
    return units


def check_size(s: dict, tile, spp_per_pass, photon_batch, executor, source: str) -> None:
    """Refuse, before allocating, a plan of absurdly many units or films the machine cannot
    hold: per track 32 bytes a pixel (float64 XYZ sums, int64 counts), the result's 32, and
    each track's own bytes a pixel per worker buffer and per unit in flight (a photon
    track's float32 film, photon mapping's visible points and films)."""
    w, h = s["width"], s["height"]
    spec = integrators.integrator(s["integrator"])
    units = _units(s, spec, tile, spp_per_pass, photon_batch)
    in_flight = (executor.workers + executor.window) * sum(k.film_bytes for k in spec.tracks)
    need = w * h * (32 * len(spec.tracks) + 32 + in_flight) + units * 320
    what = f"a {w}x{h} render ({s['integrator']})"
    try:
        limits.check_memory(need, "size", (w, h), what)
    except limits.MemoryLimitError as exc:
        if s["size_given"]:
            raise
        raise UserError(str(exc).replace("size ", "", 1), source=source,
                        field="render.width/height") from None


def for_integrator(loaded: LoadedScene, integrator: str) -> LoadedScene:
    """With ``both`` the photons carry light through glass to diffuse surfaces, so Whitted
    must not also pass it there unrefracted (each path is counted once); a path tracer
    refracts that light itself: only an integrator declared ``transparent_shadows`` keeps
    the scene's setting. Polarised light needs one declared ``polarisation``."""
    r = loaded.model.render
    spec = integrators.integrator(integrator)
    if r.polarisation and not spec.polarisation:
        able = [i.name for i in integrators.INTEGRATORS.values() if i.polarisation]
        raise UserError(f"integrator {integrator} traces unpolarised light: set "
                        f"render.polarisation = false, or use {integrators.either(able)}",
                        source=loaded.source, field="render.polarisation")
    if spec.transparent_shadows or not r.shadows_through_transparent:
        return loaded
    model = loaded.model.model_copy(update={"render": r.model_copy(
        update={"shadows_through_transparent": False})})
    return LoadedScene(model, loaded.source, loaded.base_dir)


def event_branches(material, fresnel_split: bool) -> tuple[int, str]:
    """How many branches one surface event of ``material`` pushes on the Whitted tracer's
    stack (kernels.whitted.push_event: mirror, Fresnel reflection, transmission; a zero
    weight is never pushed), and which they are."""
    names = ["mirror"] if material.kr > 0 else []
    if material.kt > 0:
        if (material.polariser_axis is None and fresnel_split and material.fresnel):
            names.append("Fresnel reflection")
        names.append("transmission")     # a polariser sheet transmits only
    return len(names), " + ".join(names)


def check_branch_stack(loaded: LoadedScene, integrator: str) -> None:
    """Refuse a render whose branch-stack track would overflow its stack: a depth-first
    tree whose events push up to b branches needs 1 + (b − 1)·max_depth entries, and a
    branch that does not fit would be dropped without a word."""
    spec = integrators.integrator(integrator)
    kind = next((k for k in spec.tracks if k.branch_stack), None)
    if kind is None:
        return
    m, r = loaded.model, loaded.model.render
    worst = max(((*event_branches(m.material_of(o), r.fresnel_split),
                  o.material if isinstance(o.material, str) else f"objects[{i}].material")
                 for i, o in enumerate(m.objects)), default=(0, "", ""))
    b, which, name = worst
    need = 1 + (b - 1) * r.max_depth
    if b < 2 or need <= kind.branch_stack:
        return
    deepest = (kind.branch_stack - 1) // (b - 1)
    raise UserError(f"{r.max_depth} would need {need} entries of the {kind.name} tracer's "
                    f"branch stack, which holds {kind.branch_stack} (material {name!r}: "
                    f"{which}, {b} branches an event); these materials allow max_depth <= "
                    f"{deepest}, or use integrator path", source=loaded.source,
                    field="render.max_depth")


def check_options(tile, spp_per_pass, photon_batch, time_budget, checkpoint_every) -> None:
    for name, v in (("spp_per_pass", spp_per_pass), ("photon_batch", photon_batch),
                    ("tile", tile)):
        if v is not None:
            _int(name, v)
    if time_budget is not None:
        limits.number("time_budget", time_budget, low=0, low_open=True,
                      what="a number of seconds")
    limits.number("checkpoint_every", checkpoint_every, low=0, what="a number of seconds")
