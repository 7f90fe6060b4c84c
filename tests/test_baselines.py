"""The training baselines and the paired evaluation: short runs of each trainer end
with finite losses, saved models reload to the same actions, the evaluation table has
the analytic row, and evaluation pairs episodes by seed (and refuses unpaired ones)."""

from __future__ import annotations

import csv
import math
import sys
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("stable_baselines3")
pytest.importorskip("torchrl")

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

import formation_env as fe  # noqa: E402
from baselines import evaluate, train_sb3, train_torchrl  # noqa: E402
from baselines.episodes import fingerprint  # noqa: E402
from baselines.eval_policies import AnalyticPolicy, SB3Policy, TorchRLPolicy, load_policy  # noqa: E402
from baselines.stats import bootstrap_mean, paired_difference  # noqa: E402

FAMILY = "cooperative"


def last_row(path: Path) -> dict[str, str]:
    with path.open() as f:
        rows = list(csv.DictReader(f))
    assert rows, f"{path} is empty"
    return rows[-1]


def finite(row: dict[str, str], *keys: str) -> None:
    for k in keys:
        assert row.get(k) not in (None, ""), f"{k} not logged"
        assert math.isfinite(float(row[k])), f"{k} = {row[k]}"


@pytest.fixture(scope="module")
def ppo_run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("ppo")
    train_sb3.main(["--family", FAMILY, "--mode", "gains", "--algo", "ppo", "--steps", "4096", "--n-envs", "4",
                    "--action-repeat", "2", "--n-steps", "128", "--batch-size", "128", "--n-epochs", "2",
                    "--out", str(out), "--no-progress"])
    return out


@pytest.fixture(scope="module")
def mappo_run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("mappo")
    train_torchrl.main(["--family", FAMILY, "--mode", "residual", "--algo", "mappo", "--frames", "4096", "--n-envs", "8",
                        "--frames-per-batch", "2048", "--minibatch", "512", "--epochs", "2", "--out", str(out), "--no-progress"])
    return out


def test_ppo_smoke_finite_losses_and_logs(ppo_run: Path) -> None:
    finite(last_row(ppo_run / "progress.csv"), "train/loss", "train/value_loss", "train/policy_gradient_loss")
    assert any(p.name.startswith("events.out.tfevents") for p in ppo_run.rglob("*")), "no TensorBoard events"
    cfg = (ppo_run / "config.json").read_text()
    assert '"sim_steps": 4096' in cfg


def test_ppo_reload_gives_the_same_actions(ppo_run: Path) -> None:
    from stable_baselines3 import PPO

    model = PPO.load(ppo_run / "model.zip", device="cpu")
    policy = SB3Policy(ppo_run)
    env = policy.make_env()
    obs, _ = env.reset(seed=3)
    for _ in range(5):
        a_model, _ = model.predict(obs, deterministic=True)
        a_policy = policy.decide(env, obs)
        assert np.array_equal(a_model, a_policy)
        obs, *_ = env.step(a_policy)


@pytest.mark.parametrize("mode", ["residual", "acceleration"])
def test_ppo_every_action_mode_trains_and_reloads(mode: str, tmp_path: Path) -> None:
    # train_sb3 itself exits non-zero unless the saved model and policy act as the trained one.
    res = train_sb3.main(["--family", "u_trap", "--mode", mode, "--steps", "2048", "--n-envs", "4", "--action-repeat", "2",
                          "--n-steps", "64", "--batch-size", "64", "--n-epochs", "1", "--out", str(tmp_path), "--no-progress",
                          "--no-tensorboard"])
    assert res["sim_steps"] == 2048
    policy = SB3Policy(tmp_path)
    assert policy.env_kwargs["action_mode"] == mode
    env = policy.make_env()
    obs, _ = env.reset(seed=0)
    assert np.array_equal(policy.decide(env, obs), policy.decide(env, obs))


