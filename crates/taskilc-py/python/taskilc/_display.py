"""The notebook displays (`_repr_html_`) of the module's objects: plain HTML with a scoped
style, no script of its own and nothing fetched from the network, so it reads the same in
JupyterLab, the classic Notebook, VS Code and an exported HTML file. A run's animated player
is the page `taskilc run` writes as animation.html, inside an `<iframe srcdoc>` so that its
script and style stay its own."""

from __future__ import annotations

import html
import math
from typing import Any, Dict, Iterable, List, Optional, Sequence

STYLE = """<style>
.taskilc-repr{font-family:system-ui,-apple-system,"Segoe UI",Roboto,sans-serif;font-size:13px;
line-height:1.45;color:inherit;max-width:100%}
.taskilc-repr h4{margin:2px 0 4px;font-size:14px}
.taskilc-repr .taskilc-sub{opacity:.75}
.taskilc-repr table{border-collapse:collapse;margin:4px 0 8px}
.taskilc-repr th,.taskilc-repr td{padding:2px 10px 2px 0;border-bottom:1px solid rgba(128,128,128,.25);
text-align:right;font-variant-numeric:tabular-nums;vertical-align:top}
.taskilc-repr th{font-weight:600}
.taskilc-repr td.taskilc-l,.taskilc-repr th.taskilc-l{text-align:left}
.taskilc-repr .taskilc-ok{color:#1a7f37;font-weight:600}
.taskilc-repr .taskilc-bad{color:#c62828;font-weight:600}
.taskilc-repr .taskilc-warn{color:#9a6700}
.taskilc-repr .taskilc-mark{font-size:11px;padding:0 5px;border-radius:7px;
border:1px solid rgba(128,128,128,.5);white-space:nowrap}
.taskilc-repr summary{cursor:pointer;margin:4px 0}
.taskilc-repr iframe{width:100%;border:1px solid rgba(128,128,128,.35);border-radius:4px}
.taskilc-repr code{font-size:12px}
</style>"""


def esc(x: Any) -> str:
    return html.escape(str(x), quote=True)


def num(x: Any, digits: int = 4) -> str:
    """A number as a person reads it: 4 significant digits, exponent where it helps."""
    if x is None:
        return ""
    if isinstance(x, bool):
        return str(x).lower()
    if isinstance(x, int):
        return str(x)
    try:
        x = float(x)
    except (TypeError, ValueError):
        return esc(x)
    if math.isnan(x):
        return "NaN"
    if math.isinf(x):
        return "∞" if x > 0 else "−∞"
    if x == 0:
        return "0"
    if 1e-3 <= abs(x) < 1e5:
        return f"{x:.{digits}g}"
    return f"{x:.{digits - 1}e}"


def vector(v: Iterable[Any], digits: int = 4) -> str:
    return "[" + ", ".join(num(x, digits) for x in v) + "]"


def table(head: Sequence[str], rows: Iterable[Sequence[Any]], left: int = 1) -> str:
    """An HTML table; the first `left` columns left-aligned; cells are HTML already."""
    cls = lambda i: ' class="taskilc-l"' if i < left else ""  # noqa: E731
    out = ["<table><thead><tr>"]
    out += [f"<th{cls(i)}>{h}</th>" for i, h in enumerate(head)]
    out.append("</tr></thead><tbody>")
    for row in rows:
        out.append("<tr>" + "".join(f"<td{cls(i)}>{c}</td>" for i, c in enumerate(row)) + "</tr>")
    out.append("</tbody></table>")
    return "".join(out)


def box(*parts: str) -> str:
    return STYLE + '<div class="taskilc-repr">' + "".join(parts) + "</div>"


def verdict_span(ok: Optional[bool], text: str) -> str:
    cls = {True: "taskilc-ok", False: "taskilc-bad"}.get(ok, "taskilc-warn")  # type: ignore[arg-type]
    return f'<span class="{cls}">{esc(text)}</span>'


def warnings_list(warnings: Sequence[str]) -> str:
    if not warnings:
        return ""
    items = "".join(f"<li>{esc(w)}</li>" for w in warnings)
    return f'<div class="taskilc-warn">warnings:<ul style="margin:2px 0">{items}</ul></div>'


def iframe(page: str, height: int, title: str) -> str:
    """`page` (a whole HTML document) in an iframe of its own: its scripts run there, its
    style stays there, and it needs nothing but itself."""
    return (
        f'<iframe class="taskilc-player" title="{esc(title)}" srcdoc="{esc(page)}" '
        f'style="height:{height}px" loading="eager"></iframe>'
    )


# ---------------------------------------------------------------- runs

