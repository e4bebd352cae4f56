"""The applications built on :mod:`crane_gym`, :mod:`baselines` and :mod:`agents`: the papers'
reproductions (:mod:`crane_lab.reproduce`), the benchmark (:mod:`crane_lab.benchmark`) and the
``crane-gym`` command line (:mod:`crane_lab.cli`).

The layering is ``crane_gym < baselines < agents < crane_lab``: each package imports only the
ones below it, so nothing below imports this one."""
