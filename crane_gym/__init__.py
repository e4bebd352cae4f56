"""crane-gym: Gymnasium environments of overhead cranes with classical anti-sway baselines."""

from crane_gym.registration import ENV_IDS, register_envs

register_envs()

from crane_gym.evaluation import Evaluation, evaluate  # noqa: E402

__version__ = "0.1.0"
__all__ = ["ENV_IDS", "Evaluation", "evaluate", "register_envs", "__version__"]