#: per-trial columns of a run's table: (metric key, heading)
TRIAL_COLUMNS = [
    ("rms_error_m", "RMS error (m)"),
    ("max_error_m", "max error (m)"),
    ("final_error_m", "final error (m)"),
    ("rms_force_error_n", "RMS force error (N)"),
]


def _trial_rows(metrics: List[Dict[str, Any]], columns: List[tuple]) -> List[List[str]]:
    first = metrics[0].get("rms_error_m") if metrics else None
    rows = []
    for m in metrics:
        cells = [str(m.get("trial", ""))]
        cells += [num(m.get(k)) for k, _ in columns]
        e = m.get("rms_error_m")
        cells.append(num(first / e, 3) + "×" if first and e else "")
        rows.append(cells)
    return rows


def result_html(r: Any) -> str:
    s = r.summary
    metrics: List[Dict[str, Any]] = list(r.metrics)
    planned = s.get("parameters", {}).get("learning.trials")
    name, desc = s.get("experiment", ""), s.get("description", "")
    parts = [f"<h4>taskilc.Result: {esc(name)}</h4>"]
    if desc:
        parts.append(f'<div class="taskilc-sub">{esc(desc)}</div>')
    v = s.get("verdict")
    if v:
        parts.append(f"<div>verdict: {verdict_span(v.get('converged'), v.get('text', ''))}</div>")
    elif metrics:
        a, b = metrics[0].get("rms_error_m"), metrics[-1].get("rms_error_m")
        fall = f" ({num(a / b, 3)}× lower)" if a and b else ""
        parts.append(
            f"<div>RMS endpoint error {num(a)} m at trial 1 → {num(b)} m at trial "
            f"{metrics[-1].get('trial')}{fall}</div>"
        )
    parts.append(
        f'<div class="taskilc-sub">{len(metrics)} trials, {num(r.compute_s, 3)} s of compute; '
        f"{len(r)} trial records kept</div>"
    )
    if isinstance(planned, (int, float)) and len(metrics) < planned and "stopped" not in s:
        parts.append(
            f'<div class="taskilc-warn">interrupted: {len(metrics)} of {int(planned)} '
            "trials ran</div>"
        )
    stop = s.get("stopped")
    if stop:
        parts.append(f'<div class="taskilc-bad">stopped: {esc(stop.get("message", stop))}</div>')
    parts.append(warnings_list(s.get("warnings", [])))
    columns = [c for c in TRIAL_COLUMNS if any(m.get(c[0]) is not None for m in metrics)]
    head = ["trial"] + [h for _, h in columns] + ["trial 1 / this"]
    rows = _trial_rows(metrics, columns)
    opened = " open" if len(rows) <= 12 else ""
    parts.append(
        f"<details{opened}><summary>per-trial table ({len(rows)} trials)</summary>"
        + table(head, rows)
        + "</details>"
    )
    if len(r):
        try:
            page = r.player_html()
        except Exception as e:  # a player that cannot be drawn must not hide the rest
            parts.append(f'<div class="taskilc-warn">no player: {esc(e)}</div>')
        else:
            parts.append(iframe(page, 760, f"{name}: the animated player"))
    else:
        parts.append(
            '<div class="taskilc-sub">no trial records kept, so no player: run with '
            "<code>records=\"all\"</code> (or <code>\"first,last\"</code>)</div>"
        )
    parts.append(
        '<div class="taskilc-sub">figures: '
        + ", ".join(f"<code>result.figure({esc(repr(f))})</code>" for f in r.figures)
        + "; the table: <code>result.to_pandas()</code></div>"
    )
    return box(*parts)


def _polyline(xs: Any, ys: Any, frame: Dict[str, Any], color: str, dash: str = "") -> str:
    """Points (xs, ys) in the SVG frame `frame` (its data box, size, padding, scales)."""
    x0, y0, h, pad = frame["x0"], frame["y0"], frame["h"], frame["pad"]
    sx, sy = frame["sx"], frame["sy"]
    pts = " ".join(
        f"{pad + (x - x0) * sx:.1f},{h - pad - (y - y0) * sy:.1f}" for x, y in zip(xs, ys)
    )
    d = f' stroke-dasharray="{dash}"' if dash else ""
    return f'<polyline fill="none" stroke="{color}" stroke-width="1.5"{d} points="{pts}"/>'


