"""The rough edges a new user hit, each held by a test: descriptions in `list`, gain names
checked at load time, overrides of any Python value, override errors, typed lazy exports,
argument messages, `run --check`, a base install's render modes, start positions inside
obstacles, missing extras, the RLlib extra, evaluation progress, env specs as JSON, actions in
Fortran order."""

from __future__ import annotations

import subprocess
import sys
import tomllib
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.envs.registration import EnvSpec
from gymnasium.error import ResetNeeded

import formation_env as fe
from formation_env.cli import first_sentence, main
from formation_env.envs import parallel_env

ROOT = Path(__file__).resolve().parents[1]


def run_python(code: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300, cwd=ROOT)


def test_list_keeps_figure_references_whole(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["list"]) == 0
    for line in capsys.readouterr().out.splitlines():
        assert not line.rstrip().endswith(("(Fig", "(Fig.", "Fig")), line
        text = line.split("  ", 1)[1]
        assert text.endswith("…") or text.count("(") == text.count(")"), line
    assert first_sentence("A robot (Fig. 2.13): it escapes. Then it tracks.") == "A robot (Fig. 2.13): it escapes"


def test_unknown_gains_are_rejected_when_loading() -> None:
    with pytest.raises(fe.ScenarioError, match=r"gains.k_rp_t: unknown gain for controller \"single\"; allowed: target_radius"):
        fe.load_scenario("ch2_free", {"gains.k_rp_t": 4})
    assert fe.load_scenario("ch2_free", {"gains.target_attraction": 4})


def test_overrides_take_numpy_scalars_and_tables() -> None:
    sc = fe.load_scenario("ch3_leader_trap", {"robots.max_speed": np.float64(4), "robots.spawn.count": np.int64(5),
                                              "robots.breaks": [{"robot": 2, "at": 5}], "options.rules.give_way": np.bool_(True)})
    assert sc.n_robots == 5 and dict(sc.rules)["give_way"]
    cfg = fe.load_scenario(sc).to_json()
    assert '"max_speed":4.0' in cfg and '"breaks":[{"robot":2,"at":5.0}]' in cfg


def test_an_override_error_names_the_override_not_a_line() -> None:
    with pytest.raises(fe.ScenarioError) as e:
        fe.load_scenario("ch3_v_to_circle", {"robots.max_speed": -1})
    msg = str(e.value)
    assert "robots.max_speed = -1: must be > 0 (set by the override robots.max_speed=-1)" in msg and "(line" not in msg


def test_lazy_exports_type_check() -> None:
    pytest.importorskip("mypy")
    code = "import formation_env as fe\nreveal_type(fe.FormationSB3VecEnv)\n"
    r = subprocess.run([sys.executable, "-m", "mypy", "--ignore-missing-imports", "--no-error-summary", "-c", code],
                       capture_output=True, text=True, timeout=600, cwd=ROOT)
    assert "FormationSB3VecEnv" in r.stdout and '"builtins.object"' not in r.stdout, r.stdout


def test_argument_messages_name_the_argument() -> None:
    with pytest.raises(ValueError, match=r"max_cycles = 0: must be an integer >= 1"):
        parallel_env(max_cycles=0)
    with pytest.raises(ValueError, match=r"robots = -3: must be an integer >= 1"):
        gym.make("formation_env/ShapeFormation-v0", robots=-3)
    with pytest.raises(ValueError, match=r"unknown argument\(s\) \['bogus'\]; the arguments are .*action_mode"):
        gym.make("formation_env/ShapeFormation-v0", bogus=1)
    with pytest.raises(ValueError, match=r"unknown argument\(s\) \['bogus'\]"):
        fe.FormationVectorEnv(2, "shape", bogus=1)
    with pytest.raises(ResetNeeded, match="call reset"):
        parallel_env().step({})


def test_run_check_gives_a_status_a_script_can_gate_on(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["run", "ch2_trap_potential", "--check"]) == 0
    assert main(["run", "ch2_trap_rotational", "--check"]) == 1, "the dissertation profile does not escape the U"
    assert "claims fail" in capsys.readouterr().err
    assert main(["run", "ch2_trap_rotational"]) == 0, "without --check a failed claim is reported, not an error"


def test_a_base_install_advertises_only_the_render_modes_it_serves() -> None:
    r = run_python("import sys; sys.modules['matplotlib'] = None\n"
                   "import formation_env as fe\nfrom gymnasium.utils.env_checker import check_env\n"
                   "from formation_env.envs import parallel_env\n"
                   "env = fe.FormationEnv('shape')\nassert env.metadata['render_modes'] == ['rgb_array'], env.metadata\n"
                   "assert parallel_env().metadata['render_modes'] == ['rgb_array']\n"
                   "check_env(env, skip_render_check=False)\nprint('ok')")
    assert r.returncode == 0 and "ok" in r.stdout, r.stderr[-2000:]
    assert "human" in fe.FormationEnv("shape").metadata["render_modes"], "with matplotlib, human rendering is offered"


BASE = """name = "start"
duration = 10.0
controller = "single"
[robots]
positions = [[0.0, 0.0], [100.0, 0.0]]
[[targets]]
start = [300.0, 0.0]
[[obstacles]]
circle = { center = [100.0, 0.0], radius = 10.0 }
"""


