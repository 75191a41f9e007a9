"""The report renders in a real browser (headless Chromium): every figure decodes, no console message.

The check itself is checked against pages with a known defect: an undecodable image, an external image
(blocked by the report's Content-Security-Policy, which Chromium reports on the console). Skipped when
Chromium is not installed (CI installs the Debian package ``chromium``).
"""

import base64

import pytest

from ridequal.report import figures as F
from ridequal.report.browser_check import check_report, find_chromium, main
from ridequal.report.html import write_report

pytestmark = pytest.mark.skipif(find_chromium() is None, reason="Chromium not installed")


def _doc(pngs):
    return {"title": "browser check", "passed": True,
            "sections": [{"title": "Figures", "figures": [{"name": f"f{i}", "caption": "c", "png": p}
                                                          for i, p in enumerate(pngs)]}]}


def _png():
    fig = F._new_figure(3, 2)
    fig.add_subplot(1, 1, 1).plot([0, 1], [0, 1])
    return F.figure_png(fig)


def test_good_report_passes_with_screenshot(tmp_path):
    rep = write_report(tmp_path / "r.html", _doc([_png(), _png()]))
    shot = tmp_path / "shot.png"
    res = check_report(rep, expect_figures=2, screenshot=shot)
    assert res["problems"] == []
    assert res["ok"] and res["images"] == 2 and res["loaded"] == 2 and res["console"] == []
    assert shot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert main([str(rep), "--expect-figures", "3"]) == 1  # fewer figures than expected: the CI command fails


def test_broken_and_external_images_are_caught(tmp_path):
    broken = base64.b64decode(base64.b64encode(b"\x89PNG\r\n\x1a\nnot really a png"))
    rep = write_report(tmp_path / "broken.html", _doc([_png(), broken]))
    res = check_report(rep, expect_figures=2)
    assert not res["ok"] and res["images"] == 2 and res["loaded"] == 1
    text = rep.read_text(encoding="utf-8").replace("</body>", '<img src="https://example.invalid/x.png"></body>')
    ext = tmp_path / "external.html"
    ext.write_text(text, encoding="utf-8")
    res = check_report(ext, expect_figures=2)
    assert not res["ok"]
    assert res["external"] == ["https://example.invalid/x.png"]
    assert any("Content Security Policy" in c for c in res["console"])  # blocked, and reported