def test_sac_smoke_finite_losses(tmp_path: Path) -> None:
    train_sb3.main(["--family", FAMILY, "--mode", "gains", "--algo", "sac", "--steps", "2400", "--n-envs", "4",
                    "--action-repeat", "2", "--batch-size", "64", "--out", str(tmp_path), "--no-progress", "--no-tensorboard"])
    finite(last_row(tmp_path / "progress.csv"), "train/actor_loss", "train/critic_loss")
    assert load_policy(tmp_path).name.startswith("SAC gains")


def test_sac_refuses_residual(tmp_path: Path) -> None:
    with pytest.raises(SystemExit, match="gains mode only"):
        train_sb3.main(["--mode", "residual", "--algo", "sac", "--steps", "100", "--out", str(tmp_path), "--no-progress"])


def test_mappo_smoke_finite_losses_and_reload(mappo_run: Path) -> None:
    row = last_row(mappo_run / "progress.csv")
    finite(row, "loss_objective", "loss_critic", "loss_entropy")
    assert int(row["frames"]) == 4096
    policy = TorchRLPolicy(mappo_run)
    env = policy.make_env()
    obs, _ = env.reset(seed=1)
    a = policy.decide(env, obs)
    assert set(a) == set(env.agents) and all(v.shape == (2,) and np.all(np.abs(v) <= 1) for v in a.values())
    again = policy.decide(env, obs)
    assert all(np.array_equal(a[k], again[k]) for k in a), "deterministic actions must repeat"


def test_mappo_from_scratch_trains_and_reloads(tmp_path: Path) -> None:
    # train_torchrl itself exits non-zero unless the saved actor acts as the trained one.
    train_torchrl.main(["--family", FAMILY, "--mode", "acceleration", "--frames", "1024", "--n-envs", "4",
                        "--frames-per-batch", "512", "--minibatch", "256", "--epochs", "1", "--out", str(tmp_path),
                        "--no-progress", "--no-tensorboard"])
    policy = TorchRLPolicy(tmp_path)
    assert policy.env_kwargs["action_mode"] == "acceleration"
    env = policy.make_env()
    obs, _ = env.reset(seed=0)
    a = policy.decide(env, obs)
    assert all(v.shape == (2,) for v in a.values())


def test_fast_deterministic_action_is_torchrls(mappo_run: Path) -> None:
    from baselines.torchrl_model import act_deterministic, act_torchrl

    actor = TorchRLPolicy(mappo_run).actor
    rows = np.random.default_rng(2).normal(0.0, 3.0, (4, 61)).astype(np.float32)
    assert np.array_equal(act_deterministic(actor, rows), act_torchrl(actor, rows))


def test_ippo_on_the_pettingzoo_wrapper(tmp_path: Path) -> None:
    train_torchrl.main(["--family", "u_trap", "--mode", "gains", "--algo", "ippo", "--env", "pettingzoo", "--frames", "1024",
                        "--frames-per-batch", "512", "--minibatch", "256", "--epochs", "1", "--out", str(tmp_path),
                        "--no-progress", "--no-tensorboard"])
    finite(last_row(tmp_path / "progress.csv"), "loss_objective", "loss_critic")


def test_evaluation_table_has_the_analytic_row(ppo_run: Path, mappo_run: Path, tmp_path: Path) -> None:
    res = evaluate.main(["--family", FAMILY, "--seeds", "3", "--models", str(ppo_run), str(mappo_run), "--out", str(tmp_path)])
    table = (tmp_path / "results.md").read_text()
    assert table == res["table"]
    assert "| analytic (AVF) | " in table and "| PPO gains" in table and "| MAPPO residual" in table
    assert "Paired differences" in table
    assert (tmp_path / "results.png").stat().st_size > 10_000
    rows = res["rows"]
    assert len(rows) == 3 * 3
    # The analytic row is computed from its own episodes.
    analytic = [r for r in rows if r["policy"] == "analytic (AVF)"]
    assert res["means"]["analytic (AVF)"]["success"].mean == pytest.approx(np.mean([r["success"] for r in analytic]))
    assert all(r["steps"] > 0 and r["control_effort"] > 0 for r in rows)