def trial_svg(t: Any, width: int = 320, height: int = 240) -> str:
    """The trial's endpoint path (solid) against the desired one (dashed): the first two task
    coordinates, equal scales; a one-coordinate task against time."""
    import numpy as np

    x, xd = np.asarray(t.x), np.asarray(t.x_d)
    step = max(1, len(x) // 600)
    x, xd = x[::step], xd[::step]
    if x.shape[1] >= 2:
        ax, ay, bx, by = x[:, 0], x[:, 1], xd[:, 0], xd[:, 1]
        equal = True
        labels = (t.task[0], t.task[1])
    else:
        tt = np.asarray(t.t)[::step]
        ax, ay, bx, by = tt, x[:, 0], tt, xd[:, 0]
        equal = False
        labels = ("t", t.task[0])
    lo_x, hi_x = float(min(ax.min(), bx.min())), float(max(ax.max(), bx.max()))
    lo_y, hi_y = float(min(ay.min(), by.min())), float(max(ay.max(), by.max()))
    pad = 14
    sx = (width - 2 * pad) / ((hi_x - lo_x) or 1.0)
    sy = (height - 2 * pad) / ((hi_y - lo_y) or 1.0)
    if equal:
        sx = sy = min(sx, sy)
    geometry = {"x0": lo_x, "y0": lo_y, "h": height, "pad": pad, "sx": sx, "sy": sy}
    return (
        f'<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height}" '
        f'viewBox="0 0 {width} {height}" role="img" aria-label="trial path">'
        + _polyline(bx, by, geometry, "#888", "4 3")
        + _polyline(ax, ay, geometry, "#1565c0")
        + f'<text x="{width - 4}" y="{height - 3}" font-size="10" text-anchor="end" '
        f'fill="currentColor">{esc(labels[0])} →</text>'
        f'<text x="3" y="10" font-size="10" fill="currentColor">↑ {esc(labels[1])}</text>'
        "</svg>"
    )


def trial_html(t: Any) -> str:
    m = t.metrics
    rows = [[esc(k), num(v)] for k, v in m.items() if not isinstance(v, (dict, list))]
    parts = [
        f"<h4>taskilc.Trial {t.trial}</h4>",
        f'<div class="taskilc-sub">{len(t)} samples; task {esc(", ".join(t.task))}; '
        "blue: the endpoint, dashed grey: desired</div>",
        '<div style="display:flex;gap:16px;flex-wrap:wrap;align-items:flex-start">',
        trial_svg(t),
        table(["metric", "value"], rows),
        "</div>",
    ]
    return box(*parts)


# ---------------------------------------------------------------- experiments

ORIGINS = {
    "": ("", ""),
    "derived": ("derived", "computed from other parameters"),
    "reconstructed": ("reconstructed", "a value the paper's tables lost, reconstructed"),
    "override": ("override", "set by with_params or --set"),
}


def experiment_html(e: Any) -> str:
    parts = [f"<h4>taskilc.Experiment: {esc(e.name)}</h4>"]
    if e.description:
        parts.append(f'<div class="taskilc-sub">{esc(e.description)}</div>')
    robot = e.robot
    parts.append(
        f"<div>from {esc(e.source)}; robot {esc(robot.name)} ({robot.dof} joints, task "
        f"{esc(', '.join(robot.task))}); {e.trials} trials of {num(e.duration)} s "
        f"({e.samples} samples, dt {num(e.dt)} s)</div>"
    )
    if e.overrides:
        parts.append(
            "<div>overrides: " + ", ".join(f"<code>{esc(o)}</code>" for o in e.overrides) + "</div>"
        )
    parts.append(warnings_list(e.warnings))
    rows = []
    section = None
    for p in e.parameters:
        path = p["path"]
        head = path.split(".", 1)[0]
        if head != section:
            section = head
            rows.append([f"<b>[{esc(head)}]</b>", "", ""])
        mark, why = ORIGINS.get(p["origin"], (p["origin"], ""))
        badge = f'<span class="taskilc-mark" title="{esc(why)}">{esc(mark)}</span>' if mark else ""
        rows.append([f"<code>{esc(path)}</code>", f"<code>{esc(p['value'])}</code>", badge])
    marks = "; ".join(f"<i>{m}</i>: {w}" for m, w in ORIGINS.values() if m)
    parts.append(
        f"<details{' open' if len(rows) <= 40 else ''}><summary>parameters "
        f"({len(e.parameters)})</summary>"
        + table(["path", "value", "origin"], rows, left=3)
        + f'<div class="taskilc-sub">{marks}; unmarked: as the file gives it</div></details>'
    )
    return box(*parts)


# ---------------------------------------------------------------- robots

def matrix(rows: Any) -> str:
    """A matrix as a table with its rows and columns numbered from 1."""
    head = [""] + [str(j + 1) for j in range(len(rows[0]))]
    return table(head, [[str(i + 1)] + [num(x) for x in row] for i, row in enumerate(rows)])


def robot_html(rb: Any) -> str:
    import numpy as np

    chain = rb.chain()
    q0 = np.asarray(rb.q0)
    parts = [
        f"<h4>taskilc.Robot: {esc(rb.name)}</h4>",
        f"<div>{rb.dof} revolute joints, task {esc(', '.join(rb.task))}, "
        f"total mass {num(rb.total_mass)} kg; tool {vector(chain['tool_m'])} m in the last "
        f"link's frame; gravity {vector(chain['gravity_mps2'])} m/s²</div>",
        warnings_list(rb.warnings),
    ]
    extra = any(j["armature_kgm2"] or j["damping_nms"] for j in chain["joints"])
    head = ["joint", "origin (m)", "axis", "mass (kg)", "centre of mass (m)"]
    if extra:
        head += ["armature (kg m²)", "damping (N m s/rad)"]
    rows = []
    for j in chain["joints"]:
        row = [esc(j["name"]), vector(j["origin_m"]), vector(j["axis"], 3), num(j["mass_kg"]),
               vector(j["com_m"])]
        if extra:
            row += [num(j["armature_kgm2"]), num(j["damping_nms"])]
        rows.append(row)
    parts.append("<details open><summary>the chain, base to tip</summary>"
                 + table(head, rows, left=3) + "</details>")
    try:
        H = np.asarray(rb.mass_matrix(q0))
        g = np.asarray(rb.gravity_torque(q0))
        x = np.asarray(rb.tool_position(q0))
        J = np.asarray(rb.jacobian(q0))
    except Exception as err:  # a posture the model refuses: say so, show the rest
        parts.append(f'<div class="taskilc-warn">no dynamics at q(0): {esc(err)}</div>')
        return box(*parts)
    eig = np.linalg.eigvalsh(0.5 * (H + H.T))
    manip = float(np.sqrt(max(np.linalg.det(J @ J.T), 0.0)))
    parts.append(
        "<details open><summary>at q(0)</summary>"
        f"<div>q(0) = {vector(np.degrees(q0), 4)}°; the tool at {vector(x)} m; "
        f"gravity torque g(q0) = {vector(g)} N m; manipulability √det(J Jᵀ) = {num(manip)}; "
        f"H's eigenvalues {num(eig.min())} to {num(eig.max())} kg m² "
        f"(condition {num(eig.max() / eig.min() if eig.min() > 0 else float('inf'), 3)})</div>"
        "<div>the inertia matrix H(q0) (kg m²):</div>"
        + matrix(H.tolist())
        + "</details>"
    )
    return box(*parts)


# ---------------------------------------------------------------- certificates

def certificate_html(c: Dict[str, Any]) -> str:
    conv = c.get("convergence", "")
    ok = {"monotone": True, "asymptotic": True}.get(conv, False if conv else None)
    parts = [
        f"<h4>taskilc certificate: {esc(c.get('experiment', ''))}</h4>",
        f"<div>{verdict_span(ok, c.get('verdict', ''))}</div>",
        f"<div>the trial-to-trial map of the learning, linearised about {esc(c.get('about'))} "
        f"(trial {esc(c.get('trial'))}), {esc(c.get('controller_samples'))} controller samples: "
        f"spectral radius ρ = {num(c.get('spectral_radius'), 6)} "
        f"({esc(c.get('spectral_radius_method', ''))}), 2-norm ‖T‖ = {num(c.get('norm'), 6)}</div>",
    ]
    tpd = c.get("trials_per_decade") or {}
    if tpd:
        parts.append(
            f"<div>trials per tenfold fall: asymptotic {num(tpd.get('asymptotic'), 3)}, "
            f"monotone at most {num(tpd.get('monotone_at_most'), 3)}, "
            f"predicted {num(tpd.get('predicted'), 3)}</div>"
        )
    bound = c.get("appendix_a_bound")
    if bound is not None:
        parts.append(f"<div>Appendix A's sufficient bound on Φ: {num(bound)}</div>")
    phi = c.get("phi")
    if isinstance(phi, dict):
        parts.append(
            "<div>Φ that keeps it converging: "
            + ", ".join(f"{esc(k)} {num(v)}" for k, v in phi.items() if not isinstance(v, (dict, list)))
            + "</div>"
        )
    rob = c.get("robustness")
    if isinstance(rob, dict):
        parts.append(
            f"<div>plant mass scales that keep it {esc(rob.get('criterion'))}: "
            f"{num(rob.get('mass_scale_low'))} to {num(rob.get('mass_scale_high'))}</div>"
        )
    pred = c.get("predicted") or []
    if pred:
        rows = [[str(p["trial"]), num(p.get("predicted_rms_m")), num(p.get("simulated_rms_m"))]
                for p in pred]
        parts.append(
            "<details open><summary>the linear model's prediction against the simulation"
            "</summary>" + table(["trial", "predicted RMS (m)", "simulated RMS (m)"], rows)
            + "</details>"
        )
    return box(*parts)
