"""Reports of results folders (reproduce, sweep): one self-contained page with every image
embedded, and clean refusals."""

import re

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from hybridgait.cli import main  # noqa: E402
from hybridgait.viz.folder_report import folder_report_html  # noqa: E402


def _png(path):
    fig, ax = plt.subplots(figsize=(2, 1))
    ax.plot([0, 1], [1, 0])
    fig.savefig(path)
    plt.close(fig)


def _external_loads(page):
    return re.findall(r'(?:src|href)="(?!data:)[^"]*\.(?:png|svg|js|css)"', page) + \
        re.findall(r'(?:src|href)="https?://', page)


def test_reproduction_folder_page_embeds_its_figures(tmp_path):
    (tmp_path / "figures").mkdir()
    _png(tmp_path / "figures" / "fig2.png")
    (tmp_path / "REPRODUCTION.md").write_text(
        "# Reproduction\n\n| claim | paper | ours |\n|---|---|---|\n| lambda_max | 26.7 deg | 26.74 deg |\n\n"
        "![fig2](figures/fig2.png)\n")
    page = folder_report_html(tmp_path)
    assert "<table>" in page and "<td>26.74 deg</td>" in page
    assert page.count("data:image/png;base64,") == 1
    assert not _external_loads(page)


def test_sweep_folder_page_from_a_real_sweep(tmp_path):
    out = tmp_path / "tiny"
    assert main(["sweep", "tiny", "--out", str(out), "--workers", "1", "--no-progress"]) == 0
    page_path = tmp_path / "tiny.html"
    assert main(["report", str(out), "--out", str(page_path)]) == 0
    page = page_path.read_text()
    assert "Sweep <code>tiny</code>" in page
    assert page.count("data:image/png;base64,") == len(list(out.glob("*.png"))) > 0
    assert not _external_loads(page)


def test_folder_without_results_is_refused(tmp_path, capsys):
    assert main(["report", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert "REPRODUCTION.md" in err and "Traceback" not in err
    assert main(["report", str(tmp_path), "--set", "terrain.slope_deg=3"]) == 2