def test_analytic_policy_is_the_dissertation_controller_in_every_mode() -> None:
    # Zero residual, dissertation gains and the normalized analytic u: the same episode metrics.
    runs = {}
    for mode in ("residual", "gains"):
        p = AnalyticPolicy(FAMILY, mode)
        runs[mode] = evaluate.run_episode(p, p.make_env(), 5)
    keys = ("return", "success", "time_to_target", "collisions", "control_effort", "steps")
    assert [runs["residual"][k] for k in keys] == [runs["gains"][k] for k in keys]
    assert runs["residual"]["fingerprint"] == runs["gains"]["fingerprint"]


def test_parallel_return_is_the_single_agent_return() -> None:
    # The analytic controller through the PettingZoo env: the same episode and return.
    class Parallel(AnalyticPolicy):
        def decide(self, env: fe.FormationParallelEnv, obs: dict) -> dict:
            return {a: np.zeros(env.action_space(a).shape, np.float32) for a in env.agents}

    single, par = AnalyticPolicy(FAMILY, "residual"), Parallel(FAMILY, "residual")
    par.kind = "parallel"
    a = evaluate.run_episode(single, single.make_env(), 2)
    b = evaluate.run_episode(par, par.make_env(), 2)
    assert a["fingerprint"] == b["fingerprint"] and a["steps"] == b["steps"]
    assert b["return"] == pytest.approx(a["return"], rel=1e-5)
    assert a["time_to_target"] == b["time_to_target"]


def test_pairing_same_seed_same_initial_state_for_every_policy(ppo_run: Path, mappo_run: Path) -> None:
    policies = [AnalyticPolicy(FAMILY, "residual"), load_policy(ppo_run), load_policy(mappo_run)]
    envs = [p.make_env() for p in policies]
    for seed in (0, 1, 17):
        prints, starts = set(), []
        for env in envs:
            env.reset(seed=seed)
            prints.add(fingerprint(env))
            starts.append(env.unwrapped.task.positions.copy())
        assert len(prints) == 1, f"seed {seed}"
        assert all(np.array_equal(starts[0], s) for s in starts[1:])
    envs[0].reset(seed=0)
    a = fingerprint(envs[0])
    envs[0].reset(seed=1)
    assert fingerprint(envs[0]) != a, "different seeds must give different episodes"


def test_unpaired_episodes_are_refused() -> None:
    class TrainSplit(AnalyticPolicy):
        def make_env(self) -> fe.FormationEnv:
            return fe.FormationEnv(**self.env_kwargs, split="train")

    with pytest.raises(evaluate.PairingError, match="seed 0"):
        evaluate.evaluate([AnalyticPolicy(FAMILY, "residual"), TrainSplit(FAMILY, "residual", name="train split")], [0])


def test_bootstrap_intervals() -> None:
    rng = np.random.default_rng(1)
    x = rng.normal(5.0, 1.0, 400)
    iv = bootstrap_mean(x)
    assert iv.lo < 5.0 < iv.hi and iv.hi - iv.lo < 0.3 and iv.n == 400
    d = paired_difference(x + 0.5, x)
    assert d.mean == pytest.approx(0.5) and d.lo == pytest.approx(0.5) and d.hi == pytest.approx(0.5)
    with_nan = paired_difference(np.array([1.0, np.nan, 3.0]), np.array([0.0, 1.0, np.nan]))
    assert with_nan.n == 1 and with_nan.mean == 1.0
    assert bootstrap_mean(np.array([np.nan])).n == 0


@pytest.mark.parametrize("model", sorted(p.name for p in (ROOT / "baselines" / "models").iterdir() if p.is_dir()))
def test_committed_models_load_and_act(model: str) -> None:
    policy = load_policy(ROOT / "baselines" / "models" / model)
    env = policy.make_env()
    obs, _ = env.reset(seed=0)
    a = policy.decide(env, obs)
    shape = env.action_space.shape if policy.kind == "single" else env.action_space(env.agents[0]).shape
    first = a if policy.kind == "single" else next(iter(a.values()))
    assert first.shape == shape and np.all(np.isfinite(first))
