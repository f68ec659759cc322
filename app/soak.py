"""python -m app.soak [--sessions 500] [--clients 8] [--requests 20] [--ttl 60] [--mode both]
                    [--checkpoint PATH] [--style-map PATH] [--nearest PATH]

The studio under load, on this machine only. Starts ``python -m app`` on 127.0.0.1 (a
child process, so that the memory read from /proc/PID/status is the server's alone), then

  mix       --clients clients at once, --requests requests each, in sessions of their own:
            live interpolation previews, random fonts and one few-shot generation per
            client, each with inputs of its own (λ, word, seed, reference letters) that the
            reply must show, and at the end the client's type tester must still set its
            own last font. Errors are counted; p50/p90 latency printed per endpoint.
  sessions  --sessions new sessions, each generating one font (--clients at a time), then
            a wait past the session TTL: the server's RSS before (after a warm-up), at its
            peak and after the sessions expired, with its session folders on disk.

Every loop ends by itself: a fixed count of requests, a timeout on each, a deadline on
each wait; the server is stopped at the end."""
from __future__ import annotations

import argparse
import os
import re
import shutil
import socket
import subprocess
import sys
import tempfile
import threading
import time
import urllib.request
from concurrent.futures import ThreadPoolExecutor
from html import unescape

import numpy as np
from gradio_client import Client

from model import DEFAULT_CHECKPOINT, DEFAULT_NEAREST, DEFAULT_STYLE_MAP, ROOT
from model.outline.charset import LETTERS

HOST = "127.0.0.1"
CALL_TIMEOUT_S = 600
START_TIMEOUT_S = 600


# ---------------------------------------------------------------------------- the server


def _free_port() -> int:
    with socket.socket() as s:
        s.bind((HOST, 0))
        return s.getsockname()[1]


class Server:
    """``python -m app`` in a child process on 127.0.0.1, its memory read from /proc."""

    def __init__(self, a, work: str):
        self.work = os.path.join(work, "downloads")
        self.port = _free_port()
        self.url = f"http://{HOST}:{self.port}/"
        self.log = open(os.path.join(work, "server.log"), "w")
        cmd = [sys.executable, "-m", "app", "--host", HOST, "--port", str(self.port), "--checkpoint", a.checkpoint,
               "--style-map", a.style_map, "--nearest", a.nearest, "--session-ttl", str(a.ttl),
               "--work-dir", self.work]
        self.proc = subprocess.Popen(cmd, cwd=ROOT, stdout=self.log, stderr=subprocess.STDOUT)

    def wait_up(self):
        end = time.time() + START_TIMEOUT_S
        while time.time() < end:
            if self.proc.poll() is not None:
                raise SystemExit(f"the server exited ({self.proc.returncode}); see {self.log.name}")
            try:
                with urllib.request.urlopen(self.url, timeout=5) as r:
                    if r.status == 200:
                        return
            except OSError:
                time.sleep(1)
        raise SystemExit(f"the server did not answer within {START_TIMEOUT_S} s")

    def memory(self, field: str = "VmRSS") -> float:
        """The server's resident memory in MB (VmHWM: its peak so far)."""
        with open(f"/proc/{self.proc.pid}/status") as f:
            for line in f:
                if line.startswith(field + ":"):
                    return int(line.split()[1]) / 1024
        return float("nan")

    def sessions_on_disk(self) -> int:
        return len(os.listdir(self.work)) if os.path.isdir(self.work) else 0

    def stop(self):
        self.proc.terminate()
        try:
            self.proc.wait(30)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait(30)
        self.log.close()


class Peak(threading.Thread):
    """Samples the server's RSS every ``every`` s until stopped: the highest seen."""

    def __init__(self, server: Server, every: float = 0.25):
        super().__init__(daemon=True)
        self.server, self.every, self.peak = server, every, 0.0
        self.done = threading.Event()

    def run(self):
        while not self.done.wait(self.every):
            self.peak = max(self.peak, self.server.memory())

    def stop(self) -> float:
        self.done.set()
        self.join()
        return max(self.peak, self.server.memory())


# ---------------------------------------------------------------------------- mode 1: the mix


def _choices(client: Client, elem_id: str) -> list:
    for comp in client.config["components"]:
        if comp.get("props", {}).get("elem_id") == elem_id:
            return [c[1] if isinstance(c, (list, tuple)) else c for c in comp["props"].get("choices", [])]
    return []


def _timed(log: list, endpoint: str, client: Client, *args):
    t0 = time.perf_counter()
    out = client.submit(*args, api_name=endpoint).result(timeout=CALL_TIMEOUT_S)
    log.append((endpoint, time.perf_counter() - t0))
    return out


def _refs_shown(grid: str) -> list:
    return [unescape(c) for c in re.findall(r'class="dvf-cell dvf-ref" data-char="([^"]*)"', grid)]


