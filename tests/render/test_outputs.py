"""Outputs: the format by suffix, the EXR read back with OpenEXR, the sidecar, the notebook
faces of a result (``_repr_png_``, ``repr``, ``to_srgb``, ``save``), exposure ``auto`` and the
clipping warning, and the writes that keep a render when they fail."""

from __future__ import annotations

import io
import json
import subprocess
import sys
import warnings
from pathlib import Path

import imageio.v3 as iio
import numpy as np
import OpenEXR
import pytest

from spectral.output import OutputError, keep_array
from spectral.render import RenderResult, render
from spectral.render.checkpoint import CheckpointWarning
from spectral.render.result import ClippingWarning

ROOT = Path(__file__).resolve().parents[2]


def cli(*args, cwd):
    return subprocess.run([sys.executable, "-m", "spectral", *map(str, args)], cwd=cwd,
                          capture_output=True, text=True, timeout=300)


def exr(path):
    with OpenEXR.File(str(path), separate_channels=True) as f:
        ch = f.channels()
        return np.stack([ch[c].pixels for c in "RGB"], -1), dict(f.header())


def test_an_exr_written_by_render_reads_back_to_the_npy_values(tmp_path):
    args = ["render", "whitted", "--size", "40x30", "--spp", "2", "--quiet"]
    for out, extra in (("a.png", []), ("x.exr", ["--exr-channels", "xyz"]), ("s.exr", [])):
        p = cli(*args, "-o", tmp_path / out, *extra, cwd=ROOT)
        assert p.returncode == 0, p.stderr
    film = np.load(tmp_path / "a.npy")
    xyz, hx = exr(tmp_path / "x.exr")
    np.testing.assert_array_equal(xyz, film)       # float32 both: the same numbers
    # OpenEXR's way of storing XYZ: in R, G, B with the XYZ primaries as chromaticities
    np.testing.assert_allclose(hx["chromaticities"], [1, 0, 0, 1, 0, 0, 1 / 3, 1 / 3],
                               atol=1e-7)
    rgb, hs = exr(tmp_path / "s.exr")
    # linear sRGB, IEC 61966-2-1 primaries and D65 white; colour-science's matrix (rounded
    # white, so 4e-4 of a unit apart at most) is the independent reference
    import colour

    ref = colour.XYZ_to_RGB(film.astype(np.float64), "sRGB", apply_cctf_encoding=False)
    np.testing.assert_allclose(rgb, ref, atol=1e-3 * max(1.0, float(np.abs(ref).max())))
    np.testing.assert_allclose(hs["chromaticities"],
                               [0.64, 0.33, 0.30, 0.60, 0.15, 0.06, 0.3127, 0.3290], atol=2e-4)
    assert sorted((tmp_path).glob("x.*")) == [tmp_path / "x.exr", tmp_path / "x.json"]
    meta = json.loads((tmp_path / "x.json").read_text())
    assert meta["exr_channels"] == "xyz" and meta["outputs"] == ["x.exr", "x.json"]


def test_npy_output_is_the_film_and_an_unknown_suffix_is_refused(tmp_path):
    p = cli("render", "whitted", "--size", "16x12", "--spp", "1", "--quiet", "-o",
            tmp_path / "f.npy", cwd=ROOT)
    assert p.returncode == 0, p.stderr
    assert np.load(tmp_path / "f.npy").shape == (12, 16, 3)
    assert sorted(x.name for x in tmp_path.iterdir()) == ["f.json", "f.npy"]
    p = cli("render", "whitted", "-o", tmp_path / "f.tiff", cwd=ROOT)
    assert p.returncode == 2 and ".tiff" in p.stderr and ".exr" in p.stderr


def _result(xyz, **kw) -> RenderResult:
    xyz = np.asarray(xyz, np.float64)
    return RenderResult(xyz, np.full(xyz.shape[:2], 4, np.int64), 0.5, 1000, "test", 7,
                        extra={"integrator": "whitted"}, **kw)


def test_the_sidecar_records_exposure_tone_map_and_gamut_mapping(tmp_path):
    res = _result(np.full((4, 6, 3), 0.2), exposure_stops=-1.0, tonemap="reinhard")
    outs = res.save(tmp_path / "r.png")
    assert [p.name for p in outs] == ["r.png", "r.npy", "r.json"]
    meta = json.loads((tmp_path / "r.json").read_text())
    assert meta["exposure"] == -1.0 and meta["exposure_stops"] == -1.0
    assert meta["tonemap"] == "reinhard" and meta["gamut_mapping"] == "oklch"
    assert "hue" in meta["gamut_mapping_detail"]
    # what the PNG holds is what to_srgb() gives, and that is the exposed, tone-mapped film:
    # Y = 0.2 · 2^-1 = 0.1, Reinhard 0.1/1.1, sRGB-encoded (colour-science as reference)
    import colour

    png = iio.imread(tmp_path / "r.png")
    np.testing.assert_array_equal(png, res.to_srgb())
    # (X = Y = Z: illuminant E's white, faintly pink in a D65-balanced image, in gamut)
    pink = colour.cctf_encoding(colour.XYZ_to_RGB(np.full(3, 0.1 / 1.1), "sRGB",
                                                  apply_cctf_encoding=False), "sRGB")
    assert pink[0] > pink[1] > pink[2]
    np.testing.assert_allclose(png[0, 0] / 255.0, pink, atol=1.5 / 255)


