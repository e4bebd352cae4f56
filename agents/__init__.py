"""Stable-Baselines3 agents trained on the crane tasks: the training zoo
(:func:`agents.train.train`, ``hyperparams/<algo>.yml``), the shipped pretrained agents
(:func:`load_pretrained`) and the benchmark against the classical baselines
(:mod:`agents.benchmark`)."""

from agents.pretrained import available, load_pretrained

__all__ = ["available", "load_pretrained"]
