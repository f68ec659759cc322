"""Private downloads and inputs (``app.private``), through the served studio on the tiny
checkpoint: a generated font's files reach the client that made it and nobody else (no
cookie, another client's cookie), the app's own folder is never served, a refusal names no
server path, and an upload is an input only for the client that uploaded it."""
from __future__ import annotations

import glob
import os

import httpx
import pytest

from conftest import served

from app import private

gradio_client = pytest.importorskip("gradio_client")
from gradio_client import Client, handle_file  # noqa: E402

pytestmark = pytest.mark.slow  # serves the studio on the session's trained tiny checkpoint

TIMEOUT_S = 120


@pytest.fixture(scope="module")
def studio(tiny_checkpoint, tiny_nearest):
    with served(*tiny_checkpoint, nearest=tiny_nearest) as (demo, url):
        yield url, demo


def _cache_url(url: str, demo, written: str) -> str:
    """The URL Gradio serves its copy of a file the app wrote under."""
    from gradio import processing_utils

    folder = processing_utils.hash_file(written)
    return f"{url}gradio_api/file={demo.GRADIO_CACHE}/{folder}/{os.path.basename(written)}"


def _get(url: str, token: str | None = None) -> httpx.Response:
    cookies = {private.COOKIE: token} if token else None
    return httpx.get(url, cookies=cookies, timeout=TIMEOUT_S)


def test_a_font_s_files_reach_only_the_client_that_made_it(studio):
    url, demo = studio
    maker = Client(url, verbose=False)
    token = maker.cookies.get(private.COOKIE)
    assert token and len(token) == 32  # the owner cookie came with /config
    out = maker.submit(3, 1.0, False, 2, "Ab", api_name="/random_font").result(timeout=TIMEOUT_S)
    assert out[2].startswith("Generated"), out[2]
    work = demo.dvf["downloads"].work
    written = sorted(glob.glob(os.path.join(work, "*", "*", "*.zip")), key=os.path.getmtime)[-1]  # the newest
    # the maker's client fetched its zip already (gradio_client downloads outputs): same bytes
    assert open(out[4][0], "rb").read() == open(written, "rb").read()
    link = _cache_url(url, demo, written)
    mine = _get(link, token)
    assert mine.status_code == 200 and mine.content == open(written, "rb").read()
    for who in (None, "0" * 32, Client(url, verbose=False).cookies.get(private.COOKIE)):
        other = _get(link, who)
        assert other.status_code == 403, who
        assert other.content == private.REFUSED
    # the app's own folder is never served, not even to the owner, and the refusal names no path
    direct = _get(f"{url}gradio_api/file={written}", token)
    assert direct.status_code == 403 and work.encode() not in direct.content and b"/" not in direct.content


def test_an_upload_is_an_input_only_for_the_client_that_uploaded_it(studio, dejavu_serif):
    url, demo = studio
    owner = Client(url, verbose=False)
    out = owner.submit(handle_file(dejavu_serif), ["A", "B", "a", "b"], False, 0, 2, "Ab", False, "", "ofl",
                       api_name="/fewshot_font").result(timeout=TIMEOUT_S)
    assert out[2].startswith("Generated"), out[2]
    ledger = demo.dvf["ledger"]
    uploaded = [p for p, (who, _) in ledger._uploads.items() if who == owner.cookies[private.COOKIE]]
    assert uploaded and all(os.path.exists(p) for p in uploaded)
    # another client names the owner's upload, already on the server, as its own input
    thief = Client(url, verbose=False)
    body = {"data": [{"path": uploaded[0], "orig_name": "font.ttf", "meta": {"_type": "gradio.FileData"}},
                     ["A", "B", "a", "b"], False, 0, 2, "Ab", False, "", "ofl"]}
    cookies = {private.COOKIE: thief.cookies[private.COOKIE]}
    r = httpx.post(f"{url}gradio_api/call/fewshot_font", json=body, cookies=cookies, timeout=TIMEOUT_S)
    assert r.status_code == 200
    data = ""
    with httpx.stream("GET", f"{url}gradio_api/call/fewshot_font/{r.json()['event_id']}", cookies=cookies,
                      timeout=TIMEOUT_S) as s:
        for line in s.iter_lines():
            if line.startswith("data:"):
                data = line[5:].strip()
    assert "was not uploaded in this session" in data, data[:300]
    # nor can it fetch the upload itself; its uploader can
    link = f"{url}gradio_api/file={uploaded[0]}"
    assert httpx.get(link, cookies=cookies, timeout=TIMEOUT_S).status_code == 403
    mine = httpx.get(link, cookies={private.COOKIE: owner.cookies[private.COOKIE]}, timeout=TIMEOUT_S)
    assert mine.status_code == 200 and mine.content == open(dejavu_serif, "rb").read()
    assert os.path.dirname(uploaded[0]) not in data  # the message names the file, not the server's folder
