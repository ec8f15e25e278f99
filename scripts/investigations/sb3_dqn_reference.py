"""A second, independent DQN for the rl-baselines3-zoo CartPole-v1 workload of `gairl bench rl`
(configs/bench/sb3-zoo-dqn-cartpole.toml), written in PyTorch with Stable-Baselines3 2.2.1's
DQN semantics as docs/performance.md lists them (collect 256 steps, then 128 gradient steps from
step 1,000 on; target copied every 10 env steps; linear epsilon 1 -> 0.04 over 16 %; Huber loss;
global gradient-norm clip 10; Adam lr 2.3e-3; [256, 256] ReLU with PyTorch's default init;
termination, not truncation, cuts the bootstrap) on a NumPy CartPole-v1 with Gymnasium's
equations. It asks one question: does a final evaluation below 475 on some seeds come from
gairl's implementation or from the workload? (docs/performance.md, "Learners", has the answer
measured with it.)

Not part of the build or the tests; SB3 itself cannot be installed here. Needs Debian's
python3-torch and python3-numpy:  apt-get install python3-torch python3-numpy
Run:  /usr/bin/python3 scripts/investigations/sb3_dqn_reference.py 0 1 2 3 4
Prints per seed: env steps, gradient steps, the final evaluation (10 greedy episodes) and the
evaluations every 5,000 steps (5 episodes each). ~7 min per seed on one core."""
import math
import sys
import time

import numpy as np
import torch
import torch.nn as nn
import torch.nn.functional as F

torch.set_num_threads(1)


class CartPole:
    def __init__(self, rng):
        self.rng = rng
        self.state = None
        self.t = 0

    def reset(self):
        self.state = self.rng.uniform(-0.05, 0.05, size=4)
        self.t = 0
        return self.state.astype(np.float32)

    def step(self, a):
        x, x_dot, th, th_dot = self.state
        force = 10.0 if a == 1 else -10.0
        c, s = math.cos(th), math.sin(th)
        total_mass, pml = 1.1, 0.05
        temp = (force + pml * th_dot * th_dot * s) / total_mass
        th_acc = (9.8 * s - c * temp) / (0.5 * (4.0 / 3.0 - 0.1 * c * c / total_mass))
        x_acc = temp - pml * th_acc * c / total_mass
        x = x + 0.02 * x_dot
        x_dot = x_dot + 0.02 * x_acc
        th = th + 0.02 * th_dot
        th_dot = th_dot + 0.02 * th_acc
        self.state = np.array([x, x_dot, th, th_dot])
        self.t += 1
        term = bool(x < -2.4 or x > 2.4 or th < -12 * 2 * math.pi / 360 or th > 12 * 2 * math.pi / 360)
        trunc = self.t >= 500
        return self.state.astype(np.float32), 1.0, term, trunc


def qnet():
    return nn.Sequential(nn.Linear(4, 256), nn.ReLU(), nn.Linear(256, 256), nn.ReLU(), nn.Linear(256, 2))


def run(seed, total=50000):
    torch.manual_seed(seed)
    rng = np.random.default_rng(seed)
    env = CartPole(np.random.default_rng(seed + 1))
    q, qt = qnet(), qnet()
    qt.load_state_dict(q.state_dict())
    opt = torch.optim.Adam(q.parameters(), lr=2.3e-3)
    n = 100000
    O = np.zeros((n, 4), np.float32)
    O2 = np.zeros((n, 4), np.float32)
    A = np.zeros(n, np.int64)
    R = np.zeros(n, np.float32)
    D = np.zeros(n, np.float32)
    size = 0
    obs = env.reset()
    t = 0
    calls = 0
    grad_steps = 0
    evals = []
    next_eval = 5000
    while t < total:
        for _ in range(256):  # collect_rollouts(train_freq=256)
            progress = 1.0 - t / total
            eps = 1.0 + (1.0 - progress) * (0.04 - 1.0) / 0.16 if (1 - progress) < 0.16 else 0.04
            if t < 1000:
                a = int(rng.integers(2))
            elif rng.random() < eps:
                a = int(rng.integers(2))
            else:
                with torch.no_grad():
                    a = int(q(torch.from_numpy(obs)[None]).argmax(1).item())
            nobs, r, term, trunc = env.step(a)
            O[size], O2[size], A[size], R[size], D[size] = obs, nobs, a, r, float(term)
            size += 1
            t += 1
            calls += 1
            if calls % 10 == 0:
                qt.load_state_dict(q.state_dict())
            obs = env.reset() if (term or trunc) else nobs
        if t > 1000:
            for _ in range(128):
                idx = rng.integers(0, size, 64)
                o, o2 = torch.from_numpy(O[idx]), torch.from_numpy(O2[idx])
                with torch.no_grad():
                    nq = qt(o2).max(1).values
                    y = torch.from_numpy(R[idx]) + (1 - torch.from_numpy(D[idx])) * 0.99 * nq
                qa = q(o).gather(1, torch.from_numpy(A[idx])[:, None])[:, 0]
                loss = F.smooth_l1_loss(qa, y)
                opt.zero_grad()
                loss.backward()
                nn.utils.clip_grad_norm_(q.parameters(), 10)
                opt.step()
                grad_steps += 1
        if t >= next_eval:
            evals.append(int(evaluate(q, seed + 77, 5)))
            next_eval += 5000
    return t, grad_steps, evaluate(q, seed, 10), evals


def evaluate(q, seed, n):
    eenv = CartPole(np.random.default_rng(1000 + seed))
    rets = []
    for _ in range(n):
        o = eenv.reset()
        ret, done = 0.0, False
        while not done:
            with torch.no_grad():
                a = int(q(torch.from_numpy(o)[None]).argmax(1).item())
            o, r, term, trunc = eenv.step(a)
            ret += r
            done = term or trunc
        rets.append(ret)
    return float(np.mean(rets))


if __name__ == "__main__":
    for s in [int(x) for x in sys.argv[1:]]:
        t0 = time.time()
        steps, g, m, ev = run(s)
        print(f"seed {s}: env_steps {steps} grad_steps {g} final_eval {m:.1f} evals/5k {ev} wall {time.time()-t0:.1f}s", flush=True)
