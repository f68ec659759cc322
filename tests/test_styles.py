"""The named style sliders (``model.data.style_directions``, ``model.report.styles``): the fit's directions move their own
trait's prediction and hold the others'; a move stops at the library's edge; the shipped
directions move what they name in the shipped model's synthesized letters; the asset is
checked when it loads; the app's preview and generation take the sliders and refuse
amounts out of range."""
from __future__ import annotations

import numpy as np
import pytest

from model.outline import traits as T
from model.data import style_directions as S
from model.report import styles as R
from model.synthesis.settings import LIMITS

LATENT = 12


def _library(n=400, seed=0):
    """Codes and traits where each controlled trait is a known linear function of the code
    (plus noise), in traits' own units, the log traits positive."""
    rng = np.random.default_rng(seed)
    z = rng.normal(size=(n, LATENT))
    A = rng.normal(size=(len(T.TRAITS), LATENT))
    raw = z @ A.T * 0.1 + rng.normal(scale=0.01, size=(n, len(T.TRAITS)))
    values = raw.copy()
    for t in S.LOG_TRAITS:
        values[:, T.TRAITS.index(t)] = np.exp(raw[:, T.TRAITS.index(t)])
    return z.astype(np.float32), values


def test_each_direction_moves_its_own_trait_by_the_amount_and_holds_the_others():
    z, values = _library()
    sd = S.fit(z, values)
    assert sd.traits == [S.SLIDERS[n] for n in S.SLIDERS] + ["cap_height"]
    assert np.all(sd.r2 > 0.95)  # linear traits are predicted from the code
    mid = z[0] * 0.0  # the library's centre: every move stays within its range
    for name in sd.names:
        k = sd.traits.index(S.SLIDERS[name])
        change = sd.predicted(sd.move(mid, {name: 1.0})) - sd.predicted(mid)
        assert change[k] == pytest.approx(1.0, abs=1e-4)
        assert np.abs(np.delete(change, k)).max() < 1e-4, name


def test_a_move_stops_at_the_edge_of_the_library():
    z, values = _library()
    sd = S.fit(z, values)
    k = sd.traits.index("weight")
    start = sd.move(z[0] * 0.0, {"weight": 1.0})
    room = sd.high[k] - sd.predicted(start)[k]
    assert 0 < room < LIMITS.style_reach
    far = sd.move(start, {"weight": LIMITS.style_reach})
    assert sd.predicted(far)[k] == pytest.approx(sd.high[k], abs=1e-4)  # stopped at the edge
    assert np.array_equal(sd.move(far, {"weight": 1.0}), far)  # past it: holds still
    assert sd.predicted(sd.move(far, {"weight": -1.0}))[k] < sd.high[k] - 0.9  # back: moves
    with pytest.raises(ValueError, match="no style slider named 'boldness'"):
        sd.move(start, {"boldness": 1.0})
    with pytest.raises(ValueError, match="must be a number"):
        sd.move(start, {"weight": float("nan")})


def test_the_asset_round_trips_and_a_foreign_file_is_refused(tmp_path):
    z, values = _library()
    sd = S.fit(z, values)
    path = str(tmp_path / "dirs.npz")
    sd.save(path)
    back = S.StyleDirections.load(path)
    assert back.names == sd.names and np.allclose(back.directions, sd.directions)
    assert np.allclose(back.move(z[3], {"slant": 0.7}), sd.move(z[3], {"slant": 0.7}), atol=1e-6)
    with pytest.raises(ValueError, match="made for a 12-d latent, this checkpoint has 13"):
        S.StyleDirections.load(path, latent=LATENT + 1)
    other = str(tmp_path / "other.npz")
    np.savez(other, names=np.asarray(["weight"]), traits=np.asarray(["weight", "width"]),
             directions=np.zeros((1, LATENT)), weights=np.zeros((1, LATENT)), bias=np.zeros(1), low=np.zeros(1),
             high=np.zeros(1), mean=np.zeros(1), std=np.ones(1), r2=np.zeros(1), fonts=np.int64(1))
    with pytest.raises(ValueError, match="not a style-directions file"):
        S.StyleDirections.load(other)


