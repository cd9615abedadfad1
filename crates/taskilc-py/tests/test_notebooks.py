"""The notebooks of examples/notebooks, executed end to end as a newcomer would run them
(nbclient, a python3 kernel of this environment, each in its own folder): no error, no Rust
panic, the figures drawn, the error falling as each notebook says, the committed files stripped
of outputs; and notebook 01 exported to HTML (nbconvert) and opened in headless Chromium, the
player in its iframe drawing with no script error. Each notebook runs once per session (on two
cores: 01 and 02 about 2 s each, 03 6 s, 04 4 s; the Chromium check 2 s more; the file 15 s)."""

import json
import pathlib
import re
import shutil
import subprocess
import time

import pytest

nbformat = pytest.importorskip("nbformat")
nbclient = pytest.importorskip("nbclient")

REPO = pathlib.Path(__file__).resolve().parents[3]
FOLDER = REPO / "examples" / "notebooks"

# per notebook: how many "RMS error A m -> B m: R x lower" lines it prints, the least R each must
# show (the honest figure of each experiment: all fall more than tenfold), the figures it draws
# (SVG), and whether a Result's player is among its outputs
EXPECT = {
    "01-lissajous": {"lower": 10.0, "lines": 1, "figures": 2, "player": True},
    "02-your-own-arm": {"lower": 10.0, "lines": 1, "figures": 2, "player": True},
    "03-imperfect-world": {"lower": 10.0, "lines": 4, "figures": 2, "player": False},
    "04-sweep-and-bound-map": {"lower": None, "lines": 0, "figures": 1, "player": False},
}

LOWER = re.compile(r"RMS error (\S+) m -> (\S+) m: ([0-9.]+) x lower")

_executed = {}


def execute(name):
    """The notebook `name` executed (once per session), and the seconds it took."""
    if name not in _executed:
        nb = nbformat.read(FOLDER / f"{name}.ipynb", as_version=4)
        client = nbclient.NotebookClient(
            nb, timeout=120, kernel_name="python3", resources={"metadata": {"path": str(FOLDER)}}
        )
        started = time.monotonic()
        try:
            client.execute()
        except nbclient.exceptions.CellExecutionError as e:
            pytest.fail(f"{name}.ipynb: a cell failed:\n{e}")
        _executed[name] = (nb, time.monotonic() - started)
    return _executed[name]


def outputs(nb):
    return [out for cell in nb.cells if cell.cell_type == "code" for out in cell.get("outputs", [])]


def text_of(out):
    """Everything an output shows as text: a stream's text, a result's representations."""
    if out.output_type == "stream":
        return out.text
    if out.output_type == "error":
        return "\n".join([out.ename, out.evalue, *out.traceback])
    return "\n".join(
        v if isinstance(v, str) else json.dumps(v) for v in out.get("data", {}).values()
    )


def is_figure(out):
    data = out.get("data", {})
    return "image/svg+xml" in data or "<svg" in data.get("text/html", "")


def test_the_committed_notebooks_are_stripped():
    found = sorted(p.stem for p in FOLDER.glob("*.ipynb"))
    assert set(EXPECT) <= set(found), found
    for name in found:
        nb = nbformat.read(FOLDER / f"{name}.ipynb", as_version=4)
        nbformat.validate(nb)
        for cell in nb.cells:
            if cell.cell_type == "code":
                assert cell.outputs == [], f"{name}: a cell keeps its outputs"
                assert cell.execution_count is None, f"{name}: a cell keeps its execution count"


@pytest.mark.parametrize("name", list(EXPECT))
def test_the_notebook_runs_end_to_end(name):
    nb, seconds = execute(name)
    expect = EXPECT[name]
    outs = outputs(nb)
    errors = [text_of(o) for o in outs if o.output_type == "error"]
    assert not errors, f"{name}: {errors}"
    everything = "\n".join(text_of(o) for o in outs)
    for bad in ("panicked", "RUST_BACKTRACE", "Traceback"):
        assert bad not in everything, f"{name}: {bad!r} in its outputs"
    figures = sum(is_figure(o) for o in outs)
    assert figures >= expect["figures"], f"{name}: {figures} figures"
    lines = LOWER.findall(everything)
    assert len(lines) == expect["lines"], f"{name}: {lines}"
    for first, last, factor in lines:
        assert float(first) / float(last) == pytest.approx(float(factor), rel=0.01)
        assert float(factor) >= expect["lower"], f"{name}: {first} m -> {last} m"
    if name == "04-sweep-and-bound-map":
        # Appendix A's condition is sufficient: every case inside it converges
        inside = re.search(r"inside the bound: (\d+) of (\d+) cases converged", everything)
        assert inside and inside[1] == inside[2] and int(inside[2]) > 0, inside
        assert "spectral radius" in everything
    players = [o for o in outs if "<iframe" in o.get("data", {}).get("text/html", "")]
    if expect["player"]:
        assert players, f"{name}: no player's iframe in its outputs"
        assert "srcdoc=" in players[0].data["text/html"]
    assert seconds < 60, f"{name}: {seconds:.1f} s"
    print(f"{name}: {seconds:.1f} s")


