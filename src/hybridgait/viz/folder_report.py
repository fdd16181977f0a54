"""A self-contained HTML page for a folder of results: the output of ``hybridgait reproduce``
(its ``REPRODUCTION.md`` and figures) or of ``hybridgait sweep`` (its ``summary.json`` and maps).

The page needs no network: every image the folder's Markdown or maps refer to is embedded as a
``data:`` URI, and the style is inlined. Markdown is rendered with Python-Markdown (tables).
"""

import base64
import html
import json
import re
from pathlib import Path

import markdown

from .report import _resource

PAGE = """<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<title>{title}</title>
<style>
{style}
main img {{ max-width: 100%; }}
</style>
</head>
<body>
<main>
{body}
</main>
</body>
</html>
"""

IMAGE = re.compile(r"!\[([^\]]*)\]\(([^)\s]+)\)")


class NotAResultsFolder(ValueError):
    """A folder with neither a reproduction report nor a sweep summary."""


def _data_uri(path):
    kind = {".png": "image/png", ".svg": "image/svg+xml", ".gif": "image/gif"}.get(path.suffix.lower())
    if kind is None or not path.is_file():
        return None
    return f"data:{kind};base64," + base64.b64encode(path.read_bytes()).decode("ascii")


def _embed_images(text, folder):
    """Markdown image links to files of ``folder`` become data URIs (others are left alone)."""
    def replace(match):
        uri = _data_uri(folder / match.group(2))
        return f"![{match.group(1)}]({uri})" if uri else match.group(0)

    return IMAGE.sub(replace, text)


def _sweep_markdown(folder):
    summary = json.loads((folder / "summary.json").read_text())
    lines = [f"# Sweep `{summary['name']}`", "",
             f"{summary['rows']} of {summary['samples']} walkers, {summary['steps']} steps each.", "",
             "| status | walkers |", "|---|---|"]
    lines += [f"| {k} | {v} |" for k, v in summary.get("status", {}).items()]
    holding = summary.get("holding")
    if holding:
        lines += ["", f"## True slopes held (`{holding['slope_key']}`, walked all steps; longest contiguous range)",
                  "", f"| controller | {holding['parameter']} | range (deg) |", "|---|---|---|"]
        for panel, entries in holding["panels"].items():
            for e in entries:
                rng = "none" if not e["range"] else f"{e['range'][0]:g} to {e['range'][1]:g}"
                lines.append(f"| {panel} | x{e['at']:g} | {rng} |")
    lines += [""] + [f"![{p.stem}]({p.name})" for p in sorted(folder.glob("*.png"))]
    return "\n".join(lines)


def folder_report_html(folder):
    """The page of a ``reproduce`` or ``sweep`` output folder, as a string."""
    folder = Path(folder)
    if (folder / "REPRODUCTION.md").is_file():
        text, title = (folder / "REPRODUCTION.md").read_text(), "hybridgait: reproduction of the paper"
    elif (folder / "summary.json").is_file():
        text, title = _sweep_markdown(folder), f"hybridgait: sweep in {folder.name}"
    else:
        raise NotAResultsFolder(f"{folder}: neither REPRODUCTION.md (hybridgait reproduce) nor summary.json "
                                "(hybridgait sweep) is in this folder")
    body = markdown.markdown(_embed_images(text, folder), extensions=["tables"])
    return PAGE.format(title=html.escape(title), style=_resource("report.css"), body=body)


def write_folder_report(folder, out):
    out = Path(out)
    out.write_text(folder_report_html(folder), encoding="utf-8")
    return out
