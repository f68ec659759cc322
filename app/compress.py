"""gzip for the page and its JSON. Gradio's own compression (its Brotli middleware, gzip
where a client does not take br) acts only on paths that end in a file extension (.js,
.css, .svg …): the page itself, /config, /gradio_api/info and the API's replies went out
as they were. ``GZipPages`` is Starlette's GZipMiddleware for exactly those, the paths
without a "." — so nothing is compressed twice, and the downloads (a zip, fonts, PNGs)
are never touched; Starlette leaves the queue's event streams alone. It goes into the
FastAPI app Gradio builds through ``launch(app_kwargs={"middleware": [...]})``."""
from __future__ import annotations

from starlette.middleware import Middleware
from starlette.middleware.gzip import GZipMiddleware

MINIMUM_BYTES = 1000  # smaller replies go as they are
LEVEL = 6  # zlib's default: the page (2 MB of JSON before it was made light) in tens of ms


class GZipPages:
    """ASGI middleware: gzip for the responses to paths with no "." in them."""

    def __init__(self, app, minimum_size: int = MINIMUM_BYTES, compresslevel: int = LEVEL):
        self.app = app
        self.gzip = GZipMiddleware(app, minimum_size=minimum_size, compresslevel=compresslevel)

    async def __call__(self, scope, receive, send):
        if scope["type"] == "http" and "." not in scope.get("path", ""):
            await self.gzip(scope, receive, send)
        else:
            await self.app(scope, receive, send)


def middleware() -> list:
    """What ``app_kwargs["middleware"]`` takes."""
    return [Middleware(GZipPages)]
