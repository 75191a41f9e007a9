"""Open an HTML report in headless Chromium: every figure decoded, no console message, a screenshot.

Usage (CI, from the repository root)::

    python -m ridequal.report.browser_check REPORT.html --expect-figures N --screenshot SHOT.png

Exit 0 when the page loaded, every ``<img>`` decoded (``complete`` and ``naturalWidth > 0``), at least
``--expect-figures`` images are present, the page makes no external reference and Chromium printed no
console message (a report has no script, so any console line — e.g. a Content-Security-Policy violation
for an external request — is an error); exit 1 otherwise, with the reason on stderr; exit 2 when Chromium
is missing. ``--json`` prints the result as one JSON object.

How: the report is copied to a temporary folder with a small script added before ``</body>`` that, on
``load``, writes the image counts into a ``<pre id="ridequal-check">``; Chromium is run with
``--dump-dom`` (and ``--virtual-time-budget`` so the load handler has run) and the DOM is parsed.
Console output is captured with ``--enable-logging=stderr --v=0`` (lines containing ``CONSOLE``). A
second Chromium run takes the screenshot of the unmodified report. Each run uses a new profile folder
(``--user-data-dir``) and resolves no host names (``--host-resolver-rules``), so nothing leaves the
machine.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

CHROMIUM = "/usr/bin/chromium"
FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync",
         "--host-resolver-rules=MAP * ~NOTFOUND", "--hide-scrollbars"]

_MARK = "ridequal-check"
_SCRIPT = ("<script>window.addEventListener('load',function(){var im=Array.from(document.images);"
           "var d=document.createElement('pre');d.id='" + _MARK + "';d.textContent=JSON.stringify({images:"
           "im.length,loaded:im.filter(function(i){return i.complete&&i.naturalWidth>0}).length,"
           "widths:im.map(function(i){return i.naturalWidth}),title:document.title});"
           "document.body.appendChild(d);});</script>")


def find_chromium() -> str | None:
    """Path of the Chromium binary (``$RIDEQUAL_CHROMIUM``, /usr/bin/chromium, or on PATH)."""
    env = os.environ.get("RIDEQUAL_CHROMIUM")
    for cand in (env, CHROMIUM, shutil.which("chromium"), shutil.which("chromium-browser")):
        if cand and Path(cand).exists():
            return cand
    return None


def _run(chromium: str, args: list[str], timeout: float) -> subprocess.CompletedProcess:
    with tempfile.TemporaryDirectory(prefix="ridequal-chromium-") as prof:
        cmd = [chromium, *FLAGS, f"--user-data-dir={prof}", *args]
        return subprocess.run(cmd, capture_output=True, text=True, timeout=timeout,
                              stdin=subprocess.DEVNULL)


def check_report(report: str | os.PathLike, *, expect_figures: int = 1, screenshot: str | os.PathLike | None = None,
                 chromium: str | None = None, timeout: float = 90.0, window: str = "1200,3000") -> dict:
    """Open ``report`` in headless Chromium and check it.

    Parameters
    ----------
    report : path-like
        The HTML file.
    expect_figures : int
        Minimum number of ``<img>`` elements expected.
    screenshot : path-like, optional
        Where to write a PNG screenshot of the page.
    chromium : str, optional
        Chromium binary; found by :func:`find_chromium` by default.
    timeout : float
        Per Chromium run [s].
    window : str
        Window size ``"width,height"`` [px] of the screenshot.

    Returns
    -------
    dict
        ``ok`` (bool), ``images``, ``loaded``, ``console`` (list of console lines), ``external``
        (external references found in the text), ``problems`` (list of str), ``screenshot``.
    """
    from ridequal.report.html import external_references

    report = Path(report).resolve()
    chromium = chromium or find_chromium()
    if chromium is None:
        raise FileNotFoundError("Chromium not found (install the Debian package 'chromium')")
    text = report.read_text(encoding="utf-8")
    problems: list[str] = []
    external = external_references(text)
    if external:
        problems.append(f"external references: {external[:5]}")
    with tempfile.TemporaryDirectory(prefix="ridequal-check-") as tmp:
        probe = Path(tmp) / "probe.html"
        # allow only the probe script (the report itself has no script and forbids them)
        probe_text = text.replace("default-src 'none';", "default-src 'none'; script-src 'unsafe-inline';", 1)
        idx = probe_text.rfind("</body>")
        probe_text = (probe_text[:idx] + _SCRIPT + probe_text[idx:]) if idx >= 0 else probe_text + _SCRIPT
        probe.write_text(probe_text, encoding="utf-8")
        res = _run(chromium, ["--enable-logging=stderr", "--v=0", "--virtual-time-budget=10000",
                              "--dump-dom", probe.as_uri()], timeout)
    console = [ln.strip() for ln in res.stderr.splitlines() if "CONSOLE" in ln]
    if console:
        problems.append(f"{len(console)} console message(s): {console[0][:300]}")
    m = re.search(r'<pre id="' + _MARK + r'">(.*?)</pre>', res.stdout, flags=re.S)
    images = loaded = 0
    if not m:
        problems.append(f"the page did not finish loading (Chromium exit {res.returncode})")
    else:
        import html as _h

        info = json.loads(_h.unescape(m.group(1)))
        images, loaded = int(info["images"]), int(info["loaded"])
        if loaded < images:
            problems.append(f"{images - loaded} of {images} images did not decode")
        if images < expect_figures:
            problems.append(f"{images} images found, expected at least {expect_figures}")
    shot = None
    if screenshot is not None:
        shot = Path(screenshot).resolve()
        shot.parent.mkdir(parents=True, exist_ok=True)
        res2 = _run(chromium, [f"--screenshot={shot}", f"--window-size={window}", report.as_uri()], timeout)
        if not shot.exists() or shot.stat().st_size == 0:
            problems.append(f"no screenshot written (Chromium exit {res2.returncode})")
    return {"ok": not problems, "report": str(report), "images": images, "loaded": loaded,
            "console": console, "external": external, "problems": problems,
            "screenshot": None if shot is None else str(shot)}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m ridequal.report.browser_check",
                                 description="Check an HTML report in headless Chromium.",
                                 epilog="Example: python -m ridequal.report.browser_check "
                                        "ridequal-out/sample-85kmh/report.html --expect-figures 8 "
                                        "--screenshot ci-artifacts/report.png")
    ap.add_argument("report")
    ap.add_argument("--expect-figures", type=int, default=1)
    ap.add_argument("--screenshot", default=None)
    ap.add_argument("--chromium", default=None)
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args(argv)
    try:
        res = check_report(a.report, expect_figures=a.expect_figures, screenshot=a.screenshot, chromium=a.chromium)
    except FileNotFoundError as e:
        print(f"Error: {e}", file=sys.stderr)
        return 2
    if a.json:
        print(json.dumps(res))
    else:
        print(f"{res['report']}: {res['loaded']}/{res['images']} images decoded, "
              f"{len(res['console'])} console messages" + (f", screenshot {res['screenshot']}" if res["screenshot"] else ""),
              file=sys.stderr)
    for p in res["problems"]:
        print(f"Error: {p}", file=sys.stderr)
    return 0 if res["ok"] else 1


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
