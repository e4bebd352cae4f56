"""Sphinx extension: the pages of the registered environments and of the controllers,
written from the code when a build starts.

One page per registered id (``docs/environments/``), from the env class's docstring in
Gymnasium's sections, with its MuJoCo frame; one page per controller name of
:data:`baselines.REGISTRY` (``docs/controllers/``), from the docstrings of the classes that
implement it. Both folders are generated (and ignored by git): edit the docstrings.
"""

from __future__ import annotations

import importlib
import inspect
import re
from pathlib import Path
from typing import Any

DOCS = Path(__file__).resolve().parents[1]

#: The classes behind each controller name (``baselines.make`` picks one by the crane).
CONTROLLER_CLASSES: dict[str, tuple[str, ...]] = {
    "uncontrolled": ("baselines.open_loop.PlannedTransfer", "baselines.shaped_transfer.ShapedTransfer"),
    "zv": ("baselines.open_loop.PlannedTransfer", "baselines.shaped_transfer.ShapedTransfer"),
    "zvd": ("baselines.open_loop.PlannedTransfer", "baselines.shaped_transfer.ShapedTransfer"),
    "ei": ("baselines.open_loop.PlannedTransfer", "baselines.shaped_transfer.ShapedTransfer"),
    "time_optimal": (
        "baselines.time_optimal.TimeOptimalTransfer",
        "baselines.axis_time_optimal.AxisTimeOptimal",
    ),
    "lqr": ("baselines.lqr.LQRController", "baselines.axis_lqr.AxisLQR"),
    "mpc": ("baselines.mpc.MPCController",),
    "anti_swing": ("baselines.anti_swing.AntiSwingController",),
    "lqr_digital_redesign": ("baselines.lqr_redesign.LQRDigitalRedesign",),
    "partial_state_feedback": ("baselines.partial_state_feedback.PartialStateFeedback",),
    "residual_vibration_input": ("baselines.residual_vibration.ResidualVibrationInput",),
}

_ROLE = re.compile(r":(class|func|mod|meth|data|attr|exc):`([^`]+)`")


def myst(text: str) -> str:
    """A docstring's reStructuredText roles in MyST's notation (``{class}`x```)."""
    return _ROLE.sub(lambda m: f"{{py:{m.group(1)}}}`{m.group(2)}`", text)


def page_name(env_id: str) -> str:
    """``CraneGym/Crane1D-v0`` -> ``Crane1D-v0``."""
    return env_id.split("/")[-1]


def _frame(stem: str) -> str:
    path = DOCS / f"frame_{stem.lower()}.png"
    return f"![{stem}](../frame_{stem.lower()}.png)\n\n" if path.exists() else ""


def env_page(env_id: str, entry: Any) -> str:
    """The page of one registered id."""
    module = importlib.import_module(f"crane_gym.envs.{entry.module}")
    cls = getattr(module, f"{entry.stem}Env")
    lines = [f"# {env_id}\n", _frame(entry.stem)]
    if entry.kwargs:
        fixed = ", ".join(f"`{k}={v!r}`" for k, v in entry.kwargs.items())
        nominal = f"CraneGym/{entry.stem}-v0"
        lines.append(
            f"The crane of [{nominal}]({page_name(nominal)}.md) with {fixed}: its payload, rope, "
            "wind, pushes, sensor and drive drawn per episode (the robust set below); the sections "
            "after it are the crane's own.\n\n"
        )
        robust = importlib.import_module("crane_gym.conditions.robust")
        table = inspect.cleandoc(robust.__doc__)
        lines.append(f"## The robust conditions\n\n```{{eval-rst}}\n{table}\n```\n\n")
    lines.append(
        f"```python\nimport gymnasium as gym\nimport crane_gym\n\nenv = gym.make({env_id!r})\n```\n\n"
        f"Class: {{py:class}}`crane_gym.envs.{entry.module}.{entry.stem}Env`; vector env: "
        f"{{py:class}}`crane_gym.envs.{entry.module}.{entry.stem}VectorEnv`.\n\n"
    )
    lines.append(myst(inspect.cleandoc(cls.__doc__)) + "\n")
    return "".join(lines)


