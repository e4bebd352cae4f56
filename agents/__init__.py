"""Stable-Baselines3 agents trained on the crane tasks: the training zoo
(:func:`agents.train.train`, ``hyperparams/<algo>.yml``) and the shipped pretrained agents
(:func:`load_pretrained`). The benchmark against the classical baselines is
:mod:`crane_lab.benchmark`, above this package."""

from agents.pretrained import available, load_pretrained, load_run

__all__ = ["available", "load_pretrained", "load_run"]
