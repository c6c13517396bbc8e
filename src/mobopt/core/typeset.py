"""Offline math typesetting for mobopt's HTML pages: the bundled KaTeX (``katex/``, MIT licence
kept beside it) inlined into a page, fonts as ``data:`` URIs, so a page renders its formulas
with no network and no other file.

A page marks display math as ``<div class="math display">\\[ ... \\]</div>`` and inline math as
``<span class="math">\\( ... \\)</span>`` (HTML-escaped TeX); :func:`katex_head` returns the
``<style>`` and ``<script>`` that typeset them when the page loads. A formula KaTeX cannot parse
stays visible as its source (``throwOnError: false``).
"""

from __future__ import annotations

import base64
import functools
import re
from pathlib import Path

__all__ = ["KATEX_DIR", "KATEX_VERSION", "katex_head"]

KATEX_DIR = Path(__file__).resolve().parent / "katex"
KATEX_VERSION = "0.19.1"

_RENDER = """
document.addEventListener("DOMContentLoaded",function(){if(window.renderMathInElement){
renderMathInElement(document.body,{delimiters:[{left:"\\\\[",right:"\\\\]",display:true},
{left:"\\\\(",right:"\\\\)",display:false}],throwOnError:false,ignoredClasses:["nomath"]});
document.body.setAttribute("data-math","typeset");}});
"""


def _font_uri(match: re.Match) -> str:
    path = KATEX_DIR / "fonts" / f"{match.group(1)}.woff2"
    data = base64.b64encode(path.read_bytes()).decode("ascii")
    return f'url(data:font/woff2;base64,{data}) format("woff2")'


@functools.lru_cache(maxsize=1)
def katex_head() -> str:
    """``<style>`` and ``<script>`` elements that typeset the page's math with the bundled
    KaTeX (about 0.7 MB: the script, the styles, the woff2 fonts)."""
    css = (KATEX_DIR / "katex.min.css").read_text(encoding="utf-8")
    # each font: the woff2 file inline, the woff / ttf fallbacks (not bundled) dropped
    css = re.sub(
        r'url\(fonts/(KaTeX_[A-Za-z0-9_-]+)\.woff2\) format\("woff2"\)'
        r'(?:,url\(fonts/[^)]+\.woff\) format\("woff"\))?'
        r'(?:,url\(fonts/[^)]+\.ttf\) format\("truetype"\))?',
        _font_uri,
        css,
    )
    js = (KATEX_DIR / "katex.min.js").read_text(encoding="utf-8")
    auto = (KATEX_DIR / "auto-render.min.js").read_text(encoding="utf-8")
    return (
        f"<!-- KaTeX {KATEX_VERSION}, MIT licence (c) Khan Academy and contributors -->\n"
        f"<style>{css}</style>\n<script>{js}</script>\n<script>{auto}</script>\n"
        f"<script>{_RENDER}</script>\n"
    )