def test_repr_png_and_repr_for_notebooks():
    res = _result(np.random.default_rng(3).random((5, 7, 3)))
    data = res._repr_png_()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    np.testing.assert_array_equal(iio.imread(io.BytesIO(data)), res.to_srgb())
    text = repr(res)
    assert "\n" not in text and len(text) < 120
    assert "7x5" in text and "4 spp" in text and "test" in text


D65_WHITE = np.array([0.95047, 1.0, 1.08883])   # XYZ of grey: linear sRGB R = G = B = Y


def test_auto_exposure_puts_the_99th_percentile_just_below_white():
    rng = np.random.default_rng(11)
    y = np.zeros((100, 100))
    y[:20] = rng.lognormal(2.0, 1.0, (20, 100))         # a bright grey band on a black screen
    res = _result(y[..., None] * D65_WHITE, exposure_stops="auto")
    lit = y[y > 0] * 2.0 ** res.exposure
    assert np.percentile(lit, 99) == pytest.approx(0.9, rel=0.01)
    assert 0.0 < res.clipped_fraction() <= 0.011 * 0.2   # about 1 % of the band at most
    meta = res.metadata()
    assert meta["exposure"] == "auto" and meta["exposure_stops"] == res.exposure
    assert "auto" in repr(res) or f"{res.exposure:+.2f}" in repr(res)


def test_clipping_warns_with_the_fraction(tmp_path):
    y = np.full((10, 10), 0.5)
    y[:2] = 3.0                                               # 20 % above display white
    res = _result(np.stack([y, y, y], -1))
    with pytest.warns(ClippingWarning, match=r"20\.0 %"):
        res.save(tmp_path / "c.png")
    y[:2] = 0.8
    with warnings.catch_warnings():
        warnings.simplefilter("error", ClippingWarning)
        _result(np.stack([y, y, y], -1)).save(tmp_path / "d.png")


def test_exposure_auto_from_the_command_line(tmp_path):
    p = cli("render", "newton-prism", "--size", "48x32", "--photons", "200000", "--quiet",
            "--exposure", "auto", "-o", tmp_path / "p.png", cwd=ROOT)
    assert p.returncode == 0, p.stderr
    meta = json.loads((tmp_path / "p.json").read_text())
    assert meta["exposure"] == "auto" and isinstance(meta["exposure_stops"], float)


def test_a_failed_save_leaves_nothing_and_rescue_keeps_the_film(tmp_path, monkeypatch):
    res = _result(np.random.default_rng(5).random((6, 8, 3)))
    (tmp_path / "r.npy").mkdir()                                # the .npy's place is taken
    with pytest.raises(OutputError, match="r.npy") as info:
        res.save(tmp_path / "r.png")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["r.npy"]
    monkeypatch.setenv("TMPDIR", str(tmp_path))
    import tempfile

    monkeypatch.setattr(tempfile, "tempdir", None)
    err = res.rescue(info.value)
    kept = Path(str(err).split("kept in ")[1].split(" ")[0])
    np.testing.assert_array_equal(np.load(kept), res.xyz.astype(np.float32))


def test_keep_array_writes_a_loadable_npy_in_bands(tmp_path, monkeypatch):
    import tempfile

    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))
    a = np.random.default_rng(1).random((600, 3, 3))           # more rows than one band
    p = keep_array(a, "a/b c")
    assert p.parent == tmp_path and p.name.startswith("spectral-a-b-c-")
    np.testing.assert_array_equal(np.load(p), a.astype(np.float32))


def test_a_checkpoint_that_cannot_be_written_warns_once_and_the_render_goes_on(
        tmp_path, reference, same_image):
    (tmp_path / "blocked").write_text("a file where the checkpoint's folder should be")
    with pytest.warns(CheckpointWarning) as record:
        res = render("whitted", size=(48, 32), spp=4, checkpoint=tmp_path / "blocked" / "c",
                     checkpoint_every=0.0)
    assert len([w for w in record if issubclass(w.category, CheckpointWarning)]) == 1
    same_image(res, reference)
    assert res.extra["checkpoint_current"] is False


def test_a_scene_may_ask_for_auto_exposure():
    from spectral import load_scene, raster, render
    from spectral.physics.display import auto_exposure

    scene = load_scene("whitted").replace({"render.exposure_stops": "auto"})
    res = render(scene, size=(32, 24), spp=1)
    assert res.exposure_stops == "auto"
    assert res.exposure == pytest.approx(auto_exposure(res.xyz))
    assert raster(scene, size=(32, 24)) is not None     # the rasterizer reads auto as 0
