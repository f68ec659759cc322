"""The page in a real browser: Debian's Chromium, headless, driven by Playwright, against
the studio launched on the tiny checkpoint. It clicks the map, drags the slider, uploads
SVG glyphs, generates and downloads, and checks what changed on the page and in the file."""
from __future__ import annotations

import json
import os
import re
import zipfile

import pytest
from conftest import chromium_page, drag_slider, served, wait_for

from app.chromium import LONELY_POINTS
from model.outline.charset import FULL
from model.outline.glyph import CHARS, path_data, svg_document, svg_filename

pytestmark = pytest.mark.slow  # Chromium against the app on the session's trained tiny checkpoint


@pytest.fixture(scope="module")
def page(tiny_checkpoint):
    with served(*tiny_checkpoint) as (_, url), chromium_page(url, accept_downloads=True) as pg:
        yield pg


def _wait(predicate, timeout=60.0, what="condition"):
    return wait_for(predicate, timeout, what)




def _no_refine(page):
    box = page.locator("#refine input")
    if not box.is_visible():
        page.get_by_text("Generation settings").click()
    box.uncheck()


def test_clicking_a_point_selects_its_font(page):
    plot = page.locator("#style-map .dvf-map-plot")
    assert plot.get_attribute("data-selected") == ""
    found = page.evaluate(LONELY_POINTS, {"n": 1, "gap": 14})
    assert found, "no point on the map stands apart from the others"
    p = found[0]
    name, index = p["name"], p["index"]
    box = {"x": p["x"] - 1, "y": p["y"] - 1, "width": 2, "height": 2}
    page.mouse.move(box["x"] + box["width"] / 2, box["y"] + box["height"] / 2)
    # the hover card shows the font's name and a word set in it, from the server
    card = page.locator("#style-map .dvf-map-card")
    _wait(lambda: card.is_visible() and card.locator(".dvf-card-name").inner_text() == name, what="hover card")
    _wait(lambda: (card.locator("img").get_attribute("src") or "").startswith("data:image/"), what="the hover word")
    page.mouse.click(box["x"] + box["width"] / 2, box["y"] + box["height"] / 2)
    _wait(lambda: page.input_value("#selected-font input") == name, what="the dropdown to show the click")
    _wait(lambda: plot.get_attribute("data-selected") == str(index), what="the map to mark the selection")
    assert name in page.inner_text("#status")
    # the mark is a ring on the clicked point and its name, drawn on the plot
    ring = page.locator("#style-map .dvf-map-ring").bounding_box()
    assert abs(ring["x"] + ring["width"] / 2 - p["x"]) < 3 and abs(ring["y"] + ring["height"] / 2 - p["y"]) < 3
    assert page.locator("#style-map .dvf-ring-name").inner_text() == name


def test_dragging_lambda_changes_the_live_preview(page):
    page.get_by_role("tab", name="Interpolation").click()
    live = page.locator("#live-preview .dvf-live")
    _wait(lambda: live.count() > 0, what="the first live preview")
    before_t = live.get_attribute("data-t")
    before = page.inner_html("#live-preview")
    assert before_t == "0.500"
    _no_refine(page)  # so that the release renders the raw font quickly
    drag_slider(page, "lambda", (0.45, 0.35, 0.25, 0.15))
    t = float(page.input_value("#lambda input[type=number]"))
    assert 0.1 < t < 0.25  # the slider followed the mouse
    # previews arrive while dragging; the last one is for where the slider stopped
    _wait(lambda: abs(float(live.get_attribute("data-t")) - t) < 1e-6, what="the preview for the final λ")
    after = page.inner_html("#live-preview")
    images = lambda h: re.findall(r'href="(data:image/png;base64,[^"]+)"', h)  # noqa: E731
    assert len(images(after)) == 52
    assert images(after) != images(before)
    # the release generated the font at λ, and it is on the map as a marked point
    _wait(lambda: "Interpolation" in page.inner_text("#font-info"), timeout=120, what="the font at λ")
    plot = page.locator("#style-map .dvf-map-plot")
    _wait(lambda: int(plot.get_attribute("data-generated") or 0) >= 1, what="a generated point on the map")


