"""Controllers and trainers use the envs' public face only.

Outside ``crane_gym/envs`` nothing reads a leading-underscore attribute of a core or an env
(``env.unwrapped._core``), nothing dispatches on a class name (``type(x).__name__``), and the
controllers index observations by name (``observation_names`` through
:func:`baselines.policy.observation_index` / :func:`~baselines.policy.trolley_index`), never by
a literal position such as ``obs[0]`` or ``obs[:4]``. The checks parse the source with
:mod:`ast`, so code that no test runs is checked too.
"""

from __future__ import annotations

import ast
from pathlib import Path

import numpy as np
import pytest

import crane_gym  # noqa: F401  (registers the envs)
from baselines.policy import observation_index, trolley_index

ROOT = Path(__file__).resolve().parents[1]
CONSUMERS = ("baselines", "agents", "crane_lab")
OBSERVATION_VARIABLES = {"obs", "observation", "observations"}
#: Private attributes of the envs' internals that a consumer must not read.
PRIVATE_INTERNALS = {"_core", "_cores", "_plant", "_drives", "_task", "_integrator", "_state"}


def _sources() -> list[Path]:
    return sorted(p for package in CONSUMERS for p in (ROOT / package).rglob("*.py"))


def _literal_index(node: ast.expr) -> bool:
    """Whether a subscript's index is a literal position or slice of literals."""
    if isinstance(node, ast.Constant):
        return isinstance(node.value, int)
    if isinstance(node, ast.UnaryOp) and isinstance(node.operand, ast.Constant):
        return True
    if isinstance(node, ast.Slice):
        return any(part is not None and _literal_index(part) for part in (node.lower, node.upper))
    return False


def _class_name(node: ast.AST) -> bool:
    """Whether ``node`` is ``type(x).__name__`` (an error message may print it; a comparison
    or a lookup must not use it)."""
    return (
        isinstance(node, ast.Attribute)
        and node.attr == "__name__"
        and isinstance(node.value, ast.Call)
        and isinstance(node.value.func, ast.Name)
        and node.value.func.id == "type"
    )


@pytest.mark.parametrize("path", _sources(), ids=lambda p: str(p.relative_to(ROOT)))
def test_no_positional_observation_index_or_private_access(path: Path) -> None:
    tree = ast.parse(path.read_text(), filename=str(path))
    problems = []
    for node in ast.walk(tree):
        if (
            isinstance(node, ast.Subscript)
            and isinstance(node.value, ast.Name)
            and node.value.id in OBSERVATION_VARIABLES
            and _literal_index(node.slice)
        ):
            problems.append(f"line {node.lineno}: {ast.unparse(node)} indexes an observation by position")
        if isinstance(node, ast.Attribute) and node.attr in PRIVATE_INTERNALS:
            problems.append(f"line {node.lineno}: {ast.unparse(node)} reads a private attribute")
        if isinstance(node, (ast.Compare, ast.Subscript)) and "type(" in ast.unparse(node):
            if any(_class_name(part) for part in ast.walk(node)):
                problems.append(f"line {node.lineno}: {ast.unparse(node)} dispatches on a class name")
    assert not problems, "\n".join(problems)


def test_the_checker_catches_a_positional_index() -> None:
    # The rule above must be able to fail.
    assert _literal_index(ast.parse("obs[0]").body[0].value.slice)
    assert _literal_index(ast.parse("obs[:4]").body[0].value.slice)
    assert _literal_index(ast.parse("obs[-1]").body[0].value.slice)
    assert not _literal_index(ast.parse("obs[self._obs]").body[0].value.slice)
    assert _class_name(ast.parse("type(core).__name__ == 'X'").body[0].value.left)


@pytest.mark.parametrize(
    "env_id, axes",
    [("CraneGym/Crane1D-v0", 1), ("CraneGym/Crane2D-v0", 2), ("CraneGym/HoistCrane-v0", 1)],
)
def test_trolley_index_names_each_axis(env_id: str, axes: int) -> None:
    import gymnasium as gym

    env = gym.make(env_id)
    index = trolley_index(env)
    assert index.shape == (axes, 4)
    names = np.array(env.unwrapped.observation_names)[index]
    assert all(n[0].startswith(("position_error", "error_")) for n in names)
    assert all(n[1].startswith("trolley_") and n[3].endswith("_dot") for n in names)
    obs, _ = env.reset(seed=0)
    # The error entries are the target offsets the observation shows.
    assert np.all(obs[index[:, 0]] != 0.0)
    env.close()


def test_observation_index_names_what_is_missing() -> None:
    import gymnasium as gym

    env = gym.make("CraneGym/Crane1D-v0")
    with pytest.raises(ValueError, match=r"does not observe \['length_error'\]"):
        observation_index(env, "length_error")
    env.close()