def controller_page(name: str, kinds: tuple[str, ...]) -> str:
    """The page of one controller name: the cranes it covers and its classes' docstrings."""
    import baselines

    covered = ", ".join(baselines.CRANES[k] for k in kinds)
    lines = [
        f"# `{name}`\n\n",
        f"Covers: {covered}. Built with `baselines.make({name!r}, env)`; on a crane whose "
        "conditions have a sensor or a drive lag it sees the observation through the Kalman filter "
        "and delay predictor ({py:class}`baselines.estimation.KalmanPredictor`).\n\n",
    ]
    for path in CONTROLLER_CLASSES[name]:
        module = path.rpartition(".")[0]
        lines.append(
            f"## `{module}`\n\n```{{eval-rst}}\n.. automodule:: {module}\n   :no-index:\n\n"
            f".. autoclass:: {path}\n   :no-index:\n```\n\n"
        )
    return "".join(lines)


def write_if_changed(path: Path, text: str) -> None:
    """Write ``text`` unless the file holds it already (Sphinx then rebuilds only what changed)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    if not path.exists() or path.read_text() != text:
        path.write_text(text)


def generate(app: Any = None, root: Path = DOCS) -> None:
    """Write every generated page and the two index pages under ``root``."""
    import baselines
    from crane_gym.registration import ENVS

    rows = ["| id | class | fixed arguments |", "|---|---|---|"]
    for env_id, entry in ENVS.items():
        write_if_changed(root / "environments" / f"{page_name(env_id)}.md", env_page(env_id, entry))
        fixed = ", ".join(f"`{k}={v!r}`" for k, v in (entry.kwargs or {}).items())
        rows.append(f"| [{env_id}]({page_name(env_id)}.md) | `{entry.stem}Env` | {fixed} |")
    toc = "\n".join(page_name(i) for i in ENVS)
    write_if_changed(
        root / "environments" / "index.md",
        "# Environments\n\nEvery registered id, its page generated from the env's docstring.\n\n"
        + "\n".join(rows)
        + f"\n\n```{{toctree}}\n:hidden:\n\n{toc}\n```\n",
    )
    missing = set(baselines.REGISTRY) - set(CONTROLLER_CLASSES)
    if missing:
        raise RuntimeError(f"generated_pages.CONTROLLER_CLASSES lacks the controllers {sorted(missing)}")
    for name, kinds in baselines.COVERS.items():
        write_if_changed(root / "controllers" / f"{name}.md", controller_page(name, kinds))
    table = inspect.cleandoc(baselines.__doc__).split("\n\n", 2)[-1]
    toc = "\n".join(baselines.REGISTRY)
    write_if_changed(
        root / "controllers" / "index.md",
        "# Controllers\n\n```{eval-rst}\n" + table + "\n```\n\n"
        "Every name has a page with the method's equations and the paper's equation numbers, "
        "from its classes' docstrings.\n\n"
        f"```{{toctree}}\n:hidden:\n\n{toc}\n```\n",
    )


_PAPER = re.compile(r"\b[Pp]aper (00[0-3])\b")
_CODE = re.compile(r"(`+)(?:(?!\1).)+\1")


def link_papers(text: str) -> str:
    """Every "paper 00N" of a markdown page, outside code, as a link to its reference
    ({doc}`references`); fenced blocks and inline code are left as they are."""
    out, fence = [], None
    for line in text.split("\n"):
        marker = re.match(r"\s*(```+|~~~+|:::+)", line)
        if marker and (fence is None or marker.group(1).startswith(fence)):
            fence = None if fence is not None else marker.group(1)[:3]
            out.append(line)
            continue
        if fence is not None or line.startswith("(paper00"):
            out.append(line)
            continue
        pieces, last = [], 0
        for code in _CODE.finditer(line):
            pieces.append(_PAPER.sub(r"{ref}`\g<0> <paper\1>`", line[last : code.start()]))
            pieces.append(code.group(0))
            last = code.end()
        pieces.append(_PAPER.sub(r"{ref}`\g<0> <paper\1>`", line[last:]))
        out.append("".join(pieces))
    return "\n".join(out)


def _source_read(app: Any, docname: str, source: list[str]) -> None:
    if app.env.doc2path(docname).suffix == ".md":
        source[0] = link_papers(source[0])


def setup(app: Any) -> dict[str, Any]:
    app.connect("builder-inited", generate)
    app.connect("source-read", _source_read)
    return {"parallel_read_safe": True, "version": "1"}
