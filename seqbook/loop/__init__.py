"""seqbook.loop — models and tutors acting in the robot worlds, step by step, with hooks.

This package sits above :mod:`seqbook.nn`, :mod:`seqbook.robots` and :mod:`seqbook.tasks`:
``nn`` knows no robot and ``robots`` no network; the loop wires them together.

* :func:`run` — ``run(agent, world, n_steps, hooks=...) -> Episode``: one Python loop over time,
  batched over the world's robots; records sensations, commands, the world's events and state,
  and what the agent and the hooks record.
* agents (:mod:`seqbook.loop.agents`): :class:`ModelAgent` (a network and its two adapters,
  :func:`humanoid_agent` for the humanoid), :class:`PBRegressorAgent` (an RNNPB regressing its
  PB online while it acts), :func:`tutor_agent` (the humanoid's scripted tutor
  and its world, reproducing ``tasks.tutor.demonstrations`` exactly), :class:`ControllerAgent` (an evolved CTRNN
  controller in the maze), :class:`FunctionAgent`, the scripted tutors of :mod:`seqbook.tasks`,
  and :func:`blend` / :func:`switch` of two agents;
* hooks (:mod:`seqbook.loop.hooks`): :func:`perturb`, :func:`displace_object`,
  :func:`displace_ball`, :func:`set_pose`, :func:`clamp`, :func:`noise`, :func:`lesion`,
  :func:`cut_sense`, :func:`sensor_noise`, :func:`replace_sense`;
* judging (:mod:`seqbook.loop.judge`): :func:`lifted`, :func:`moved`, :func:`kept_hold` read
  the world's record of an episode (never the network's prediction);
* worlds (:mod:`seqbook.loop.worlds`): :class:`HumanoidEnv`, :class:`ObjectsEnv`,
  :class:`MazeEnv` (pymunk or the numpy twin) behind :func:`as_env`.

Example: a network trained on the humanoid's demonstrations acts in the world; the world says
what happened::

    agent = humanoid_agent(net, index=0)            # predicted joints -> joint targets
    ep = run(agent, HumanoidWorld(1), 40)
    lifted(ep)                                      # from the simulated object, per robot
"""

from seqbook.loop import judge
from seqbook.loop.agents import (
    Blend,
    ControllerAgent,
    FunctionAgent,
    ModelAgent,
    PBRegressorAgent,
    Switch,
    TutorAgent,
    arm_targets,
    blend,
    humanoid_agent,
    leaves,
    switch,
    tutor_agent,
)
from seqbook.loop.coding import SOMCoding
from seqbook.loop.episode import Episode
from seqbook.loop.hooks import (
    Hook,
    clamp,
    cut_sense,
    displace_ball,
    displace_object,
    lesion,
    noise,
    perturb,
    replace_sense,
    sensor_noise,
    set_pose,
)
from seqbook.loop.judge import kept_hold, lifted, moved
from seqbook.loop.runner import run
from seqbook.loop.worlds import Env, HumanoidEnv, MazeEnv, ObjectsEnv, as_env, batch_of

__all__ = [
    "Blend",
    "ControllerAgent",
    "Env",
    "Episode",
    "FunctionAgent",
    "Hook",
    "HumanoidEnv",
    "MazeEnv",
    "ModelAgent",
    "ObjectsEnv",
    "PBRegressorAgent",
    "SOMCoding",
    "Switch",
    "TutorAgent",
    "arm_targets",
    "as_env",
    "batch_of",
    "blend",
    "clamp",
    "cut_sense",
    "displace_ball",
    "displace_object",
    "humanoid_agent",
    "judge",
    "kept_hold",
    "lifted",
    "moved",
    "leaves",
    "lesion",
    "noise",
    "perturb",
    "run",
    "replace_sense",
    "sensor_noise",
    "set_pose",
    "switch",
    "tutor_agent",
]