def _plan(k: int, chars: str) -> dict:
    """Client ``k``'s own word and reference letters, from the checkpoint's set ``chars``:
    the word a capital and a small letter, and one of the digits or marks where it draws
    them; the references letters (which every example font has)."""
    extra = chars[len(LETTERS):]
    word = LETTERS[k % 26] + LETTERS[26 + (k * 7 + 3) % 26] + (extra[k % len(extra)] if extra else "")
    refs = [LETTERS[k % 26], LETTERS[26 + k % 26]]
    return {"word": word, "refs": refs, "chars": chars}


def _one_request(k: int, i: int, c: Client, plan: dict, log: list) -> str | None:
    """Request ``i`` of client ``k``; → what is wrong with the reply, None when it is right."""
    word, text = plan["word"], plan["word"]
    if i == 0:  # the client's one few-shot generation, from reference letters of its own
        out = _timed(log, "/fewshot_example", c, plan["example"], plan["refs"], False, k, 4, text)
        plan["tester"] = out[6]
        want = [ch for ch in plan["chars"] if ch in plan["refs"]]
        return None if out[2].startswith("Generated") and _refs_shown(out[0]) == want else f"few-shot: {out[2]}"
    if i % 3 == 0:  # a random font of the client's own seed
        seed = 1000 * (k + 1) + i
        out = _timed(log, "/random_font", c, seed, 1.0, False, 4, text)
        plan["tester"] = out[6]
        return None if f"Random seed {seed} " in out[2] else f"random font: {out[2]}"
    t = plan["lambdas"].pop()  # a λ no other client uses
    html = _timed(log, "/interp_preview", c, plan["a"], plan["b"], t, word)
    shown = {unescape(c) for c in re.findall(r'data-char="([^"]*)"', html)}
    return None if f'data-t="{t:.3f}"' in html and shown == set(word) else f"preview at {t}: {html[:120]}"


def _client(k: int, url: str, requests: int, names: list, examples: list, lambdas: list, chars: str) -> tuple:
    """One client's session (``chars``: the checkpoint's set, as the page offers it):
    → (latencies [(endpoint, s)], problems [str])."""
    log, problems = [], []
    plan = dict(_plan(k, chars), example=examples[k % len(examples)], a=names[k % len(names)],
                b=names[-1 - k % len(names)], lambdas=lambdas, tester=None)
    try:
        c = Client(url, verbose=False)
        for i in range(requests):
            try:
                wrong = _one_request(k, i, c, plan, log)
            except Exception as e:  # noqa: BLE001 — counted, and the client goes on
                wrong = f"{type(e).__name__}: {e}"
            if wrong:
                problems.append(f"client {k} request {i}: {wrong}"[:300])
        if plan["tester"] is not None and c.predict(plan["word"], api_name="/typeset") != plan["tester"]:
            problems.append(f"client {k}: the type tester does not show the client's own last font")
    except Exception as e:  # noqa: BLE001
        problems.append(f"client {k}: {type(e).__name__}: {e}"[:300])
    return log, problems


def _percentiles(log: list) -> list:
    rows = []
    for endpoint in sorted({e for e, _ in log}):
        s = np.array([t for e, t in log if e == endpoint])
        rows.append(f"  {endpoint:18s} n={len(s):4d}  p50 {np.percentile(s, 50):7.2f} s  "
                    f"p90 {np.percentile(s, 90):7.2f} s  max {s.max():7.2f} s")
    return rows


def mix(server: Server, clients: int, requests: int) -> int:
    """Mode 1; → the number of errors."""
    probe = Client(server.url, verbose=False)
    names, examples = probe.predict("", api_name="/find_fonts"), _choices(probe, "example-font")
    chars = "".join(_choices(probe, "font-chars")) or LETTERS  # the reference choices: the checkpoint's set
    if len(names) < 2 or not examples:
        raise SystemExit("the studio offers no map fonts or no example fonts to soak with")
    steps = clients * requests + 2
    lambdas = [round((j + 1) / steps, 3) for j in range(steps - 1)]
    per_client = [[lambdas[j] for j in range(k, len(lambdas), clients)] for k in range(clients)]
    t0 = time.time()
    with ThreadPoolExecutor(clients) as pool:
        results = list(pool.map(lambda k: _client(k, server.url, requests, names, examples, per_client[k], chars),
                                range(clients)))
    log = [x for lg, _ in results for x in lg]
    problems = [p for _, ps in results for p in ps]
    print(f"mix: {clients} clients x {requests} requests in {time.time() - t0:.0f} s: {len(log)} answered, "
          f"{len(problems)} errors (failed calls or replies not matching their own inputs)")
    print("\n".join(_percentiles(log)))
    for p in problems[:10]:
        print("  error:", p)
    return len(problems)


# ---------------------------------------------------------------------------- mode 2: many sessions


