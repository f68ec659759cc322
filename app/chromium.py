"""How this machine's Chromium is driven headless (Debian's build, through Playwright), for
the README's screenshot and the browser test alike: its flags, and a free local port for
the studio it opens."""
import socket

FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync"]


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]
