"""Stable-Baselines3 agents trained on the crane tasks (training zoo and pretrained agents)."""