def test_a_font_found_by_typing_is_chosen_and_previewed(page):
    """Font A's list starts with its one font; typing asks the server, and the list fills
    with the map's fonts whose names hold the text; the one clicked is A, and the live
    preview redraws for it (the names were never in the page)."""
    page.get_by_role("tab", name="Interpolation").click()
    field = page.locator("#font-a input")
    before, preview = page.input_value("#font-a input"), page.inner_html("#live-preview")
    assert "mono" not in before.lower()
    field.click()
    field.fill("")
    field.press_sequentially("Mono", delay=80)
    options = page.locator("[role=option]")
    texts = lambda: [options.nth(i).inner_text().replace("✓", "").strip() for i in range(options.count())]  # noqa: E731
    _wait(lambda: len([t for t in texts() if "mono" in t.lower()]) >= 2, what="the fonts the server found")
    found = [t for t in texts() if "mono" in t.lower()]
    assert all(t == before or "mono" in t.lower() for t in texts()), texts()
    pick = found[-1]
    options.nth(texts().index(pick)).click()
    _wait(lambda: page.input_value("#font-a input") == pick, what="A to be the font clicked")
    _wait(lambda: page.inner_html("#live-preview") != preview and "⚠️" not in page.inner_text("#live-preview"),
          what="the preview of the font found")
    assert len(re.findall(r'href="data:image/png', page.inner_html("#live-preview"))) == 52


def test_upload_generate_download(page, tmp_path, dejavu_serif):
    from model.outline.fonts import open_font

    face = open_font(dejavu_serif)[0]
    files = []
    for c in "Hag":
        p = tmp_path / svg_filename(c)
        p.write_text(svg_document(path_data(face.outline(c))))
        files.append(str(p))
    page.get_by_role("tab", name="Few-shot").click()
    _no_refine(page)
    page.set_input_files("#svg-files input[type=file]", files)
    listed = page.locator("#svg-files td.filename")
    _wait(lambda: sorted(listed.nth(i).get_attribute("aria-label") for i in range(listed.count()))
          == sorted(os.path.basename(f) for f in files), what="the upload")
    # the placement preview: the three glyphs on the canvas with the guides, redrawn when
    # the person corrects the scale; the generation then uses the corrected placement
    preview = page.locator("#svg-placement .dvf-placement svg, #svg-placement svg.dvf-placement")
    _wait(lambda: page.locator("#svg-placement g.reference").count() == 3, what="the placement preview")
    assert page.locator("#svg-placement line.guide").count() == 4 and preview.count() == 1
    a_before = page.locator('#svg-placement g.reference[data-char="H"] path').last.get_attribute("d")
    scale = page.locator("#svg-scale input[type=number]")
    scale.fill("1.2")
    scale.press("Enter")
    _wait(lambda: "scaled ×1.2" in page.inner_text("#svg-placement"), what="the corrected preview")
    assert page.locator('#svg-placement g.reference[data-char="H"] path').last.get_attribute("d") != a_before
    page.click("#svg-go")
    _wait(lambda: "Few-shot (SVG)" in page.inner_text("#font-info"), timeout=120, what="the generated font")
    cells = page.locator("#glyph-grid .dvf-cell")
    assert cells.count() == len(FULL)  # the tiny checkpoint draws all 75
    refs = page.locator("#glyph-grid .dvf-cell.dvf-ref")
    assert [refs.nth(i).get_attribute("data-char") for i in range(refs.count())] == ["H", "a", "g"]
    # every cell: a synthesized image, a coloured raw glyph, a refined glyph
    first = cells.first
    assert first.locator("img").count() == 1 and first.locator("svg").count() == 2
    button = page.locator("#download")
    _wait(button.is_visible, what="the download button")
    with page.expect_download() as info:
        button.click()
    target = tmp_path / "download.zip"
    info.value.save_as(str(target))
    with zipfile.ZipFile(target) as z:
        names = set(z.namelist())
        assert {f"svg/{svg_filename(c)}" for c in CHARS} <= names
        assert {"font.otf", "contact_sheet.png"} <= names
        assert z.read("font.otf")[:4] == b"OTTO"
        assert json.loads(z.read("summary.json"))["svg_placement"] == {"scale": 1.2, "shift_em": 0.0}


def _pick(page, dropdown: str, option_text):
    """Open a Gradio dropdown and click the option whose text satisfies ``option_text``."""
    page.click(f"{dropdown} input")
    options = page.locator("[role=option]")
    _wait(lambda: options.count() > 0, what=f"the options of {dropdown}")
    for i in range(options.count()):
        if option_text(options.nth(i).inner_text().strip()):
            options.nth(i).click()
            return
    raise AssertionError(f"no such option in {dropdown}")


