"""The files a generated font is offered as: the zip of ``model.report.preview.bundle`` and,
beside it, its font and contact sheet on their own; written under one folder of this app's,
one sub-folder per session (named by the session's ``id``), from which Gradio serves its
own copies. A session keeps its last ``KEEP`` fonts' files; its folder goes when the
session ends (``app.expiry``), and any folder left idle past the session TTL goes too."""
from __future__ import annotations

import glob
import os
import re
import shutil
import tempfile
import time
import zipfile

from model.report import preview as P

MAX_AGE_S = 3600.0
KEEP = 2  # a session's newest fonts whose files stay on disk
LOOSE = ("font.otf", "contact_sheet.png")  # the zip's files also offered unzipped
_SESSION_ID = re.compile(r"[0-9a-f]{32}")


class Downloads:
    def __init__(self, work_dir: str | None = None, max_age_s: float = MAX_AGE_S):
        self.work = work_dir or tempfile.mkdtemp(prefix="dvf-app-")
        os.makedirs(self.work, exist_ok=True)
        self.max_age_s = max_age_s

    def folder(self, session_id: str) -> str:
        if not _SESSION_ID.fullmatch(session_id or ""):
            raise ValueError("a session id is 32 hex digits")
        return os.path.join(self.work, session_id)

    def write(self, studio, res, name: str, extra: dict, session_id: str, family: str | None = None) -> list:
        """[zip, font.otf, contact_sheet.png] of ``res``, the zip named after ``name``, the font
        family ``family`` (None: ``name`` less its "#n")."""
        mine = self.folder(session_id)  # (old folders are pruned by app.expiry's sweep, which knows the live sessions)
        os.makedirs(mine, exist_ok=True)
        folder = tempfile.mkdtemp(dir=mine, prefix=f"{time.time_ns():020d}-")  # names sort by age
        base = re.sub(r"[^A-Za-z0-9]+", "-", name).strip("-")[:80] or "font"
        zip_path = os.path.join(folder, f"{base}.zip")
        P.bundle(studio, res, zip_path, family or re.sub(r"\s*#\d+$", "", name), extra)
        with zipfile.ZipFile(zip_path) as zf:
            for fn in LOOSE:
                with open(os.path.join(folder, fn), "wb") as f:
                    f.write(zf.read(fn))
        for old in sorted(glob.glob(os.path.join(mine, "*")))[:-KEEP]:
            shutil.rmtree(old, ignore_errors=True)
        os.utime(mine)  # its age counts from the newest font
        return [zip_path] + [os.path.join(folder, fn) for fn in LOOSE]

    def remove(self, session_id: str):
        """Delete a session's files (its folder), once it has ended."""
        try:
            shutil.rmtree(self.folder(session_id), ignore_errors=True)
        except ValueError:
            pass

    def sessions(self) -> list:
        """The ids of the sessions with files on disk."""
        return sorted(os.path.basename(d) for d in glob.glob(os.path.join(self.work, "*"))
                      if _SESSION_ID.fullmatch(os.path.basename(d)))

    def prune(self, max_age_s: float | None = None, live=()):
        """Drop folders idle for longer than ``max_age_s`` (the session TTL): a long-running
        studio must not fill the disk, whatever became of the session that wrote them. The
        folders of the ``live`` session ids stay, however old their files."""
        limit = self.max_age_s if max_age_s is None else max_age_s
        now, live = time.time(), set(live)
        for d in glob.glob(os.path.join(self.work, "*")):
            if os.path.basename(d) in live:
                continue
            try:
                if now - os.path.getmtime(d) > limit:
                    shutil.rmtree(d, ignore_errors=True)
            except OSError:
                pass