def browser():
    for program in ("chromium", "chromium-browser", "google-chrome"):
        path = shutil.which(program)
        if path:
            return path
    return None


# copies what each player's iframe shows into attributes of the iframe in the top document,
# where --dump-dom sees them (srcdoc iframes are the page's own origin)
PROBE = """<script>
window.addEventListener("load", function () {
  setTimeout(function () {
    document.querySelectorAll("iframe").forEach(function (f) {
      var d = f.contentDocument;
      f.setAttribute("data-probe", d && d.body ? "ok" : "no document");
      if (!d || !d.body) { return; }
      f.setAttribute("data-probe-trial", d.body.dataset.trial || "");
      f.setAttribute("data-probe-t", d.body.dataset.t || "");
      var c = d.querySelector("canvas[data-digest]");
      f.setAttribute("data-probe-digest", c ? c.dataset.digest : "");
      var e = d.getElementById("taskilc-errors");
      f.setAttribute("data-probe-errors", e ? e.textContent : "");
    });
  }, 1500);
});
</script>
"""


def chromium(program, profile, *args):
    done = subprocess.run(
        [program, "--headless", "--no-sandbox", "--disable-gpu", "--allow-file-access-from-files",
         "--virtual-time-budget=4000", "--enable-logging=stderr", "--v=0",
         f"--user-data-dir={profile}", *args],
        capture_output=True, text=True, timeout=120,
    )
    assert done.returncode == 0, done.stderr
    console = [
        line for line in done.stderr.splitlines()
        if "CONSOLE" in line and ("Uncaught" in line or "Error" in line)
    ]
    assert not console, console
    return done.stdout


def attributes(dom, tag):
    """The attributes of each `tag` element in the dumped DOM."""
    return [
        dict(re.findall(r'([\w-]+)="([^"]*)"', m))
        for m in re.findall(rf"<{tag}\b([^>]*)>", dom)
    ]


def test_the_exported_notebook_renders_in_headless_chromium(tmp_path):
    program = browser()
    if program is None:
        pytest.skip("no Chromium (Debian: apt-get install chromium; the test then opens "
                    "notebook 01 exported to HTML and checks that its player draws)")
    nbconvert = pytest.importorskip("nbconvert")
    matplotlib_image = pytest.importorskip("matplotlib.image")
    nb, _ = execute("01-lissajous")
    html, _ = nbconvert.HTMLExporter().from_notebook_node(nb)
    assert "<iframe" in html
    page = tmp_path / "01-lissajous.html"
    page.write_text(html.replace("</body>", PROBE + "</body>", 1), encoding="utf-8")

    # one run: the DOM as the page leaves it after the probe, and a screenshot at a notebook's size
    shot = tmp_path / "01-lissajous.png"
    dom = chromium(program, tmp_path / "profile", f"--screenshot={shot}", "--window-size=1200,2400",
                   "--dump-dom", page.as_uri())
    frames = [
        {k: v for k, v in a.items() if k.startswith("data-probe")}
        for a in attributes(dom, "iframe") if "data-probe" in a
    ]
    assert frames, "the exported page has no player's iframe (or the probe did not run)"
    player = frames[0]
    assert player["data-probe"] == "ok", player
    assert player.get("data-probe-digest"), f"the player's canvas has no digest: {player}"
    assert player.get("data-probe-trial"), f"the player shows no trial: {player}"
    float(player["data-probe-t"])
    errors = player.get("data-probe-errors", "").strip()
    assert not errors, f"the player reported errors: {errors.splitlines()[:3]}"

    pixels = matplotlib_image.imread(str(shot))
    assert pixels.shape[0] >= 2000 and pixels.shape[1] >= 1000, pixels.shape
    assert pixels[..., :3].std() > 0.05, "the screenshot is blank"
