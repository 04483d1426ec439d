"""ftsc.gym's API (docs/gym.md): Gymnasium's own checker on every task and action
mode, the registered ids and their vector entry point, the spaces, the shapes and
dtypes a vector environment returns, bad arguments named, and the layout
(Gymnasium imported by ftsc.gym only).

The semantics (actions, reward, termination) are in tests/test_gym_semantics.py,
autoreset in tests/test_gym_autoreset.py, seeds in tests/test_gym_determinism.py,
the references in tests/test_gym_reference.py.
"""

from __future__ import annotations

import ast
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest

gym = pytest.importorskip("gymnasium")

from gymnasium.utils.env_checker import check_env  # noqa: E402
from gymnasium.vector import AutoresetMode  # noqa: E402

import ftsc  # noqa: E402
import ftsc.gym as fg  # noqa: E402

ACTIONS = ("rotor_speed", "wrench", "residual")
WIDTH = {"rotor_speed": 4, "wrench": 4, "residual": 3}


@pytest.mark.parametrize("action", ACTIONS)
@pytest.mark.parametrize("env_id", ["ftsc/Hover-v0", "ftsc/Track-v0"])
def test_gymnasiums_checker_passes_without_a_warning(env_id, action):
    env = gym.make(env_id, action=action)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # every warning of the checker is an error here
        check_env(env.unwrapped)
    env.close()


@pytest.mark.parametrize("action", ACTIONS)
def test_the_checker_passes_on_a_plain_instance(action):
    check_env(fg.QuadrotorEnv("hover", action=action), skip_render_check=True)


def test_ids_are_registered_with_a_vector_entry_point():
    assert set(fg.IDS) == {"ftsc/Hover-v0", "ftsc/Track-v0"}
    for env_id, task in fg.IDS.items():
        spec = gym.spec(env_id)
        assert spec.kwargs == {"task": task}
        assert spec.vector_entry_point == "ftsc.gym.env:QuadrotorVectorEnv"
        assert spec.entry_point == "ftsc.gym.env:QuadrotorEnv"
    envs = gym.make_vec("ftsc/Track-v0", num_envs=3, action="wrench")
    assert isinstance(envs, fg.QuadrotorVectorEnv)
    assert envs.num_envs == 3 and envs.config.task == "track" and envs.config.action == "wrench"
    assert envs.spec.id == "ftsc/Track-v0"
    single = gym.make("ftsc/Hover-v0").unwrapped
    assert isinstance(single, fg.QuadrotorEnv) and single.spec.id == "ftsc/Hover-v0"


def test_the_module_prefix_imports_ftsc_gym_itself():
    # gym.make("module:id") imports the module first: no explicit import needed
    code = "import gymnasium as gym; e = gym.make('ftsc.gym:ftsc/Hover-v0'); print(type(e.unwrapped).__name__)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "QuadrotorEnv"


@pytest.mark.parametrize("action", ACTIONS)
def test_spaces(action):
    env = fg.QuadrotorEnv("hover", action=action, obs_clip=50.0)
    assert env.action_space == gym.spaces.Box(-1.0, 1.0, (WIDTH[action],), np.float32)
    assert env.observation_space == gym.spaces.Box(-50.0, 50.0, (fg.OBSERVATION_SIZE,), np.float32)
    assert fg.OBSERVATION_SIZE == 19 == sum(w for _, w, _ in fg.OBSERVATION)
    envs = fg.QuadrotorVectorEnv(5, "track", action=action, threads=1)
    assert envs.single_action_space == env.action_space
    assert envs.single_observation_space == gym.spaces.Box(-100.0, 100.0, (19,), np.float32)
    assert envs.action_space == gym.vector.utils.batch_space(envs.single_action_space, 5)
    assert envs.observation_space.shape == (5, 19) and envs.observation_space.dtype == np.float32
    assert envs.metadata["autoreset_mode"] == AutoresetMode.NEXT_STEP


