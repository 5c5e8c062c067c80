"""scoop_gym: simulated design of scoops for soft hands that grasp objects against a wall.

Importing the package registers the Gymnasium environments listed in :data:`ENV_IDS`.
"""

from gymnasium.envs.registration import register

from scoop_gym.control.scripted import ControllerGains, ScoopGraspController
from scoop_gym.design import CATALOGS, ORIGINAL_SCOOP, SUPPORTED_HANDS, ScoopDesign, resolve_scoop
from scoop_gym.envs import MAX_EPISODE_STEPS
from scoop_gym.grasp.quality import ferrari_canny, gii, grasp_matrix, min_singular_value
from scoop_gym.grasp.topgrasp import DesignEvaluation, TopGraspEvaluator
from scoop_gym.objects import ObjectSpec, load_object_set, resolve_objects
from scoop_gym.sim import ENGINES
from scoop_gym.sim.settings import SolverSettings
from scoop_gym.stats import summarize
from scoop_gym.trials import TrialOutcome, run_trials

__version__ = "0.1.0"

# id -> entry point; versions bump when dynamics or reward change. Each env ends its episodes itself after
# scoop_gym.envs.MAX_EPISODE_STEPS[id] steps at the latest; the spec gets the same number, so tools that read
# gym.spec(id).max_episode_steps see the limit and gym.make's TimeLimit wrapper ends episodes on the same step.
_ENVS = {
    "ScoopGrasp-v0": "scoop_gym.envs.scoop_grasp:ScoopGraspEnv",
    "ScoopDesign-v0": "scoop_gym.envs.scoop_design:ScoopDesignEnv",
    "ScoopSelect-v0": "scoop_gym.envs.scoop_select:ScoopSelectEnv",
}
ENV_IDS: tuple[str, ...] = tuple(_ENVS)

for _id, _entry in _ENVS.items():
    register(id=_id, entry_point=_entry, max_episode_steps=MAX_EPISODE_STEPS[_id])

__all__ = [
    "CATALOGS", "ENGINES", "ENV_IDS", "ORIGINAL_SCOOP", "SUPPORTED_HANDS", "ControllerGains", "DesignEvaluation",
    "ObjectSpec", "ScoopDesign", "TopGraspEvaluator",
    "ScoopGraspController", "SolverSettings", "TrialOutcome", "ferrari_canny", "gii", "grasp_matrix",
    "load_object_set", "min_singular_value", "resolve_objects", "resolve_scoop", "run_trials", "summarize",
]