def _sessions_worker(url: str, seeds: list, samples: int, log: list) -> list:
    problems = []
    c = Client(url, verbose=False)
    for seed in seeds:
        c.reset_session()  # a new session, as a new visitor
        try:
            out = _timed(log, "/random_font", c, seed, 1.0, False, samples, "Ab")
            if f"Random seed {seed} " not in out[2]:
                problems.append(f"session {seed}: {out[2]}"[:300])
        except Exception as e:  # noqa: BLE001
            problems.append(f"session {seed}: {type(e).__name__}: {e}"[:300])
    return problems


def _past_ttl(ttl: float) -> float:
    """Seconds after the last request by which the server has ended the sessions: the TTL,
    one round of its sweeper (``app.expiry``) and a margin."""
    return ttl + max(1.0, min(30.0, ttl / 4)) + 5


def _settle(server: Server, until: float, quiet_s: float = 10.0) -> float:
    """Wait until ``until``, then until the RSS stops falling (at most 60 s more); → the RSS."""
    while time.time() < until:
        time.sleep(1)
    last, end = server.memory(), time.time() + 60
    while time.time() < end:
        time.sleep(quiet_s)
        now = server.memory()
        if now >= last - 1:
            return now
        last = now
    return server.memory()


def sessions(server: Server, n: int, clients: int, ttl: float, samples: int) -> tuple:
    """Mode 2; → (errors, RSS growth in MB from before to after expiry)."""
    warm = Client(server.url, verbose=False)
    warm.predict(0, 1.0, False, samples, "Ab", api_name="/random_font")  # one-off allocations
    before = _settle(server, time.time() + _past_ttl(ttl))  # the warm-up's (and the mix's) sessions end
    print(f"sessions: RSS before {before:.0f} MB (warmed up, idle), {server.sessions_on_disk()} session folders")
    peak = Peak(server)
    peak.start()
    log, t0 = [], time.time()
    with ThreadPoolExecutor(clients) as pool:
        chunks = [list(range(1 + k, n + 1, clients)) for k in range(clients)]
        problems = [p for ps in pool.map(lambda s: _sessions_worker(server.url, s, samples, log), chunks) for p in ps]
    top, on_disk = peak.stop(), server.sessions_on_disk()
    print(f"sessions: {n} sessions generated in {time.time() - t0:.0f} s, {len(problems)} errors; "
          f"RSS at peak {top:.0f} MB; {on_disk} session folders at the end")
    print("\n".join(_percentiles(log)))
    after = _settle(server, time.time() + _past_ttl(ttl))
    print(f"sessions: RSS after expiry {after:.0f} MB ({after - before:+.0f} MB from before), "
          f"{server.sessions_on_disk()} session folders; server peak (VmHWM) {server.memory('VmHWM'):.0f} MB")
    for p in problems[:10]:
        print("  error:", p)
    return len(problems), after - before


# ---------------------------------------------------------------------------- the command


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="python -m app.soak", description="the studio under load, on 127.0.0.1")
    p.add_argument("--mode", choices=["mix", "sessions", "both"], default="both")
    p.add_argument("--sessions", type=int, default=500, help="sessions of mode 2, each generating once")
    p.add_argument("--clients", type=int, default=8, help="clients at once")
    p.add_argument("--requests", type=int, default=20, help="requests per client in mode 1")
    p.add_argument("--ttl", type=float, default=60.0, help="the server's --session-ttl (s)")
    p.add_argument("--samples", type=int, default=4, help="candidates per glyph of each generation")
    p.add_argument("--checkpoint", default=DEFAULT_CHECKPOINT)
    p.add_argument("--style-map", default=DEFAULT_STYLE_MAP)
    p.add_argument("--nearest", default=DEFAULT_NEAREST)
    return p


def main(argv=None) -> int:
    a = parser().parse_args(argv)
    if min(a.sessions, a.clients, a.requests, a.samples) < 1 or a.ttl < 2:
        raise SystemExit("--sessions, --clients, --requests and --samples must be at least 1, --ttl at least 2")
    work = tempfile.mkdtemp(prefix="dvf-soak-")
    server = Server(a, work)
    errors, growth = 0, 0.0
    try:
        server.wait_up()
        print(f"server pid {server.proc.pid} on {server.url}: RSS at start {server.memory():.0f} MB "
              f"(session TTL {a.ttl:g} s, {os.cpu_count()} cores)")
        if a.mode in ("mix", "both"):
            errors += mix(server, a.clients, a.requests)
        if a.mode in ("sessions", "both"):
            e, growth = sessions(server, a.sessions, a.clients, a.ttl, a.samples)
            errors += e
    finally:
        server.stop()
        shutil.rmtree(work, ignore_errors=True)
    print(f"total errors: {errors}" + (f"; RSS growth after expiry {growth:+.0f} MB" if a.mode != "mix" else ""))
    return 1 if errors else 0


if __name__ == "__main__":
    sys.exit(main())