@pytest.fixture(scope="module")
def shipped():
    from model.synthesis.studio import Studio

    studio = Studio()
    assert studio.styles is not None, studio.styles_problem
    return studio


def _traits_at(studio, z):
    _, img = studio.images(z, chars=T.ALL_LETTERS)
    return S.measured(dict(zip(T.ALL_LETTERS, img)))


@pytest.mark.parametrize("name,trait,least", [("weight", "weight", 0.3), ("width", "width", 0.1),
                                              ("slant", "slant", 6.0), ("x-height", "x_height", 0.02)])
def test_the_shipped_sliders_move_what_they_name_in_the_synthesized_letters(shipped, name, trait, least):
    """A regular text face (the app's first font): the slider's two ends differ in its trait by
    at least ``least`` (the trait's own units; weight a log), and the slider's middle lies in
    between."""
    lib = shipped.library
    i = lib.text_pair("ofl")[0]
    z = lib.style_map.latents[i].astype(np.float32)
    lo, mid, hi = (_traits_at(shipped, shipped.styler.styled(z, {name: s}).z)[trait] for s in (-2.0, 0.0, 2.0))
    assert hi - lo >= least, (lib.name(i), lo, hi)
    assert lo <= mid <= hi


def test_the_app_previews_a_slider_and_generates_the_style(shipped, tmp_path):
    import re

    from app import session
    from app.downloads import Downloads
    from app.fonts import Fonts
    from app.handlers import Generate, Views

    fonts = Fonts(shipped)
    gen, views = Generate(shipped, fonts, Downloads(str(tmp_path))), Views(shipped, fonts)
    state = session.initial()
    base = fonts.ends()[0]
    plain = views.style_preview(base, "Hamburg", 0, 0, 0, 0, 0, 0, state)
    bold = views.style_preview(base, "Hamburg", 2.0, 0, 0, 0, 0, 0, state)
    assert 'data-moved="{}"' in plain and "weight" in bold
    images = lambda h: re.findall(r'href="(data:image/png;base64,[^"]+)"', h)  # noqa: E731
    assert len(images(bold)) == 7 and images(bold) != images(plain)  # H a m b u r g
    refused = views.style_preview(base, "", 3.0, 0, 0, 0, 0, 0, state)
    assert "the weight slider goes from -2.5 to 2.5, not 3" in refused
    outs = list(gen.styled(base, 2.0, 0, 0, 0, 0, 0, False, 0, 4, "Hamburg", None, "ofl", state))
    last = outs[-1]
    assert "weight +2.0" in last["status"] and last["files"][0].endswith(".zip")
    z_made = np.asarray(last["state"]["generated"][-1]["z"], np.float32)
    assert np.allclose(z_made, shipped.styler.styled(fonts.latent(base, state), {"weight": 2.0}).z, atol=1e-5)
    nothing = list(gen.styled(base, "heavy", 0, 0, 0, 0, 0, False, 0, 4, "", None, "ofl", state))
    assert "the weight slider must be a number" in nothing[-1]["status"]


