"""Drawing: trajectory plots (matplotlib)."""
