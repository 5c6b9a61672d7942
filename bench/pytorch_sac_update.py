"""The SAC update of `uav-isac bench train` written in PyTorch, for the README's comparison.

Same shapes (observation 44, action 10, batch 256, actor and twin critics of [H, H] with
target critics, Adam at 3e-4, learned temperature), one thread, eager mode; `--bf16` runs the
networks under `torch.autocast("cpu", torch.bfloat16)` (oneDNN's AMX kernels where the CPU has
them). Prints updates per second, the median of `--runs` runs.

    python bench/pytorch_sac_update.py --hidden 256 [--bf16]   # needs torch
"""

import argparse
import statistics
import time

import torch
from torch import nn

OBS, ACT, BATCH = 44, 10, 256
GAMMA, TAU = 0.99, 0.01


def mlp(i, o, h):
    return nn.Sequential(nn.Linear(i, h), nn.ReLU(), nn.Linear(h, h), nn.ReLU(), nn.Linear(h, o))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--hidden", type=int, default=256)
    ap.add_argument("--updates", type=int, default=300)
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--bf16", action="store_true")
    args = ap.parse_args()
    torch.set_num_threads(1)
    torch.manual_seed(0)
    h = args.hidden
    actor = mlp(OBS, 2 * ACT, h)
    q1, q2 = mlp(OBS + ACT, 1, h), mlp(OBS + ACT, 1, h)
    q1_t, q2_t = mlp(OBS + ACT, 1, h), mlp(OBS + ACT, 1, h)
    q1_t.load_state_dict(q1.state_dict())
    q2_t.load_state_dict(q2.state_dict())
    log_alpha = torch.zeros(1, requires_grad=True)
    opt_q = torch.optim.Adam(list(q1.parameters()) + list(q2.parameters()), lr=3e-4)
    opt_pi = torch.optim.Adam(actor.parameters(), lr=3e-4)
    opt_a = torch.optim.Adam([log_alpha], lr=3e-4)
    obs, next_obs = torch.rand(BATCH, OBS) * 2 - 1, torch.rand(BATCH, OBS) * 2 - 1
    act = torch.rand(BATCH, ACT) * 2 - 1
    rew, done = -(torch.rand(BATCH, 1) * 4 + 1), torch.zeros(BATCH, 1)

    def sample(o):
        mu, log_std = actor(o).float().chunk(2, dim=-1)
        std = log_std.clamp(-20, 2).exp()
        u = mu + std * torch.randn_like(mu)
        a = torch.tanh(u)
        logp = (-0.5 * ((u - mu) / std) ** 2 - std.log() - 0.9189385).sum(-1, keepdim=True)
        return a, logp - torch.log(1 - a * a + 1e-6).sum(-1, keepdim=True)

    def update():
        autocast = torch.autocast("cpu", torch.bfloat16, enabled=args.bf16)
        alpha = log_alpha.exp().detach()
        with torch.no_grad(), autocast:
            a2, logp2 = sample(next_obs)
            sa2 = torch.cat([next_obs, a2], -1)
            q_t = torch.min(q1_t(sa2), q2_t(sa2)).float() - alpha * logp2
            y = rew + GAMMA * (1 - done) * q_t
        with autocast:
            sa = torch.cat([obs, act], -1)
            loss_q = ((q1(sa).float() - y) ** 2).mean() + ((q2(sa).float() - y) ** 2).mean()
        opt_q.zero_grad()
        loss_q.backward()
        opt_q.step()
        with autocast:
            a, logp = sample(obs)
            sa = torch.cat([obs, a], -1)
            loss_pi = (alpha * logp - torch.min(q1(sa), q2(sa)).float()).mean()
        opt_pi.zero_grad()
        loss_pi.backward()
        opt_pi.step()
        loss_a = -(log_alpha * (logp.detach() + (-ACT))).mean()
        opt_a.zero_grad()
        loss_a.backward()
        opt_a.step()
        with torch.no_grad():
            for t, s in zip(list(q1_t.parameters()) + list(q2_t.parameters()),
                            list(q1.parameters()) + list(q2.parameters())):
                t.mul_(1 - TAU).add_(s, alpha=TAU)

    for _ in range(20):
        update()
    rates = []
    for _ in range(args.runs):
        start = time.perf_counter()
        for _ in range(args.updates):
            update()
        rates.append(args.updates / (time.perf_counter() - start))
    tag = "bf16_autocast" if args.bf16 else "f32"
    print(f"pytorch_{torch.__version__}_sac_updates_per_s_h{h}_{tag} {statistics.median(rates):.1f}")


if __name__ == "__main__":
    main()
