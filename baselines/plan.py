"""The benchmark's training runs: which learned rows exist, how each is trained, and
its budget. ``baselines.train_all`` trains them; ``baselines.benchmark`` evaluates the
ones found in ``baselines/models/``.

Budget: each run stops at its wall-time limit (``minutes``) on one torch thread of a
2-core CPU machine, two runs at a time (``TOTAL_MINUTES`` of run time in all)."""

from __future__ import annotations

from dataclasses import dataclass

#: Every task family, in table order.
FAMILIES = ("shape", "collinear", "u_trap", "cooperative", "adaptive", "sensor_network")
#: Families with several robots: where a policy shared by the robots applies.
MULTI_ROBOT = ("shape", "collinear", "cooperative", "adaptive", "sensor_network")
#: Families trained with three training seeds (the spread between runs), the rest with one:
#: two per row, so that every learned row shows its spread on two families.
THREE_SEEDS = ("u_trap", "cooperative")
THREE_SEEDS_PER_ROBOT = ("cooperative", "sensor_network")
#: Families with a from-scratch (``acceleration``) row.
FROM_SCRATCH = ("u_trap", "cooperative")

#: Wall time per run, minutes: SB3 PPO (swarm policy) and TorchRL MAPPO (shared per robot).
PPO_MINUTES = 3.0
MAPPO_MINUTES = 4.0

#: Shared training settings (per decision: SB3 holds each action for 10 simulator steps).
SB3_ARGS = ["--algo", "ppo", "--n-envs", "32", "--action-repeat", "10", "--n-steps", "64", "--gamma", "0.995",
            "--steps", "1000000000"]
TORCHRL_ARGS = ["--algo", "mappo", "--n-envs", "32", "--minibatch", "2048", "--gamma", "0.995", "--frames", "1000000000"]


@dataclass(frozen=True)
class Run:
    family: str
    mode: str  # gains | residual | acceleration
    learner: str  # ppo (one policy for the swarm) | mappo (one actor shared by the robots)
    seed: int
    minutes: float = 0.0

    @property
    def name(self) -> str:
        return f"{self.learner}_{self.family}_{self.mode}_s{self.seed}"

    @property
    def row(self) -> str:
        """The benchmark row this run is one training seed of."""
        return f"{self.learner.upper()} {self.mode}"

    def command(self, out: str) -> list[str]:
        if self.learner == "ppo":
            return ["-m", "baselines.train_sb3", "--family", self.family, "--mode", self.mode, "--seed", str(self.seed),
                    "--max-minutes", str(self.minutes), "--out", out, *SB3_ARGS]
        return ["-m", "baselines.train_torchrl", "--family", self.family, "--mode", self.mode, "--seed", str(self.seed),
                "--max-minutes", str(self.minutes), "--out", out, *TORCHRL_ARGS]


def runs() -> list[Run]:
    """Every training run of the benchmark, the three-seed families' extra seeds last."""
    out: list[Run] = []
    for seed in (0, 1, 2):
        for fam in FAMILIES:
            if seed == 0 or fam in THREE_SEEDS:
                modes = ["gains", "residual"] + (["acceleration"] if fam in FROM_SCRATCH else [])
                out += [Run(fam, m, "ppo", seed, PPO_MINUTES) for m in modes]
            if fam in MULTI_ROBOT and (seed == 0 or fam in THREE_SEEDS_PER_ROBOT):
                out.append(Run(fam, "gains", "mappo", seed, MAPPO_MINUTES))
    return out


TOTAL_MINUTES = sum(r.minutes for r in runs())