@pytest.mark.parametrize("action", ACTIONS)
def test_vector_reset_and_step_shapes_and_dtypes(action):
    n = 6
    envs = fg.QuadrotorVectorEnv(n, "hover", action=action, threads=1)
    obs, info = envs.reset(seed=5)
    assert obs.shape == (n, 19) and obs.dtype == np.float32 and obs in envs.observation_space
    assert info["t"].shape == (n,) and info["_t"].all() and (info["t"] == 0).all()
    assert info["episode_index"].dtype == np.int64 and (info["episode_index"] == 0).all()
    assert info["seed"].tolist() == [5 + i for i in range(n)]
    assert set(info["vary"]) == {"initial.position.0", "_initial.position.0", "initial.position.1",
                                 "_initial.position.1", "initial.position.2", "_initial.position.2"}  # fmt: skip
    envs.action_space.seed(1)
    for _ in range(3):
        obs, rew, term, trunc, info = envs.step(envs.action_space.sample())
        assert obs.shape == (n, 19) and obs.dtype == np.float32 and obs in envs.observation_space
        assert rew.shape == (n,) and rew.dtype == np.float64
        assert term.shape == trunc.shape == (n,) and term.dtype == trunc.dtype == np.bool_
        for k in ("t", "episode_index", "crashed", "out_of_box", "diverged"):
            assert info[k].shape == (n,) and info[f"_{k}"].dtype == np.bool_
    np.testing.assert_allclose(info["t"], 0.03, rtol=0, atol=1e-15)


def test_single_env_returns_python_scalars_and_the_state():
    env = fg.QuadrotorEnv("track", action="residual")
    obs, info = env.reset(seed=2)
    assert obs.shape == (19,) and obs.dtype == np.float32
    assert isinstance(info["seed"], int) and info["episode_index"] == 0 and info["t"] == 0.0
    obs, r, term, trunc, info = env.step(np.zeros(3, dtype=np.float32))
    assert type(r) is float and type(term) is bool and type(trunc) is bool
    assert info == {"t": 0.01, "episode_index": 0, "crashed": False, "out_of_box": False, "diverged": False}
    assert env.state.shape == (12,) and env.state.dtype == np.float64
    assert env.t == 0.01
    assert isinstance(env.scenario, ftsc.Scenario)
    ref = env.reference
    assert set(ref) == {"position", "velocity", "acceleration", "yaw", "yaw_rate"}
    np.testing.assert_allclose(env.state[0:3] - ref["position"], obs[0:3], atol=1e-6)
    np.testing.assert_allclose(obs[12:15], ref["acceleration"], atol=1e-6)


def test_actions_out_of_range_are_clipped():
    a = fg.QuadrotorEnv("hover")
    b = fg.QuadrotorEnv("hover")
    a.reset(seed=3)
    b.reset(seed=3)
    oa = a.step(np.array([5.0, -7.0, 1.0, 0.2]))[0]
    ob = b.step(np.array([1.0, -1.0, 1.0, 0.2]))[0]
    assert np.array_equal(oa, ob)


def test_bad_arguments_are_named():
    with pytest.raises(ftsc.ConfigError, match="action = 'thrust'"):
        fg.QuadrotorEnv(action="thrust")
    with pytest.raises(ftsc.ConfigError, match="task = 'land'"):
        fg.QuadrotorEnv("land")
    with pytest.raises(ftsc.ConfigError, match="reward_weights: unknown term 'speed'"):
        fg.QuadrotorEnv(reward_weights={"speed": 1.0})
    with pytest.raises(ftsc.ConfigError, match=r"montecarlo\.vary\.plant\.mass"):
        fg.QuadrotorEnv(vary={"plant.mass": "relative(0.2)"})
    with pytest.raises(ftsc.ConfigError, match="time_limit and max_episode_steps"):
        fg.QuadrotorEnv(time_limit=1.0, max_episode_steps=3)
    with pytest.raises(ftsc.ConfigError, match="render_mode"):
        fg.QuadrotorEnv(render_mode="human")
    with pytest.raises(ftsc.ConfigError, match=r"reference\.kind = 'waypoints'"):
        fg.QuadrotorEnv(overrides={"reference.kind": "waypoints"})
    with pytest.raises(ftsc.ConfigError, match="num_envs"):
        fg.QuadrotorVectorEnv(0)
    with pytest.raises(ftsc.ConfigError, match="autoreset_mode"):
        fg.QuadrotorVectorEnv(2, autoreset_mode="Sometimes")
    env = fg.QuadrotorEnv()
    with pytest.raises(gym.error.ResetNeeded):
        env.step(np.zeros(4))
    env.reset(seed=0)
    with pytest.raises(ftsc.ConfigError, match=r"shape \(3,\)"):
        env.step(np.zeros(3))
    with pytest.raises(ftsc.ConfigError, match="finite"):
        env.step(np.array([0.0, np.nan, 0.0, 0.0]))
    with pytest.raises(ftsc.ConfigError, match="unknown key 'state'"):
        env.reset(options={"state": np.zeros(12)})
    with pytest.raises(ftsc.ConfigError, match="seed"):
        env.reset(seed=-1)
    envs = fg.QuadrotorVectorEnv(3, threads=1)
    with pytest.raises(gym.error.ResetNeeded):
        envs.step(np.zeros((3, 4)))
    with pytest.raises(ftsc.ConfigError, match="3 environments"):
        envs.reset(seed=[1, 2])
    with pytest.raises(ftsc.ConfigError, match="reset_mask"):
        envs.reset(options={"reset_mask": np.zeros(3, dtype=bool)})
    envs.reset(seed=0, options={"reset_mask": np.array([True, False, True])})
    with pytest.raises(gym.error.ResetNeeded, match=r"\[1\] have not been reset"):
        envs.step(np.zeros((3, 4)))
    envs.reset(seed=0)
    with pytest.raises(ftsc.ConfigError, match=r"shape \(3, 4\)"):
        envs.step(np.zeros(4))


