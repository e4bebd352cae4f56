"""Stable-Baselines3 agents trained on the crane tasks: the training zoo
(:func:`agents.train.train`, ``hyperparams/<algo>.yml``), the residual agents that learn a
correction on a classical controller (:mod:`agents.residual`, ``<algo>_residual``), and the
shipped pretrained agents (:func:`load_pretrained`, every seed of a config: :func:`seeds`).
The benchmark against the classical baselines is :mod:`crane_lab.benchmark`, above this
package."""

from crane_gym.extras import require

require("agents", "the agents package")

from agents.pretrained import available, load_pretrained, load_run, seeds  # noqa: E402
from agents.residual import ResidualPolicy  # noqa: E402

__all__ = ["ResidualPolicy", "available", "load_pretrained", "load_run", "seeds"]
