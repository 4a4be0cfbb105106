"""Benchmark your own agent: the complete example of docs/benchmark.md (run: python docs/examples/my_agent.py)."""

import numpy as np

from mo_lcs_envs.benchmark import Experiment, format_table, run


class GreedyQ:
    """Tabular Q-learning on a fixed linear scalarisation, ignoring the evaluation weights."""

    def __init__(self, action_space, seed=0, alpha=0.2, gamma=0.9, epsilon=0.2, w=(0.5, 0.5)):
        self.n, self.rng, self.q = action_space.n, np.random.default_rng(seed), {}
        self.alpha, self.gamma, self.epsilon, self.w = alpha, gamma, epsilon, np.asarray(w)

    def values(self, obs):
        return self.q.setdefault(np.asarray(obs).tobytes(), np.zeros(self.n))

    def act(self, obs, weights):  # all the protocol needs: a greedy action for a preference
        return int(np.argmax(self.values(obs)))

    def learn(self, env, n_problems):  # optional: the harness calls it between evaluations
        for _ in range(n_problems):
            obs, _ = env.reset(seed=int(self.rng.integers(2**31)))
            done = False
            while not done:
                explore = self.rng.random() < self.epsilon
                a = int(self.rng.integers(self.n)) if explore else self.act(obs, None)
                nxt, r, terminated, truncated, _ = env.step(a)
                target = self.w @ r + (0.0 if terminated else self.gamma * self.values(nxt).max())
                self.values(obs)[a] += self.alpha * (target - self.values(obs)[a])
                obs, done = nxt, terminated or truncated


if __name__ == "__main__":
    experiment = Experiment(
        env_id="MOMaze4-v0",
        agent="my_agent:GreedyQ",
        problems=200,
        eval_every=50,
        seeds=(0, 1, 2),
        gamma=0.9,
        agent_config={"w": (0.5, 0.5)},
    )
    print(format_table(run(experiment, "runs/my-agent")))