def test_time_limit_and_max_episode_steps():
    assert fg.QuadrotorEnv("hover").config.max_steps == 1000  # 10 s at 100 Hz
    assert fg.QuadrotorEnv("track").config.max_steps == 2000
    assert fg.QuadrotorEnv("hover", time_limit=2.5, control_rate=50.0).config.max_steps == 125
    assert fg.QuadrotorEnv("hover", max_episode_steps=7).config.max_steps == 7
    # a scenario of one's own: its duration, its [montecarlo.vary]
    env = fg.QuadrotorEnv(scenario="figure8-mismatch")
    assert env.config.max_steps == 2000 and env.config.task is None
    assert env.config.vary_paths == ["plant.m", "plant.Ix", "plant.Iy", "plant.Iz"]
    assert env.config.substeps == 10 and env.config.period == 0.01
    # an episode's length is the environment's: varying the scenario's is refused
    for path in ("simulation.duration", "simulation.record_every"):
        with pytest.raises(ftsc.ConfigError, match=rf"^vary\['{path}'\]: has no effect on an episode"):
            fg.QuadrotorEnv("hover", vary={path: "choice([2, 4])"})


def test_a_vary_that_switches_a_term_on_is_named():
    # a zero noise is no noise: the lanes, built from the scenario, have none
    with pytest.raises(
        ftsc.ConfigError,
        match=r"vary\['sensors.noise.position.0'\] = 0\.0\d+ \(drawn in episode 0 of seed 0\): switches on .* non-zero",
    ):
        fg.QuadrotorEnv("hover", vary={"sensors.noise.position.0": "uniform(0, 0.05)"})
    with pytest.raises(ftsc.ConfigError, match=r"vary\['actuators.time_constant'\] = 0\.0 .*switches off"):
        fg.QuadrotorVectorEnv(2, "hover", threads=1, vary={"actuators.time_constant": "choice([0.0])"})
    # one later draw that differs: named at that reset, with its seed and episode
    envs = fg.QuadrotorVectorEnv(
        2, "hover", threads=1, vary={"sensors.noise.position.0": "choice([" + "0.0, " * 10 + "0.02])"}
    )
    with pytest.raises(ftsc.ConfigError, match=r"= 0\.02 \(drawn in episode 0 of seed \d+\): switches on"):
        for s in range(100):
            envs.reset(seed=s)
    # on in the scenario and in every draw: it runs, and the draws are in the info
    sc = ftsc.Scenario.builtin("hover-wind").replace({"sensors.noise.position": [0.01, 0, 0]})
    env = fg.QuadrotorEnv(scenario=sc, vary={"sensors.noise.position.0": "uniform(0.001, 0.05)"})
    _, info = env.reset(seed=0)
    assert 0.001 <= info["vary"]["sensors.noise.position.0"] <= 0.05
    env.step(np.zeros(4, dtype=np.float32))


def test_complex_actions_are_refused_not_cut_to_their_real_part():
    env = fg.QuadrotorEnv("hover")
    env.reset(seed=0)
    with pytest.raises(ftsc.ConfigError, match=r"^action = .*: must be real numbers, not complex \(complex128\)"):
        env.step(np.zeros(4, dtype=complex))
    with pytest.raises(ftsc.ConfigError, match=r"must be real numbers, not complex"):
        env.step([0j, 0, 0, 0])  # a list of them too
    envs = fg.QuadrotorVectorEnv(2, "hover", threads=1)
    envs.reset(seed=0)
    with pytest.raises(ftsc.ConfigError, match=r"^actions = .*: must be real numbers, not complex \(complex64\)"):
        envs.step(np.zeros((2, 4), dtype=np.complex64))


def test_a_numpy_integer_seed_is_that_seed():
    a, b = fg.QuadrotorEnv("hover"), fg.QuadrotorEnv("hover")
    obs_a, info_a = a.reset(seed=np.int64(3))
    obs_b, info_b = b.reset(seed=3)
    assert np.array_equal(obs_a, obs_b) and info_a == info_b
    assert a.np_random_seed == b.np_random_seed == 3
    assert a.np_random.random() == b.np_random.random()


