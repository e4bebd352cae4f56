"""The docstrings' examples run: every example of the modules below, and at least two
documented examples in each package."""

from __future__ import annotations

import doctest
import importlib

import pytest

#: Each package and its modules with examples.
MODULES = {
    "crane_gym": ["crane_gym", "crane_gym.extras"],
    "baselines": ["baselines", "baselines.input_shaping"],
    "agents": ["agents.config"],
    "crane_lab": ["crane_lab.statistics", "crane_lab.headline"],
}


@pytest.mark.parametrize("package", sorted(MODULES))
def test_the_examples_run(package):
    finder, runner = doctest.DocTestFinder(), doctest.DocTestRunner(optionflags=doctest.ELLIPSIS)
    documented = 0
    for name in MODULES[package]:
        for test in finder.find(importlib.import_module(name)):
            if test.examples:
                documented += 1
                runner.run(test)
    assert runner.failures == 0, f"{runner.failures} failing examples in {package} (see the output above)"
    assert documented >= 2, f"{package} has {documented} documented examples"