def test_switch_a_glyph_to_another_candidate(page):
    # the SVG glyphs of the previous test are still uploaded: generate them refined now
    box = page.locator("#refine input")
    if not box.is_visible():
        page.get_by_text("Generation settings").click()
    box.check()
    page.click("#svg-go")
    _wait(lambda: "(refined)" in page.inner_text("#status"), timeout=480, what="the refined font")
    cell = page.locator('#glyph-grid .dvf-cell[data-char="g"]')
    labels = page.locator("#glyph-grid .dvf-cell .dvf-src")
    assert labels.count() == len(FULL)
    before_source, before_svg = cell.get_attribute("data-source"), cell.locator("svg").nth(1).inner_html()
    assert cell.locator(".dvf-src").inner_text() == before_source
    _pick(page, "#pick-char", lambda t: t == "g")
    _wait(lambda: "chosen" in page.input_value("#pick-cand input"), what="g's candidate list")
    _pick(page, "#pick-cand", lambda t: "chosen" not in t)
    wanted = page.input_value("#pick-cand input")
    number = int(wanted.split(".")[0])
    page.click("#pick-use")
    _wait(lambda: f"now uses candidate {number}" in page.inner_text("#status"), timeout=120, what="the switch")
    _wait(lambda: cell.locator("svg").nth(1).inner_html() != before_svg, what="the new g on the page")
    source = {"model": "model", "nearest": "nearest", "traced": "trace"}[wanted.split(". ")[1].split()[0]]
    assert cell.get_attribute("data-source") == source


def test_a_click_on_a_glyph_opens_the_inspector(page):
    """After the refined font of the test before: a click on the grid's B picks it and the
    inspector shows it large, with its candidates, the chosen one framed."""
    page.locator('#glyph-grid .dvf-cell[data-char="B"]').click()
    _wait(lambda: page.input_value("#pick-char input") == "B", what="B picked by its click")
    panel = page.locator('#inspector .dvf-inspector[data-char="B"]')
    _wait(lambda: panel.count() == 1, what="the inspector of B")
    assert panel.locator(".dvf-inspect-big figure").count() == 3
    assert panel.locator(".dvf-thumb").count() >= 2 and panel.locator(".dvf-thumb.dvf-chosen").count() == 1


def test_a_click_on_a_thumbnail_picks_that_candidate(page):
    """The inspector of B (the test before): a click on a thumbnail not chosen puts its number in
    the candidate list; "Use this candidate" then switches B to it."""
    thumbs = page.locator("#inspector .dvf-thumb")
    other = next(i for i in range(thumbs.count()) if "dvf-chosen" not in (thumbs.nth(i).get_attribute("class") or ""))
    index = int(thumbs.nth(other).get_attribute("data-index"))
    thumbs.nth(other).click()
    _wait(lambda: page.input_value("#pick-cand input").startswith(f"{index + 1}. "), what="the thumbnail's pick")
    page.click("#pick-use")
    _wait(lambda: f"now uses candidate {index + 1}" in page.inner_text("#status"), timeout=120, what="the switch")
    _wait(lambda: page.locator("#inspector .dvf-thumb.dvf-chosen").get_attribute("data-index") == str(index),
          what="the inspector's frame on the new choice")


def test_the_history_puts_an_earlier_font_back(page):
    """The session made fonts (the SVG files raw, then refined, …): the history strip shows them,
    newest first and framed; a click on the one before puts it back on screen."""
    cards = page.locator("#history .dvf-kept")
    _wait(lambda: cards.count() >= 2, what="the session's fonts in the history")
    names = [cards.nth(i).get_attribute("data-name") for i in range(cards.count())]
    assert len(set(names)) == len(names) and all(n.endswith(f"#{len(names) - i}") for i, n in enumerate(names))
    newest, older = cards.nth(0).get_attribute("data-name"), cards.nth(1).get_attribute("data-name")
    assert "dvf-chosen" in cards.nth(0).get_attribute("class") and newest in page.inner_text("#font-info")
    cards.nth(1).click()
    _wait(lambda: f"{older} is on screen again" in page.inner_text("#status"), timeout=60, what="the older font back")
    assert older in page.inner_text("#font-info") and newest not in page.inner_text("#font-info")
    _wait(lambda: "dvf-chosen" in (page.locator("#history .dvf-kept").nth(1).get_attribute("class") or ""),
          what="the history's frame on it")


def test_a_second_font_of_the_session_waits_for_the_first(page):
    """A font from the SVG files, then at once a random one: the first is let in, the second
    refused in plain words until the first is done (a second click on the same button is not
    even sent: Gradio's "once" trigger)."""
    page.click("#svg-go")
    page.get_by_role("tab", name="Random").click()
    page.click("#random-go")
    toast = page.locator(".toast-body")
    _wait(lambda: "already" in " ".join(toast.all_inner_texts()), what="the refusal of the second font")
    assert "wait for it to finish" in " ".join(toast.all_inner_texts())
    _wait(lambda: "(refined)" in page.inner_text("#status"), timeout=480, what="the first font")