def test_start_positions_inside_obstacles_or_on_each_other_are_errors() -> None:
    with pytest.raises(fe.ScenarioError, match=r"robots.positions\[1\] = \[100, 0\]: robot 1 starts inside obstacles\[0\]"):
        fe.Scenario.from_toml(BASE)
    with pytest.raises(fe.ScenarioError, match=r"robots 0 and 1 start 0.50 m apart, closer than the collision distance"):
        fe.Scenario.from_toml(BASE.replace("[100.0, 0.0]]", "[0.5, 0.0]]"))
    assert fe.Scenario.from_toml(BASE.replace("[robots]", "[robots]\nallow_overlap = true"))
    # A large swarm (checked through a grid): the first close pair in (i, j) order is named.
    pos = [[10.0 * (k % 30), 10.0 * (k // 30)] for k in range(900)]
    pos[651] = [pos[30][0] + 0.3, pos[30][1]]  # robots 30 and 651
    pos[121] = [pos[120][0], pos[120][1] + 0.4]  # robots 120 and 121
    big = BASE.replace("positions = [[0.0, 0.0], [100.0, 0.0]]", "positions = " + repr(pos)).replace("center = [100.0, 0.0]", "center = [900.0, 900.0]")
    with pytest.raises(fe.ScenarioError, match=r"robots 30 and 651 start 0.30 m apart"):
        fe.Scenario.from_toml(big)


def test_missing_extras_name_the_extra() -> None:
    r = run_python("import sys; sys.modules['matplotlib'] = None\nfrom formation_env.cli import main\n"
                   "sys.exit(main(['run', 'ch2_free', '--duration', '1', '--plot', '/tmp/x.png']))")
    assert r.returncode == 2 and "Traceback" not in r.stderr and "pip install 'formation-env[render]'" in r.stderr, r.stderr
    r = run_python("import sys; sys.modules['stable_baselines3'] = None\nimport formation_env as fe\nfe.FormationSB3VecEnv")
    assert "FormationSB3VecEnv needs stable-baselines3" in r.stderr and "formation-env[train]" in r.stderr, r.stderr
    r = run_python("import sys; sys.modules['torchrl'] = None\nimport formation_env.envs.torchrl_env")
    assert "FormationTorchRLEnv needs torchrl" in r.stderr and "formation-env[train]" in r.stderr, r.stderr


def test_rllib_has_its_own_extra() -> None:
    extras = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["optional-dependencies"]
    assert not any(d.startswith("ray") for d in extras["train"]), "RLlib pins gymnasium: not in `train`"
    assert any(d.startswith("ray[rllib]") for d in extras["rllib"])


def test_evaluation_shows_progress() -> None:
    r = run_python("from baselines.evaluate import evaluate\nfrom baselines.eval_policies import AnalyticPolicy\n"
                   "evaluate([AnalyticPolicy('u_trap')], [0, 1], progress=True)")
    assert r.returncode == 0 and "2/2" in r.stderr and "seed" in r.stderr, r.stderr[-2000:]


def test_env_specs_with_a_scenario_object_are_json() -> None:
    sc = fe.load_scenario("ch2_free", {"duration": 20.0})
    env = gym.make("formation_env/Formation-v0", scenario=sc)
    assert env.spec is not None
    again = gym.make(EnvSpec.from_json(env.spec.to_json()))
    assert again.unwrapped.task.n_robots == 1 and again.unwrapped.task.max_steps == env.unwrapped.task.max_steps
    venv = gym.make_vec("formation_env/Formation-v0", 2, scenario=sc)
    assert venv.spec is not None and venv.spec.to_json()


def test_the_results_figure_has_a_title_a_caption_and_no_empty_panels(tmp_path: Path) -> None:
    pytest.importorskip("matplotlib")
    from baselines.evaluate import METRICS, plot
    from baselines.stats import Interval

    means = {p: {k: Interval(1.0 + i, 0.5 + i, 1.5 + i, 10) for i, k in enumerate(METRICS)} for p in ("analytic (AVF)", "PPO")}
    for p in means:
        means[p]["collisions"] = Interval(0.0, 0.0, 0.0, 10)
    diffs = {"PPO": {k: Interval(0.1, -0.1, 0.3, 10) for k in METRICS}}
    drawn = plot(means, diffs, tmp_path / "r.png", title="a title", n_seeds=10)
    assert "collisions" not in drawn and len(drawn) == len(METRICS) - 1
    assert (tmp_path / "r.png").stat().st_size > 10_000


def test_frames_show_the_task_the_time_and_a_scale_bar() -> None:
    env = fe.FormationEnv("shape", render_mode="rgb_array", render_size=(512, 384))
    env.reset(seed=0)
    frame = env.render()
    assert frame.shape == (384, 512, 3)
    dark = (frame.astype(int).sum(axis=2) < 200)
    assert dark[:20, :200].sum() > 100, "the label (task name and time) at the top left"
    assert dark[-30:, :200].sum() > 100, "the scale bar and its length at the bottom left"
    blank = fe.FormationEnv("shape", render_mode="rgb_array", render_size=(512, 384))
    blank.reset(seed=0)
    for _ in range(50):
        blank.step(np.zeros(blank.action_space.shape, np.float32))
    later = blank.render()
    assert not np.array_equal(later[:20, :200], frame[:20, :200]), "the time in the label moves on"


def test_actions_in_fortran_order_are_read_in_their_logical_order() -> None:
    """A transposed or Fortran-ordered action array is contiguous in memory but not in C
    order: the native step reads it by index, the same as its C-ordered copy."""
    from formation_env.envs.vector_env import FormationVectorEnv

    a, b = FormationVectorEnv(3, "shape"), FormationVectorEnv(3, "shape")
    a.reset(seed=0)
    b.reset(seed=0)
    rng = np.random.default_rng(0)
    for _ in range(3):
        act = rng.uniform(-1, 1, a.action_space.shape).astype(np.float32)
        f = np.asfortranarray(act)
        assert f.flags.f_contiguous and not f.flags.c_contiguous
        assert np.array_equal(a.step(act)[0], b.step(f)[0])
