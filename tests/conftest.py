import crane_gym  # noqa: F401  (registers the env ids)
