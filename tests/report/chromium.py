"""Headless Debian Chromium for the report tests: screenshots and an in-page check of links, images and overflow.

No browser-driver dependency: the page is opened with ``--dump-dom`` after a copy of it (beside the original, so
that relative links resolve the same) has a small script appended; the script writes its findings as JSON into
an attribute of ``<body>``, which the dumped DOM carries back. Screenshots use ``--screenshot``.
"""

from __future__ import annotations

import html
import json
import os
import re
import shutil
import subprocess
import tempfile
from pathlib import Path
from urllib.parse import unquote, urlsplit

CHROMIUM = "/usr/bin/chromium"
FLAGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--hide-scrollbars",
    "--allow-file-access-from-files",
    "--virtual-time-budget=15000",
]

# Run on load: every image decoded?, every link and id, text nodes outside the viewport (not inside a scroll box).
CHECK_JS = r"""
<script>
window.addEventListener('load', function () {
  var W = document.documentElement.clientWidth;
  var res = {width: W, scrollWidth: document.documentElement.scrollWidth, images: [], links: [], ids: [], overflow: [],
             text: document.body.innerText, all_text: document.body.textContent};
  Array.prototype.forEach.call(document.images, function (img) {
    res.images.push({src: img.getAttribute('src').slice(0, 60), ok: img.complete && img.naturalWidth > 0,
                     naturalWidth: img.naturalWidth, naturalHeight: img.naturalHeight});
  });
  document.querySelectorAll('a[href]').forEach(function (a) { res.links.push(a.getAttribute('href')); });
  document.querySelectorAll('[id]').forEach(function (e) { res.ids.push(e.id); });
  function scrollBox(el) {
    for (var e = el; e && e !== document.body && e !== document.documentElement; e = e.parentElement) {
      var ox = getComputedStyle(e).overflowX;
      if (ox === 'auto' || ox === 'scroll' || ox === 'hidden') return e;
    }
    return null;
  }
  var walker = document.createTreeWalker(document.body, NodeFilter.SHOW_TEXT);
  while (walker.nextNode()) {
    var n = walker.currentNode;
    if (!n.textContent.trim() || !n.parentElement) continue;
    var box = scrollBox(n.parentElement);
    var limit = W;
    if (box) { var r0 = box.getBoundingClientRect(); if (r0.right <= W + 1) continue; limit = W; }
    var range = document.createRange(); range.selectNodeContents(n);
    var rects = range.getClientRects();
    for (var i = 0; i < rects.length; i++) {
      if (rects[i].width > 0 && (rects[i].right > limit + 1 || rects[i].left < -1)) {
        res.overflow.push({text: n.textContent.trim().slice(0, 80), right: rects[i].right, tag: n.parentElement.tagName});
        break;
      }
    }
  }
  document.body.setAttribute('data-check', JSON.stringify(res));
});
</script>
"""


def available() -> bool:
    return os.access(CHROMIUM, os.X_OK)


def _run(args: list[str], timeout: float = 120.0) -> subprocess.CompletedProcess:
    with tempfile.TemporaryDirectory(prefix="chromium-profile-") as profile:
        cmd = [CHROMIUM, *FLAGS, f"--user-data-dir={profile}", *args]
        return subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)


# headless --screenshot paints from the top of the page: to show a section, hide everything before it
SHOW_FROM_JS = """<script>window.addEventListener('DOMContentLoaded', function () {
  var el = document.getElementById('%s');
  for (; el && el !== document.body; el = el.parentElement)
    for (var s = el.previousElementSibling; s; s = s.previousElementSibling) s.style.display = 'none';
});</script>"""


def screenshot(page: Path, png: Path, width: int = 1280, height: int = 1600, fragment: str = "") -> Path:
    """Screenshot of ``page`` at ``width`` x ``height`` CSS pixels, from the element ``#fragment`` if given."""
    page = page.resolve()
    png.parent.mkdir(parents=True, exist_ok=True)
    target = page
    if fragment:
        target = page.with_name(f".shot-{fragment}-{page.name}")
        target.write_text(page.read_text().replace("</head>", SHOW_FROM_JS % fragment + "</head>", 1))
    if png.exists():
        png.unlink()
    try:
        proc = _run([f"--window-size={width},{height}", f"--screenshot={png}", target.as_uri()])
    finally:
        if target != page:
            target.unlink()
    if not png.exists():
        raise RuntimeError(f"chromium wrote no screenshot of {page}: {proc.stderr[-2000:]}")
    return png


def check_page(page: Path, width: int = 1280, height: int = 1000) -> dict:
    """Render ``page`` at ``width`` and return the in-page findings plus ``broken_links`` (resolved here)."""
    page = page.resolve()
    probe = page.with_name(f".check-{page.name}")
    text = page.read_text()
    probe.write_text(text.replace("</body>", CHECK_JS + "</body>") if "</body>" in text else text + CHECK_JS)
    try:
        proc = _run([f"--window-size={width},{height}", "--dump-dom", probe.as_uri()])
    finally:
        probe.unlink()
    m = re.search(r'<body[^>]*\sdata-check="([^"]*)"', proc.stdout)
    if not m:
        raise RuntimeError(f"chromium returned no check result for {page}: {proc.stderr[-2000:]}")
    res = json.loads(html.unescape(m.group(1)))
    ids = set(res["ids"])
    broken = []
    for href in res["links"]:
        parts = urlsplit(href)
        if parts.scheme and parts.scheme != "file":
            broken.append(f"{href} (external link: the report must be offline)")
            continue
        if not parts.path:
            if parts.fragment and parts.fragment not in ids:
                broken.append(f"{href} (no element with this id)")
            continue
        target = (page.parent / unquote(parts.path)).resolve()
        if not target.exists():
            broken.append(f"{href} (no file {target})")
        elif parts.fragment and target.suffix == ".html":
            if f'id="{parts.fragment}"' not in target.read_text():
                broken.append(f"{href} (no id {parts.fragment} in {target.name})")
    res["broken_links"] = broken
    return res


def copy_for_viewing(png: Path, folder: Path) -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    return Path(shutil.copy2(png, folder / png.name))
