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


# Points of the style map with no other within ``gap`` px (a click on one cannot be taken by a
# neighbour), at most ``n`` of them spread over the map: their page position, font name and map
# index as Plotly holds them. Called as page.evaluate(LONELY_POINTS, {"n": 8, "gap": 14}).
LONELY_POINTS = """({n, gap}) => {
  const gd = document.querySelector('#style-map .dvf-map-plot');
  const pts = [];
  gd.querySelectorAll('.scatterlayer .trace').forEach((tr, t) => {
    tr.querySelectorAll('.point').forEach((el, i) => {
      const r = el.getBoundingClientRect();
      if (gd.data[t].customdata && gd.data[t].customdata[i] >= 0)
        pts.push({t, i, x: r.x + r.width / 2, y: r.y + r.height / 2});
    });
  });
  const cell = gap, grid = new Map();
  for (const p of pts) {
    const k = Math.floor(p.x / cell) + ',' + Math.floor(p.y / cell);
    if (!grid.has(k)) grid.set(k, []);
    grid.get(k).push(p);
  }
  const alone = (p) => {
    const gx = Math.floor(p.x / cell), gy = Math.floor(p.y / cell);
    for (let dx = -1; dx <= 1; dx++) for (let dy = -1; dy <= 1; dy++)
      for (const q of grid.get((gx + dx) + ',' + (gy + dy)) || [])
        if (q !== p && Math.hypot(q.x - p.x, q.y - p.y) <= cell) return false;
    return true;
  };
  const found = pts.filter(alone);
  const step = Math.max(1, Math.floor(found.length / n));
  return found.filter((_, k) => k % step === 0).slice(0, n).map(
    p => ({x: p.x, y: p.y, name: gd.data[p.t].text[p.i], index: gd.data[p.t].customdata[p.i]}));
}"""