def test_gymnasiums_episode_statistics_wrappers_count_the_episodes():
    # RecordEpisodeStatistics writes info["episode"] at an episode's end and
    # refuses an info that already has it; CleanRL-style scripts read it there.
    env = gym.wrappers.RecordEpisodeStatistics(gym.make("ftsc/Hover-v0", max_episode_steps=5))
    env.reset(seed=0)
    env.action_space.seed(0)
    rewards = []
    for _ in range(5):
        _, r, term, trunc, info = env.step(env.action_space.sample())
        rewards.append(r)
    assert term or trunc
    assert info["episode"]["l"] == 5 and info["episode"]["r"] == pytest.approx(sum(rewards), rel=1e-6)
    assert info["episode_index"] == 0

    envs = gym.wrappers.vector.RecordEpisodeStatistics(
        fg.QuadrotorVectorEnv(3, "hover", threads=1, max_episode_steps=4)
    )
    envs.reset(seed=0)
    envs.action_space.seed(0)
    ended = np.zeros(3, dtype=bool)
    for _ in range(6):  # four steps end every episode, the fifth restarts (NEXT_STEP)
        _, _, term, trunc, info = envs.step(envs.action_space.sample())
        if "episode" in info:
            ended |= info["_episode"]
            assert (info["episode"]["l"][info["_episode"]] == 4).all()
    assert ended.all() and len(envs.return_queue) == 3
    assert info["episode_index"].tolist() == [1, 1, 1]


# --- layout -------------------------------------------------------------------------
PACKAGE = Path(ftsc.__file__).resolve().parent


def _imports(path: Path) -> set[str]:
    """The modules `path` imports anywhere (inside functions too), relative ones
    written ``ftsc.<module>`` (the flat package) or ``ftsc.gym.<module>``."""
    here = "ftsc.gym" if path.parent.name == "gym" else "ftsc"
    out = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            out |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = here if node.level == 1 else "ftsc"
                out |= {f"{base}.{node.module}" if node.module else f"{base}.{a.name}" for a in node.names}
            elif node.module:
                out.add(node.module)
    return out


def test_gymnasium_is_imported_by_ftsc_gym_only():
    gym_dir = PACKAGE / "gym"
    for path in PACKAGE.rglob("*.py"):
        if gym_dir in path.parents:
            continue
        mods = _imports(path)
        assert not any(m.split(".")[0] in ("gymnasium", "gym") for m in mods), path
        assert not any(m == "ftsc.gym" or m.startswith("ftsc.gym.") for m in mods), f"{path} imports ftsc.gym"
    code = "import sys, ftsc, ftsc.integrations; print('gymnasium' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


def test_ftsc_gym_imports_absolutely_and_in_one_direction():
    # _reference ← _lanes ← env ← __init__, on top of the front
    order = ["_reference", "_lanes", "env", "__init__"]
    for k, stem in enumerate(order):
        path = PACKAGE / "gym" / f"{stem}.py"
        tree = ast.parse(path.read_text(encoding="utf-8"))
        assert not any(isinstance(n, ast.ImportFrom) and n.level for n in ast.walk(tree)), path
        mods = {m for m in _imports(path) if m.startswith("ftsc.gym")}
        assert mods <= {f"ftsc.gym.{s}" for s in order[:k]}, (stem, mods)


def test_the_rollout_example_draws_its_figure(tmp_path):
    example = Path(__file__).resolve().parent.parent / "examples" / "gym_rollout.py"
    out = tmp_path / "rollout.png"
    run = subprocess.run(
        [sys.executable, str(example), str(out), "--envs", "4", "--seconds", "1.5", "--task", "hover"],
        capture_output=True,
        text=True,
        check=True,
    )
    assert out.stat().st_size > 10_000
    lines = run.stdout.splitlines()
    assert any(line.startswith("random rotor speeds") for line in lines)
    ftsc_line = next(line for line in lines if line.startswith("residual FTSC at zero"))
    assert ftsc_line.split()[-5:-3] == ["0", "0"]  # FTSC: no episode ended, no crash in 1.5 s


def test_gymnasium_1_0_is_refused_by_name():
    # 1.0 lacks gymnasium.vector.AutoresetMode; the extra asks for >= 1.1
    code = "import gymnasium; gymnasium.__version__ = '1.0.0'\nimport ftsc.gym"
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert done.returncode != 0
    assert "ImportError: ftsc.gym needs Gymnasium >= 1.1, not 1.0.0: pip install -U 'ftsc[gym]'" in done.stderr