def test_calibration_makes_a_coupled_decoder_move_what_each_slider_names():
    """A decoder that draws the traits mixed (a bolder code also drawn wider and taller, a
    back-slant barely followed): its response to the fitted directions, measured up and down,
    is inverted, so that the calibrated directions move the drawn traits by the identity; a
    direction the decoder barely follows is lengthened at most 1 / floor."""
    z, values = _library()
    sd = S.fit(z, values)
    K = len(sd.traits)
    rng = np.random.default_rng(3)
    up = np.eye(K) + rng.normal(scale=0.15, size=(K, K))
    down = np.eye(K) + rng.normal(scale=0.15, size=(K, K))
    slant = sd.traits.index("slant")
    down[slant, slant] = 0.2  # the decoder barely back-slants
    cal = sd.calibrated(up, down, floor=0.5)
    # the decoder drawing traits t = R · (the fit's prediction), R by the move's sign
    drawn = lambda R, z0, z1: R @ (sd.predicted(z1) - sd.predicted(z0))  # noqa: E731
    mid = z[0] * 0.0
    for name in sd.names:
        k = sd.traits.index(S.SLIDERS[name])
        rise = drawn(up, mid, cal.shifted(mid, np.eye(K)[k] * 0.8))
        fall = drawn(down, mid, cal.shifted(mid, -np.eye(K)[k] * 0.8))
        assert np.allclose(rise, np.eye(K)[k] * 0.8, atol=1e-4), name
        if k != slant:  # the clamped back-slant leaves some of the others' slant uncancelled
            assert np.allclose(np.delete(fall, slant), np.delete(-np.eye(K)[k] * 0.8, slant), atol=1e-4), name
    # back-slant: the 0.2 response taken as 0.5, so 0.4 of the asked 0.8 is drawn, not 0.8 at 5× the move
    fall = drawn(down, mid, cal.shifted(mid, -np.eye(K)[slant] * 0.8))
    assert fall[slant] == pytest.approx(-0.8 * 0.2 / 0.5, abs=0.05)
    path_round = cal.response
    assert path_round.shape == (2, K, K) and path_round[1][slant, slant] == pytest.approx(0.2)


def _font(studio, name):
    lib = studio.library
    i = next(i for i in range(len(lib.style_map)) if lib.name(i) == name)
    return lib.style_map.latents[i].astype(np.float32)


def _letters(studio, z):
    from model.synthesis.letter_check import topology
    from model.synthesis.styling import PROBE

    return [topology(im, studio.styler.s.speck) for im in studio.images(z, chars=PROBE)[1]]


def test_a_slider_stops_before_the_letters_break_and_holds_still_past_it(shipped):
    """A thin face made lighter: the weight slider's reach ends at the last probe step whose
    letters keep their parts and holes (the next step loses them), every amount past the
    reach draws the same code, and the preview's words say why it stopped."""
    sty = shipped.styler
    z = _font(shipped, "Anybody Thin Bold")
    room, why = sty.reach(z, "weight", -1)
    assert why == "breaks" and 0 < room < LIMITS.style_reach
    start = _letters(shipped, z)
    broken = lambda zz: sum(p1 > p0 or h1 < h0 for (p0, h0), (p1, h1) in zip(start, _letters(shipped, zz)))  # noqa: E731
    at_stop = sty.styled(z, {"weight": -room}).z
    past = shipped.styles.shifted(z, shipped.styles.steps(z, {"weight": -(room + sty.s.style_probe_step)}))
    assert broken(at_stop) <= sty.s.style_break_letters < broken(past)
    far, farther = sty.styled(z, {"weight": -(room + 0.3)}), sty.styled(z, {"weight": -LIMITS.style_reach})
    assert np.array_equal(far.z, at_stop) and np.array_equal(farther.z, at_stop)
    assert farther.moved == {"weight": pytest.approx(-room)} and farther.held == {"weight": "breaks"}
    from app import html

    said = html.style_preview("Anybody Thin Bold", {"weight": -2.5}, farther.moved, "", None, farther.held)
    assert f"stopped at {-room:+.1f}: beyond, the letters break" in said


def test_a_slider_moves_its_trait_one_way_and_the_others_little(shipped):
    """The app's first font: over the weight and width sliders' whole range (7 amounts) the
    named trait measured on the drawn letters never falls, and no other controlled trait moves
    more than half a spread or more than the named one (``python -m model.cli.styles check
    --share 1``'s verdict)."""
    lib = shipped.library
    z = lib.style_map.latents[lib.text_pair("ofl")[0]].astype(np.float32)
    for name in ("weight", "width"):
        amounts, rows = R.sweep(shipped, shipped.styles, z, name, 7)
        verdict = R.judged(shipped.styles, name, rows, 0.5, shipped.styler.s.style_share)
        assert verdict["monotonic"] and verdict["others_ok"], (name, rows.round(2))
        assert verdict["change"] > 0.3, name
