"""hierac_envs: the paper's tasks and the field's standard benchmarks as plain gymnasium environments.

No dependency on hierac.

Importing this package registers every task under the ``hierac_envs`` namespace::

    import gymnasium as gym
    import hierac_envs

    env = gym.make("hierac_envs/Moving-v0")
"""

from gymnasium.envs.registration import register

# (id, entry point, time limit in steps): the time limit is applied by gymnasium's TimeLimit wrapper.
_TASKS = [
    ("CatchingPoint-v0", "hierac_envs.catching_point:CatchingPointEnv", 50),
    ("Moving-v0", "hierac_envs.moving:MovingEnv", 200),
    ("Sliding-v0", "hierac_envs.moving:SlidingEnv", 200),
    ("ChaseAttack-v0", "hierac_envs.chase_attack:ChaseAttackEnv", 200),
    ("HalfFieldFootball-v0", "hierac_envs.football:HalfFieldFootballEnv", 500),
    ("Football3Level-v0", "hierac_envs.football:Football3LevelEnv", 500),
    ("Platform-v0", "hierac_envs.platform:PlatformEnv", 200),
    ("Goal-v0", "hierac_envs.goal:GoalEnv", 100),
    ("HardGoal-v0", "hierac_envs.goal:HardGoalEnv", 100),
    ("HardMove-v0", "hierac_envs.hard_move:HardMoveEnv", 30),
    ("HardMoveFactored-v0", "hierac_envs.hard_move:HardMoveFactoredEnv", 30),
]

for _name, _entry_point, _max_steps in _TASKS:
    register(id=f"hierac_envs/{_name}", entry_point=_entry_point, max_episode_steps=_max_steps)
# Goal and Hard Goal with the three features MP-DQN and HyAR add to the state for their agents
for _name, _env in (("Goal", "GoalEnv"), ("HardGoal", "HardGoalEnv")):
    register(
        id=f"hierac_envs/{_name}Features-v0",
        entry_point=f"hierac_envs.goal:{_env}",
        max_episode_steps=100,
        kwargs={"features": True},
    )
# Hard Move with the other actuator counts the papers report on (HardMove-v0 has n = 4), flat and factored
for _n in (6, 8, 10):
    for _kind in ("", "Factored"):
        register(
            id=f"hierac_envs/HardMove{_kind}{_n}-v0",
            entry_point=f"hierac_envs.hard_move:HardMove{_kind}Env",
            max_episode_steps=30,
            kwargs={"n_actuators": _n},
        )

__all__: list[str] = []
